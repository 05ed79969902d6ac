// Fuzzes the run-description parser: the strict TOML subset and the run description on
// top of it (pipeline/run_description.hpp). Parsing never touches the inputs, so the
// text is parsed in memory; relative paths resolve against a base that does not exist.
#include <cstdint>
#include <string>
#include <string_view>

#include "forcescape/io/error.hpp"
#include "forcescape/pipeline/run_description.hpp"
#include "forcescape/pipeline/toml_subset.hpp"
#include "fuzz_util.hpp"

using namespace forcescape;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::string file = "fuzz-run.toml";
  try {
    auto doc = pipeline::parse_toml_subset(text, file);
    for (const auto& [name, table] : doc.tables)
      for (const auto& [key, value] : table.entries)
        if (value.line <= 0) fuzz::finding("TOML value without a line number");
  } catch (const io::InputError& e) {
    fuzz::check_message(e.what(), {file});
  }
  try {
    auto d = pipeline::parse_run_description(text, file, "/nonexistent/fuzz-base");
    (void)pipeline::produced_series(d);
  } catch (const io::InputError& e) {
    fuzz::check_message(e.what(), {file});
  }
  return 0;
}
