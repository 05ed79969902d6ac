// Graceful interruption of a long run: the first SIGINT/SIGTERM sets a flag that the run
// checks between chunks; a second one ends the process at once. The handler lives in
// io/ (forcescape/io/interrupt.hpp), shared with the light binary's frame loops.
#pragma once
#include "forcescape/io/interrupt.hpp"

namespace forcescape::pipeline {

inline const std::atomic<bool>* install_interrupt_handler() { return io::install_interrupt_handler(); }

}  // namespace forcescape::pipeline
