// The one thread mechanism of forcescape (issues 14 and 15): every parallel loop in the
// tree runs through parallel_for / parallel_invoke, and every long-lived set of workers
// through ThreadGroup. No thread ever lets an exception reach std::terminate.
//
//   parallel_for(n, threads, fn)       fn(i) for i in [0, n) on up to `threads` threads
//                                      (the caller is one of them; 0 = every core).
//   parallel_invoke(threads, f0, f1..) the callables as tasks 0, 1, ... of parallel_for.
//   ThreadGroup g; g.start(k, fn);     fn(w) on k new threads; g.join() rethrows.
//
// Exceptions, deterministically: indices are handed out in increasing order from one
// counter, and once a task has thrown no thread starts another. Every index below a
// failing one was therefore started, and runs to its end, so the exception rethrown in
// the caller is always that of the lowest index that throws -- the same one a serial
// loop would throw -- at any thread count. Tasks above it may or may not have run.
//
// Threads are started per call (no resident pool): the engine's scratch is
// thread_local and must not outlive the call, and starting a thread (~20-50 us) is
// noise next to the work it is given (callers only go parallel above 2^16 cells). If
// the system refuses a thread (address space or thread limit), the call goes on with
// the threads it has -- at worst the caller alone -- and gives the same result.
//
// Cancellation (cancel.hpp): every worker runs under the starting thread's CancelScope
// flag, so common::poll_cancel() in a task sees the caller's scope.
#pragma once
#include "forcescape/common/cancel.hpp"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <limits>
#include <mutex>
#include <system_error>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

namespace forcescape::common {

// The thread count a request means: 0 = std::thread::hardware_concurrency() (at least 1).
inline unsigned thread_count(unsigned requested) noexcept {
  if (requested > 0) return requested;
  const unsigned h = std::thread::hardware_concurrency();
  return h == 0 ? 1 : h;
}
inline unsigned thread_count(int requested) noexcept {
  return thread_count(requested > 0 ? static_cast<unsigned>(requested) : 0u);
}

// Long-lived workers (a streamed series' pool). start() runs fn(w) for w = first, ...
// on new threads; an exception escaping fn(w) is kept, and join() -- after joining
// every thread -- rethrows the one of the lowest w. The destructor joins and discards
// (it never throws, never terminates). Not itself thread-safe: start/join from one thread.
class ThreadGroup {
 public:
  ThreadGroup() = default;
  ThreadGroup(const ThreadGroup&) = delete;
  ThreadGroup& operator=(const ThreadGroup&) = delete;
  ~ThreadGroup() { join_all(); }

  // Starts up to `count` threads running fn(w), w numbered on from the threads already
  // started. Returns how many started; a thread the system refuses ends the starting
  // (std::system_error is rethrown only if none at all could be started).
  template <class F>
  unsigned start(unsigned count, F fn) {
    unsigned started = 0;
    for (unsigned k = 0; k < count; ++k) {
      const std::size_t w = threads_.size();
      const std::atomic<bool>* flag = current_cancel_flag();
      try {
        threads_.emplace_back([this, w, fn, flag]() mutable {
          CancelScope scope(flag);
          try {
            fn(static_cast<unsigned>(w));
          } catch (...) {
            record(w, std::current_exception());
          }
        });
      } catch (const std::system_error&) {
        if (started == 0) throw;
        break;
      }
      ++started;
    }
    return started;
  }

  std::size_t size() const noexcept { return threads_.size(); }

  // True once some worker has thrown (readable from any thread).
  bool failed() const noexcept { return failed_.load(std::memory_order_acquire); }

  // Joins every thread, then rethrows the exception of the lowest worker that threw.
  void join() {
    join_all();
    std::exception_ptr e;
    {
      std::lock_guard<std::mutex> lk(mu_);
      e = std::exchange(error_, nullptr);
      error_index_ = kNone;
      failed_.store(false, std::memory_order_release);
    }
    if (e) std::rethrow_exception(e);
  }

 private:
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

  void record(std::size_t w, std::exception_ptr e) noexcept {
    std::lock_guard<std::mutex> lk(mu_);
    if (w < error_index_) {
      error_index_ = w;
      error_ = std::move(e);
    }
    failed_.store(true, std::memory_order_release);
  }
  void join_all() noexcept {
    for (auto& t : threads_)
      if (t.joinable()) t.join();
    threads_.clear();
  }

  std::vector<std::thread> threads_;
  std::mutex mu_;
  std::exception_ptr error_;
  std::size_t error_index_ = kNone;
  std::atomic<bool> failed_{false};
};

// fn(i) for every i in [0, n) on up to `threads` threads (0 = thread_count(0)); the
// caller works too. Rethrows the exception of the lowest index that threw (see top).
// With one thread, or one task, it is the plain serial loop.
template <class F>
void parallel_for(std::size_t n, unsigned threads, F&& fn) {
  threads = thread_count(threads);
  if (threads <= 1 || n <= 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mu;
  std::exception_ptr error;
  std::size_t error_index = std::numeric_limits<std::size_t>::max();
  auto work = [&]() noexcept {
    while (!stop.load(std::memory_order_relaxed)) {
      const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= n) return;
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lk(mu);
        if (i < error_index) {
          error_index = i;
          error = std::current_exception();
        }
        stop.store(true, std::memory_order_relaxed);
      }
    }
  };
  {
    ThreadGroup helpers;
    const auto extra = static_cast<unsigned>(std::min<std::size_t>(threads - 1, n - 1));
    try {
      helpers.start(extra, [&work](unsigned) { work(); });
    } catch (const std::system_error&) {
      // not one helper thread: the caller does it all
    }
    work();
    helpers.join();  // work() catches everything: nothing to rethrow here
  }
  if (error) std::rethrow_exception(error);
}

template <class F>
void parallel_for(std::size_t n, int threads, F&& fn) {
  parallel_for(n, threads > 0 ? static_cast<unsigned>(threads) : 0u, std::forward<F>(fn));
}

// The callables as tasks 0, 1, ... of parallel_for: with threads >= 2 they run
// concurrently (each on whichever thread takes it), with threads == 1 in order on the
// caller. The exception of the lowest-numbered task that throws is rethrown.
template <class... F>
void parallel_invoke(unsigned threads, F&&... tasks) {
  static_assert(sizeof...(F) >= 1);
  std::function<void()> fs[] = {std::function<void()>(std::ref(tasks))...};
  parallel_for(sizeof...(F), threads, [&fs](std::size_t i) { fs[i](); });
}

}  // namespace forcescape::common
