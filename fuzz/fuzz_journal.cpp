// Fuzzes the run's journal reader (pipeline/src/journal.hpp): what a resume reads after a
// crash, a power cut or a damaged disk. Any bytes must give a header or none, and a
// replay that stops at the first bad record with a reason; never a crash, a hang, an
// allocation past the record, or a record accepted out of order.
#include <cstdint>
#include <string>

#include "forcescape/io/error.hpp"
#include "fuzz_util.hpp"
#include "journal.hpp"

using namespace forcescape;
using namespace forcescape::pipeline;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_temp("journal", {reinterpret_cast<const char*>(data), size});
  (void)journal::read_header(path);
  try {
    std::int64_t next = 0;
    const auto r = journal::replay(path, [&](std::int64_t j0, std::vector<journal::FrameResult>& frames) {
      if (j0 != next) fuzz::finding("a record out of order was replayed");
      for (const auto& f : frames) {
        for (const auto* p : {&f.raw, &f.processed})
          if (*p && static_cast<std::uint64_t>((*p)->width) * static_cast<std::uint64_t>((*p)->height) !=
                        (*p)->pixels.size())
            fuzz::finding("a preview whose size does not match its pixels");
      }
      next += static_cast<std::int64_t>(frames.size());
    });
    if (r.frames != next) fuzz::finding("replayed frame count differs from the records given");
    if (r.valid_bytes > size) fuzz::finding("valid bytes past the end of the file");
  } catch (const io::InputError& e) {  // only a damaged header is an error
    fuzz::check_message(e.what(), {path});
  }
  return 0;
}
