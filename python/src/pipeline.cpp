// run(description): a whole analysis from a run description (docs/run-description.md).
#include <atomic>
#include <chrono>
#include <exception>
#include <future>
#include <thread>

#include "common.hpp"
#include "forcescape/pipeline/plan.hpp"
#include "forcescape/pipeline/run.hpp"
#include "forcescape/pipeline/run_description.hpp"

namespace forcescape::python {
namespace {

pipeline::RunDescription describe(const std::string& text_or_path, bool is_text, const std::string& base_dir) {
  if (is_text) return pipeline::parse_run_description(text_or_path, "<description>", base_dir);
  return pipeline::load_run_description(text_or_path);
}

py::dict run(const std::string& description, bool is_text, const std::string& base_dir, int threads,
             bool restart, bool progress, bool dry_run) {
  const auto d = describe(description, is_text, base_dir);
  pipeline::PlanOptions popt;
  popt.dry_run = dry_run;  // a dry run reads no frame (as `run --dry-run`)
  const auto plan = pipeline::make_plan(d, popt);
  py::dict out;
  out["store"] = d.store;
  out["report"] = d.report;
  out["plan"] = pipeline::format_plan(plan, d);
  if (dry_run) return out;
  if (threads < 0) throw py::value_error("threads must be >= 0 (0: all cores)");
  std::atomic<bool> stop{false};
  pipeline::RunOptions opt;
  opt.threads = threads;
  opt.restart = restart;
  opt.progress = progress;
  opt.stop = &stop;
  // The run works on a thread of its own; this one checks for Ctrl-C every 0.1 s and
  // asks the run to stop after the chunk in flight (what is stored is kept: run again to
  // resume), then raises KeyboardInterrupt.
  auto fut = std::async(std::launch::async, [&] { return pipeline::execute_run(d, plan, opt); });
  bool interrupted = false;
  for (;;) {
    std::future_status st;
    {
      py::gil_scoped_release release;
      st = fut.wait_for(std::chrono::milliseconds(100));
    }
    if (st == std::future_status::ready) break;
    if (!interrupted && PyErr_CheckSignals() != 0) {
      interrupted = true;
      stop = true;
    }
  }
  if (interrupted) {
    try {
      fut.get();
    } catch (...) {
    }
    throw py::error_already_set();  // the KeyboardInterrupt PyErr_CheckSignals set
  }
  const auto s = fut.get();
  out["frames_total"] = s.frames_total;
  out["frames_resumed"] = s.frames_resumed;
  out["frames_computed"] = s.frames_computed;
  out["complete"] = s.complete;
  out["interrupted"] = s.interrupted;
  out["threads"] = s.threads;
  out["seconds"] = s.seconds;
  py::dict stage;
  stage["read"] = s.stage.read;
  stage["decode"] = s.stage.decode;
  stage["preprocess"] = s.stage.preprocess;
  stage["persistence"] = s.stage.persistence;
  stage["distance"] = s.stage.distance;
  stage["store"] = s.stage.store;
  stage["analysis"] = s.stage.analysis;
  stage["report"] = s.stage.report;
  out["stage_seconds"] = stage;
  return out;
}

}  // namespace

void bind_pipeline(py::module_& m) { m.def("run", &run); }

}  // namespace forcescape::python
