// What the per-frame commands (series dem, series images, measures) share about their
// output: rows before a bad frame are kept, and an interrupt (io/interrupt.hpp) ends
// the loop between two frames with the complete rows committed and exit 130.
#pragma once
#include <cstdint>
#include <cstdio>
#include <string>

#include "forcescape/io/interrupt.hpp"
#include "forcescape/io/output_file.hpp"

namespace forcescape::cli {

// Runs `loop` (which writes whole rows to `out`). A bad frame ends it: the rows before
// it are committed, then the error goes on. A failed write commits nothing (the target
// keeps its previous content).
template <class Loop>
void keep_rows_on_error(io::OutputFile& out, Loop&& loop) {
  try {
    loop();
  } catch (const io::OutputError&) {
    throw;
  } catch (...) {
    out.commit();
    throw;
  }
}

// After the loop stopped on the interrupt flag and `out` was committed: one line, 130.
inline int report_interrupt(const char* command, std::int64_t rows, const io::OutputFile& out) {
  std::fprintf(stderr, "forcescape %s: interrupted: %lld complete frames written to %s\n", command,
               static_cast<long long>(rows), out.is_stdout() ? "standard output" : out.path().c_str());
  return io::kInterruptedExit;
}

}  // namespace forcescape::cli
