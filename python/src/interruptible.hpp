// Long engine calls that Ctrl-C can stop: the computation runs on a worker thread owned by
// the calling thread (kept from call to call, so the engine's per-thread scratch is reused),
// while the caller waits with the GIL released and checks for signals every 50 ms. On
// Ctrl-C the caller raises KeyboardInterrupt at once; the worker is abandoned to finish
// the computation it cannot be told to stop (the engine has no cancellation hook) and its
// input array is kept alive until then.
#pragma once
#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <pthread.h>
#include <thread>
#include <vector>

#include "common.hpp"

namespace forcescape::python {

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
  // Runs fn on the worker; returns false if a signal arrived first (PyErr is set).
  // Call with the GIL held.
  bool run(const std::function<void()>& fn) {
    {
      std::lock_guard<std::mutex> lk(m_);
      task_ = fn;
      done_ = false;
      err_ = nullptr;
    }
    cv_.notify_all();
    for (;;) {
      bool finished;
      {
        py::gil_scoped_release release;
        std::unique_lock<std::mutex> lk(m_);
        finished = done_cv_.wait_for(lk, std::chrono::milliseconds(50), [&] { return done_; });
      }
      if (finished) break;
      if (PyErr_CheckSignals() != 0) return false;
    }
    if (err_) std::rethrow_exception(err_);
    return true;
  }

 private:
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

// fn() on this thread's worker, interruptible; `keep` stays alive while fn may run.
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
  if (!worker->run(task)) {
    Py_INCREF(keep.ptr());
    orphans().push_back({done, keep.ptr()});
    Worker::abandon(std::move(worker));
    throw py::error_already_set();  // KeyboardInterrupt (or what the handler raised)
  }
}

}  // namespace forcescape::python
