// Long engine calls that Ctrl-C stops: the computation runs on a worker thread owned by
// the calling thread (kept from call to call, so the engine's per-thread scratch is
// reused) under a common::CancelScope (common/cancel.hpp), while the caller waits with
// the GIL released and checks for signals every 20 ms. When PyErr_CheckSignals reports
// one (Ctrl-C: KeyboardInterrupt), the caller sets the scope's flag; the engine's next
// common::poll_cancel() throws common::Cancelled, the worker (and the engine's own
// parallel_for threads, which inherit the flag) unwinds, and the caller raises the
// Python exception once the worker is idle again: the computation has really stopped.
//
// An engine loop without polls cannot be stopped. The caller then waits up to
// kAbandonAfter (0.5 s: a polling engine stops within milliseconds, even on a loaded
// machine) for the worker to finish; after that it raises anyway and abandons the worker,
// which finishes the computation in the background (its input array kept alive until
// then): the prompt is back within a second, at the cost of the CPU the computation still
// uses. forcescape._core.cancel_stats() counts both outcomes.
#pragma once
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <pthread.h>
#include <thread>
#include <vector>

#include "common.hpp"
#include "forcescape/common/cancel.hpp"

namespace forcescape::python {

// How long a cancelled computation may take to notice its flag before it is abandoned.
inline constexpr std::chrono::milliseconds kAbandonAfter{500};
// How often the waiting caller checks for signals.
inline constexpr std::chrono::milliseconds kSignalPoll{20};

// Bumped in a forked child: a worker thread of the parent does not exist there.
inline std::atomic<int>& fork_generation() {
  static std::atomic<int> g{0};
  static const bool registered = [] {
    pthread_atfork(nullptr, nullptr, [] { ++fork_generation(); });
    return true;
  }();
  (void)registered;
  return g;
}

// Counters the tests read (forcescape._core.cancel_stats()).
struct CancelStats {
  std::atomic<long> cancelled{0};  // computations stopped by their flag
  std::atomic<long> abandoned{0};  // computations left running (no poll came in time)
};
inline CancelStats& cancel_stats() {
  static auto* s = new CancelStats();  // never destroyed: abandoned workers may touch it
  return *s;
}

class Worker {
 public:
  Worker() : generation(fork_generation().load()), th_([this] { loop(); }) {}
  const int generation;
  ~Worker() {
    {
      std::lock_guard<std::mutex> lk(m_);
      quit_ = true;
    }
    cv_.notify_all();
    if (th_.joinable()) th_.join();
  }
  // Abandon: the thread finishes its task, then exits and frees this object itself.
  static void abandon(std::unique_ptr<Worker> w) {
    Worker* raw = w.release();
    raw->th_.detach();  // first: once self_delete_ is seen, the thread may delete raw
    std::lock_guard<std::mutex> lk(raw->m_);
    raw->quit_ = true;
    raw->self_delete_ = true;
    raw->cv_.notify_all();  // under the lock: raw is not touched after the unlock
  }

  enum class Outcome { finished, cancelled, abandon };

  // Runs fn on the worker under a CancelScope. finished: fn returned or threw (rethrown
  // here). cancelled: a signal arrived (PyErr is set) and the worker stopped. abandon: a
  // signal arrived (PyErr is set) and the worker did not stop within kAbandonAfter.
  // Call with the GIL held.
  Outcome run(const std::function<void()>& fn) {
    {
      std::lock_guard<std::mutex> lk(m_);
      task_ = fn;
      done_ = false;
      err_ = nullptr;
      stop_.store(false);
    }
    cv_.notify_all();
    bool signalled = false;
    for (;;) {
      bool finished;
      {
        py::gil_scoped_release release;
        std::unique_lock<std::mutex> lk(m_);
        finished = done_cv_.wait_for(lk, kSignalPoll, [&] { return done_; });
      }
      if (finished) break;
      if (PyErr_CheckSignals() != 0) {
        signalled = true;
        break;
      }
    }
    if (signalled) {
      stop_.store(true);
      bool stopped;
      {
        py::gil_scoped_release release;
        std::unique_lock<std::mutex> lk(m_);
        stopped = done_cv_.wait_for(lk, kAbandonAfter, [&] { return done_; });
      }
      if (!stopped) return Outcome::abandon;
      // Stopped by the flag (Cancelled), or it finished meanwhile: the signal wins either
      // way, as it would have in pure Python.
      if (cancelled_exception()) cancel_stats().cancelled++;
      return Outcome::cancelled;
    }
    if (err_) std::rethrow_exception(err_);
    return Outcome::finished;
  }

 private:
  bool cancelled_exception() const {
    if (!err_) return false;
    try {
      std::rethrow_exception(err_);
    } catch (const common::Cancelled&) {
      return true;
    } catch (...) {
      return false;
    }
  }

  void loop() {
    std::unique_lock<std::mutex> lk(m_);
    for (;;) {
      cv_.wait(lk, [&] { return quit_ || static_cast<bool>(task_); });
      if (task_) {
        auto fn = std::move(task_);
        task_ = nullptr;
        lk.unlock();
        std::exception_ptr e;
        try {
          common::CancelScope scope(&stop_);
          fn();
        } catch (...) {
          e = std::current_exception();
        }
        lk.lock();
        err_ = e;
        done_ = true;
        done_cv_.notify_all();
        continue;
      }
      if (quit_) break;
    }
    if (self_delete_) {
      lk.unlock();
      delete this;  // detached: nobody joins
    }
  }

  std::mutex m_;
  std::condition_variable cv_, done_cv_;
  std::function<void()> task_;
  bool done_ = false, quit_ = false, self_delete_ = false;
  std::exception_ptr err_;
  std::atomic<bool> stop_{false};  // the CancelScope's flag
  std::thread th_;  // last: started after the members it uses
};

// Inputs of abandoned computations, kept alive until those finish (never freed at exit:
// a detached worker may still be reading them while the interpreter shuts down).
struct Orphan {
  std::shared_ptr<std::atomic<bool>> done;
  PyObject* keep;
};
inline std::vector<Orphan>& orphans() {
  static auto* v = new std::vector<Orphan>();
  return *v;
}
// Abandoned computations still running (GIL held).
inline long running_orphans() {
  long n = 0;
  for (const auto& o : orphans()) n += o.done->load() ? 0 : 1;
  return n;
}
inline void sweep_orphans() {  // GIL held
  auto& v = orphans();
  for (std::size_t i = 0; i < v.size();) {
    if (v[i].done->load()) {
      Py_DECREF(v[i].keep);
      v[i] = v.back();
      v.pop_back();
    } else {
      ++i;
    }
  }
}

// fn() on this thread's worker, cancellable; `keep` stays alive while fn may run. fn must
// own (or share) whatever else it reads: after an abandon it outlives this call.
inline void run_interruptible(const std::function<void()>& fn, const py::object& keep) {
  thread_local std::unique_ptr<Worker> worker;
  sweep_orphans();
  if (worker && worker->generation != fork_generation().load())
    (void)worker.release();  // forked child: the parent's thread is not here; leak its object
  if (!worker) worker = std::make_unique<Worker>();
  auto done = std::make_shared<std::atomic<bool>>(false);
  auto task = [fn, done] {
    struct Mark {
      std::atomic<bool>& d;
      ~Mark() { d = true; }
    } mark{*done};
    fn();
  };
  switch (worker->run(task)) {
    case Worker::Outcome::finished:
      return;
    case Worker::Outcome::cancelled:
      throw py::error_already_set();  // KeyboardInterrupt (or what the handler raised)
    case Worker::Outcome::abandon: {
      Py_INCREF(keep.ptr());
      cancel_stats().abandoned++;
      orphans().push_back({done, keep.ptr()});
      Worker::abandon(std::move(worker));
      throw py::error_already_set();
    }
  }
}

// f() on this thread's worker, cancellable, its value returned. f must own what it reads
// (capture by value or shared_ptr): after an abandon it outlives this call.
template <class F>
auto cancellable(F f, const py::object& keep = py::none()) -> decltype(f()) {
  using R = decltype(f());
  auto out = std::make_shared<std::optional<R>>();
  auto fn = std::make_shared<F>(std::move(f));
  run_interruptible([fn, out] { out->emplace((*fn)()); }, keep);
  return std::move(**out);
}

}  // namespace forcescape::python
