// Fuzzes dem::DumpReader on one LAMMPS/LIGGGHTS text dump (dump custom / dump local).
// Every frame it returns must be self-consistent (values = rows x columns), and a dump
// declaring more rows than it holds must be an error, not an allocation of the
// declared count (-malloc_limit_mb catches that).
#include <cstdint>
#include <string>

#include "forcescape/dem/dump_reader.hpp"
#include "forcescape/io/error.hpp"
#include "fuzz_util.hpp"

using namespace forcescape;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  // The first byte picks the column selection, so the skip path is fuzzed too.
  const std::uint8_t mode = data[0];
  const std::string path = fuzz::write_temp("dump", {reinterpret_cast<const char*>(data + 1), size - 1}, ".dump");
  try {
    dem::DumpReader r(path);
    if (mode & 1)
      r.set_selector([](const std::vector<std::string>& cols) {
        std::vector<bool> m(cols.size());
        for (std::size_t i = 0; i < cols.size(); ++i) m[i] = (i % 2 == 0);
        return m;
      });
    if (mode & 2)
      r.set_id_columns([](const std::vector<std::string>& cols) {
        std::vector<bool> m(cols.size());
        for (std::size_t i = 0; i < cols.size(); ++i) m[i] = cols[i] == "id" || i < 2;
        return m;
      });
    dem::DumpFrame f;
    for (int frame = 0; frame < 10000 && r.next(f); ++frame) {
      // values is exactly rows x ncols after every frame (dump_reader.hpp), also after a
      // larger frame in the same reused DumpFrame (finding F5).
      if (f.values.size() != f.rows * f.ncols()) fuzz::finding("values.size() != rows * ncols");
      for (std::size_t r = 0; r < f.rows; ++r)
        for (std::size_t c = 0; c < f.ncols(); ++c) (void)f.at(r, c);
      for (std::size_t c = 0; c < f.ncols(); ++c)
        if (f.find(f.columns[c]) < 0) fuzz::finding("find() misses a column of its own header");
    }
  } catch (const io::InputError& e) {
    fuzz::check_message(e.what(), {path});
  }
  return 0;
}
