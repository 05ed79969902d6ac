// Graceful interruption of a long loop (a run's chunks, the frames of `series` and
// `measures`): the first SIGINT (Ctrl-C) or SIGTERM (kill) only sets a flag, which the
// loop checks per frame (or chunk), so what is complete is kept and committed; a second
// signal ends the process at once. In io/ so that the light `forcescape` (no pipeline)
// has it too; pipeline/interrupt.hpp forwards here.
#pragma once
#include <atomic>

namespace forcescape::io {

// Installs the handlers (idempotent) and returns the flag they set.
const std::atomic<bool>* install_interrupt_handler();

// Exit code after an interrupt (128 + SIGINT, what a shell reports for Ctrl-C).
inline constexpr int kInterruptedExit = 130;

}  // namespace forcescape::io
