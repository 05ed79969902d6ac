// forcescape run FILE [--dry-run]: the main job, as described in a run description file.
#include <cstdio>
#include <iostream>

#include "args.hpp"
#include "commands.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/io/log.hpp"
#include "forcescape/pipeline/interrupt.hpp"
#include "forcescape/pipeline/mpi.hpp"
#include "forcescape/pipeline/plan.hpp"
#include "forcescape/pipeline/run.hpp"
#include "forcescape/pipeline/run_description.hpp"

namespace forcescape::cli {
namespace {

constexpr const char* kHelp = R"(usage: forcescape run FILE [--dry-run] [--threads N] [--restart] [--quiet]

Runs the analysis described in FILE (a small TOML file; docs/run-description.md): reads
the frames, computes what the requested outputs need and nothing more, and writes one
HDF5 store (docs/store.md) and, if asked, an HTML report. The plan is printed first.

Every computed chunk of frames is on disk (STORE.journal, checksummed and synced) before
the run goes on, so an interrupt (Ctrl-C, kill, even kill -9 or a power cut) loses at
most the frames in flight: running the same command again resumes from the first frame
not stored, after checking that the run description and the input files are unchanged.
STORE itself appears only when the run is complete (until then STORE.partial holds what
is stored so far); an existing STORE is replaced only then. One run per store at a time.

options:
  --dry-run     print the plan on stdout and stop (reads file names, no frame).
  --threads N   worker threads (default: all cores). Results are identical at any N.
  --restart     discard an unfinished run (its journal) and start afresh; an existing
                complete store is replaced when the new run completes.
  --quiet       no progress line or log messages.

Under MPI (the build configured with -DFORCESCAPE_MPI=ON), `mpirun -n N forcescape run
FILE` cuts the frames into blocks of whole chunks that the N ranks take as they finish the
last, and writes one store through parallel HDF5, equal to the serial run's; a job of 2 to
8 ranks resumes with any of 2 to 8 (docs/scaling.md); rank 0 prints.
)";

}  // namespace

namespace {
int run_command(const Argv& argv, bool root);
// Set once the run starts: from then on an error is said by the rank that met it (the
// run agrees on which, mpi::PeerFailed on the others); before, every rank read the same
// description and plan, so rank 0 alone says what is wrong with them.
bool g_running = false;
}

int cmd_run(const Argv& argv) {
  const auto& world = pipeline::mpi::init();  // a no-op unless started by mpirun/srun in the MPI build
  const bool root = world.rank == 0;
  try {
    return run_command(argv, root);
  } catch (const pipeline::mpi::PeerFailed&) {
    return 1;  // the rank that failed said why
  } catch (...) {
    if (!root && !g_running) return 1;
    throw;
  }
}

namespace {

int run_command(const Argv& argv, bool root) {
  Args a(argv, {"threads"}, {"dry-run", "restart", "quiet"});
  if (a.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (a.positional().size() != 1) throw UsageError("expected one run description FILE (see --help)");
  if (a.flag("quiet") || !root) io::set_log_level(io::LogLevel::warn);
  const auto d = pipeline::load_run_description(a.positional()[0]);
  pipeline::PlanOptions popt;
  popt.dry_run = a.flag("dry-run");  // a dry run reads no frame (a dump's frames are estimated)
  const auto plan = pipeline::make_plan(d, popt);
  if (a.flag("dry-run")) {
    if (root) std::fputs(pipeline::format_plan(plan, d).c_str(), stdout);
    return 0;
  }
  if (!a.flag("quiet") && root) std::fputs(pipeline::format_plan(plan, d).c_str(), stderr);
  pipeline::RunOptions opt;
  const long long threads = a.get_int("threads", 0);
  if (threads < 0 || threads > 1024) throw UsageError("--threads must be 0..1024");
  opt.threads = static_cast<int>(threads);
  opt.restart = a.flag("restart");
  opt.progress = !a.flag("quiet");
  opt.stop = pipeline::install_interrupt_handler();
  g_running = true;
  const auto sum = pipeline::execute_run(d, plan, opt);
  if (!root) return sum.interrupted ? 130 : 0;
  if (sum.interrupted && sum.complete) {
    std::fprintf(stderr, "forcescape run: interrupted before the report; %s is complete; run the same command "
                         "again to write the report\n", d.store.c_str());
    return 130;
  }
  const int ranks = pipeline::mpi::world().size;
  if (sum.interrupted && ranks > 1) {
    std::fprintf(stderr,
                 "forcescape run: interrupted with %lld of %lld frames stored in the block journals "
                 "(%s.journal.block-*); run the same command again to resume\n",
                 static_cast<long long>(sum.frames_resumed + sum.frames_computed),
                 static_cast<long long>(sum.frames_total), d.store.c_str());
    return 130;
  }
  if (sum.interrupted) {
    std::fprintf(stderr,
                 "forcescape run: interrupted with %lld of %lld frames stored in %s.journal (readable "
                 "so far: %s.partial); run the same command again to resume\n",
                 static_cast<long long>(sum.frames_resumed + sum.frames_computed),
                 static_cast<long long>(sum.frames_total), d.store.c_str(), d.store.c_str());
    return 130;
  }
  // Times for people: 3 significant digits, no float noise (issue 14.6).
  const auto secs = [](double x) { return io::format_number(x, 3); };
  io::log_info("run: " + std::to_string(sum.frames_computed) + " frames computed, " +
               std::to_string(sum.frames_resumed) + " found in the store, " +
               secs(sum.seconds) + " s on " + std::to_string(sum.threads) + " threads");
  if (sum.frames_skipped > 0)
    io::log_warn("run: " + std::to_string(sum.frames_skipped) + " of " + std::to_string(sum.frames_total) +
                 " frames skipped (frames.skip_bad): their rows hold NaN; the store's /skipped lists them and why");
  if (sum.ranks > 1)
    io::log_info("run: " + std::to_string(sum.ranks) + " ranks: compute phase " + secs(sum.compute_wall_min) + ".." +
                 secs(sum.compute_wall_max) + " s wall (the quickest rank idled " +
                 io::format_number(sum.compute_wall_max > 0 ? 100 * (1 - sum.compute_wall_min / sum.compute_wall_max) : 0, 2) +
                 "% of it), parallel store " + secs(sum.store_wall) + " s");
  const auto& st = sum.stage;
  io::log_info("run: stages (CPU s, summed over threads): read " + secs(st.read) + ", decode " +
               secs(st.decode) + ", preprocess " + secs(st.preprocess) +
               ", persistence " + secs(st.persistence) + ", distance " +
               secs(st.distance) + "; wall: store " + secs(st.store) +
               ", analysis " + secs(st.analysis) + ", report " + secs(st.report));
  std::printf("store: %s\n", d.store.c_str());
  if (!d.report.empty()) std::printf("report: %s\n", d.report.c_str());
  return 0;
}

}  // namespace

}  // namespace forcescape::cli
