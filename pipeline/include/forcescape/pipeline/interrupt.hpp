// Graceful interruption of a long run: the first SIGINT (Ctrl-C) or SIGTERM (kill) sets
// a flag that the run checks between chunks, so the chunk in flight is stored and
// flushed and the run can be resumed; a second signal ends the process at once.
#pragma once
#include <atomic>

namespace forcescape::pipeline {

// Installs the handlers (idempotent) and returns the flag they set.
const std::atomic<bool>* install_interrupt_handler();

}  // namespace forcescape::pipeline
