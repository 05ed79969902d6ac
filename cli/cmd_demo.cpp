// forcescape demo [--out DIR]: a synthetic slider experiment through the whole pipeline.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "args.hpp"
#include "commands.hpp"
#include "forcescape/io/log.hpp"
#include "forcescape/pipeline/demo.hpp"
#include "forcescape/pipeline/interrupt.hpp"
#include "forcescape/pipeline/plan.hpp"
#include "forcescape/pipeline/run.hpp"
#include "forcescape/pipeline/run_description.hpp"
#include "forcescape/pipeline/store.hpp"

namespace forcescape::cli {
namespace {

constexpr const char* kHelp = R"(usage: forcescape demo [--out DIR] [--frames N] [--size PX] [--seed S] [--threads N]

Synthesises a short photoelastic slider stick-slip experiment with known ground truth
(spring force, slider velocity, and frames whose stress follows the spring force and
whose force network rearranges a planted 8 frames before every slip), then runs the
whole pipeline on it through the planner, exactly as `forcescape run DIR/demo.toml` would.
Writes into DIR (default ./forcescape-demo): frames/, slider.csv, demo.toml, the HDF5
store demo.h5 and the report report.html, and prints where they are and the peak
cross-correlation between spring force and TP0 with its lag.

options:
  --out DIR     output folder (default ./forcescape-demo)
  --frames N    frames to synthesise (default 360: 12 s at 30 frames/s)
  --size PX     frame width and height in pixels (default 192)
  --seed S      random seed (default 7); the same seed gives the same bytes
  --threads N   worker threads (default: all cores)
  --quiet       no progress line or log messages
)";

}  // namespace

int cmd_demo(const Argv& argv) {
  Args a(argv, {"out", "frames", "size", "seed", "threads"}, {"quiet"});
  if (a.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (!a.positional().empty()) throw UsageError("unexpected argument '" + a.positional()[0] + "'");
  if (a.flag("quiet")) io::set_log_level(io::LogLevel::warn);
  const auto start = std::chrono::steady_clock::now();
  pipeline::DemoOptions o;
  o.frames = a.get_int("frames", o.frames);
  o.size = a.get_int("size", o.size);
  o.seed = static_cast<std::uint64_t>(a.get_int("seed", static_cast<long long>(o.seed)));
  o.threads = static_cast<int>(a.get_int("threads", 0));
  if (o.frames < 60 || o.frames > 100000) throw UsageError("--frames must be 60..100000");
  if (o.size < 32 || o.size > 4096) throw UsageError("--size must be 32..4096");
  if (o.threads < 0) throw UsageError("--threads must be >= 0");
  const std::string dir = a.get_or("out", "forcescape-demo");

  io::log_info("demo: synthesising " + std::to_string(o.frames) + " frames of a slider experiment in " + dir);
  const auto inputs = pipeline::write_demo_inputs(dir, o);
  const auto d = pipeline::load_run_description(inputs.description);
  const auto plan = pipeline::make_plan(d);
  if (!a.flag("quiet")) std::fputs(pipeline::format_plan(plan, d).c_str(), stderr);
  pipeline::RunOptions ro;
  ro.threads = o.threads;
  ro.restart = true;  // the inputs were just rewritten: start afresh
  ro.progress = !a.flag("quiet");
  ro.stop = pipeline::install_interrupt_handler();
  const auto sum = pipeline::execute_run(d, plan, ro);
  if (sum.interrupted) {
    std::fprintf(stderr, "forcescape demo: interrupted; `forcescape run %s` resumes it\n",
                 inputs.description.c_str());
    return 130;
  }
  io::log_info("demo: stages (CPU s, summed over threads): read " + std::to_string(sum.stage.read) +
               ", decode " + std::to_string(sum.stage.decode) + ", preprocess " +
               std::to_string(sum.stage.preprocess) + ", persistence " + std::to_string(sum.stage.persistence) +
               ", distance " + std::to_string(sum.stage.distance) + "; wall: store " +
               std::to_string(sum.stage.store) + ", analysis " + std::to_string(sum.stage.analysis) +
               ", report " + std::to_string(sum.stage.report) + ", run " + std::to_string(sum.seconds));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  pipeline::Store s(d.store, pipeline::Store::Mode::read);
  std::printf("store:  %s\n", d.store.c_str());
  std::printf("report: %s\n", d.report.c_str());
  auto peak = [&](const std::string& g, const char* what) {
    if (!s.exists(g)) return;
    std::printf("%s: r = %.3f at lag %lld frames (%.3f s)", what, s.attr_double(g, "peak_r"),
                static_cast<long long>(s.attr_int(g, "peak_lag")), s.attr_double(g, "peak_lag_seconds"));
    if (s.has_attr(g, "surrogate_band"))
      std::printf(", 95%% surrogate band %.3f", s.attr_double(g, "surrogate_band"));
    std::printf("\n");
  };
  peak("/correlation/force__tp0", "peak cross-correlation spring force vs TP0");
  peak("/correlation/velocity__w2_0", "peak cross-correlation velocity vs W2_0 (positive lag: W2 leads)");
  std::printf("planted lead of network activity before slips: %lld frames; %zu slips synthesised, %lld detected\n",
              static_cast<long long>(inputs.lead), inputs.slip_starts.size(),
              static_cast<long long>(s.has_attr("/events", "count") ? s.attr_int("/events", "count") : 0));
  std::printf("%lld frames in %.1f s on %d threads\n", static_cast<long long>(sum.frames_total), secs, sum.threads);
  return 0;
}

}  // namespace forcescape::cli
