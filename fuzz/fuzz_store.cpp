// Fuzzes what reads a run's HDF5 store back (issue 14, item 7): `forcescape export`
// (pipeline/src/export.cpp: the layout and format_version check, every series, diagram,
// heatmap, correlation, event and input table) and the typed Store reader under it
// (pipeline/src/store.cpp: groups, shapes, datasets, attributes), which a resume and a
// second look also go through before they trust a store. Any bytes must give the files
// or one line naming the store: io::InputError for a file that is no store (not HDF5, no
// format_version, another format), std::runtime_error "<store>: <object>: <what>" for a
// damaged object (Store::Impl::fail); never a crash, a hang, another exception or an
// allocation past what the file can hold.
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "forcescape/io/error.hpp"
#include "forcescape/pipeline/export.hpp"
#include "forcescape/pipeline/store.hpp"
#include "fuzz_util.hpp"

using namespace forcescape;
using pipeline::Store;

namespace {

// Every object under `group`, its shape and (for small datasets) its values, read the
// way export and the run's reuse check read them.
void walk(const Store& s, const std::string& group, int depth) {
  if (depth > 8) return;
  for (const std::string& name : s.list(group)) {
    const std::string obj = (group == "/" ? "" : group) + "/" + name;
    if (s.is_group(obj)) {
      walk(s, obj, depth + 1);
      continue;
    }
    const auto shape = s.shape(obj);
    std::uint64_t n = 1;
    for (auto d : shape) n = d > 0 && n > (std::uint64_t{1} << 40) / d ? (std::uint64_t{1} << 40) : n * d;
    if (n > (std::uint64_t{1} << 16)) continue;
    for (int kind = 0; kind < 3; ++kind) {
      try {
        if (kind == 0) (void)s.read<double>(obj);
        if (kind == 1) (void)s.read<std::int64_t>(obj);
        if (kind == 2) (void)s.read_strings(obj);
      } catch (const std::runtime_error& e) {
        fuzz::check_message(e.what(), {s.path()});
      }
    }
    if (shape.size() == 1 && shape[0] > 0) {
      try {
        (void)s.read_range<double>(obj, shape[0] - 1, 1);
      } catch (const std::runtime_error& e) {
        fuzz::check_message(e.what(), {s.path()});
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_temp("store", {reinterpret_cast<const char*>(data), size}, ".h5");
  const std::string out = fuzz::temp_path("store-export");
  std::error_code ec;
  std::filesystem::remove_all(out, ec);
  try {
    (void)pipeline::export_store_csv(path, out);
  } catch (const std::runtime_error& e) {
    fuzz::check_message(e.what(), {path});
  }
  std::filesystem::remove_all(out, ec);
  try {
    Store s(path, Store::Mode::read);
    for (const char* attr : {"format", "forcescape_version", "commit"})
      if (s.has_attr("/", attr)) (void)s.attr_string("/", attr);
    for (const char* attr : {"format_version", "complete"})
      if (s.has_attr("/", attr)) (void)s.attr_int("/", attr);
    walk(s, "/", 0);
  } catch (const std::runtime_error& e) {
    fuzz::check_message(e.what(), {path});
  }
  return 0;
}
