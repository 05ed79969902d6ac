// Cooperative cancellation of long computations (issue 18: Ctrl-C in Python must stop
// the engine, not only return to the prompt while the work runs on).
//
//   std::atomic<bool> stop{false};
//   { common::CancelScope scope(&stop); cubical_persistence(...); }   // caller
//   common::poll_cancel();                                            // engine loops
//
// A caller that may want to stop a computation installs a CancelScope naming a flag it
// (or a signal handler, or another thread) can set. Long loops call poll_cancel() at
// coarse points -- about every 0.1-1 ms of work, never per element -- and it throws
// common::Cancelled once the flag is set. Without a scope (the default, and every CLI
// path) poll_cancel() is one thread-local load and a not-taken branch.
//
// parallel_for and ThreadGroup hand the starting thread's flag to their workers, so a
// poll inside a worker sees the caller's scope. Code between polls must be exception
// safe (RAII buffers, no noexcept frames): Cancelled unwinds like any other error and
// reaches the caller through parallel_for's lowest-index rule.
#pragma once
#include <atomic>
#include <stdexcept>

namespace forcescape::common {

// Thrown by poll_cancel() once the installed flag is set.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("computation cancelled") {}
};

namespace detail {
inline thread_local const std::atomic<bool>* cancel_flag = nullptr;
}  // namespace detail

// The flag of this thread's innermost CancelScope (nullptr: none).
inline const std::atomic<bool>* current_cancel_flag() noexcept { return detail::cancel_flag; }

inline bool cancel_requested() noexcept {
  const std::atomic<bool>* f = detail::cancel_flag;
  return f != nullptr && f->load(std::memory_order_relaxed);
}

// Throws Cancelled if this thread's scope flag is set.
inline void poll_cancel() {
  if (cancel_requested()) [[unlikely]]
    throw Cancelled();
}

// Installs `flag` for this thread until the scope ends (scopes nest; nullptr = none).
class CancelScope {
 public:
  explicit CancelScope(const std::atomic<bool>* flag) noexcept : previous_(detail::cancel_flag) {
    detail::cancel_flag = flag;
  }
  ~CancelScope() { detail::cancel_flag = previous_; }
  CancelScope(const CancelScope&) = delete;
  CancelScope& operator=(const CancelScope&) = delete;

 private:
  const std::atomic<bool>* previous_;
};

}  // namespace forcescape::common
