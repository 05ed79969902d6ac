// The run end to end on small synthetic slider inputs: thread-count independence, the
// planner's savings, interruption and resume (identical content, nothing recomputed),
// the refusal to resume a different run, bad frames, and the store's layout.
#include <algorithm>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <thread>

#include "forcescape/io/error.hpp"
#include "forcescape/pipeline/demo.hpp"
#include "forcescape/pipeline/plan.hpp"
#include "forcescape/pipeline/run.hpp"
#include "forcescape/pipeline/run_description.hpp"
#include "forcescape/pipeline/store.hpp"
#include "forcescape/pipeline/store_layout.hpp"
#include "support.hpp"
#include "../support/require.hpp"

using namespace forcescape::pipeline;
using forcescape::io::InputError;

#include <unistd.h>

namespace {

// One set of inputs for the whole suite: 96 frames of 80x80, 3.2 s of slider record.
const DemoInputs& inputs() {
  static const DemoInputs in = [] {
    // Per process: ctest runs the TESTs of this file in parallel processes.
    const fs::path dir = fs::temp_directory_path() / "forcescape_pipeline_tests" /
                         ("inputs_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    DemoOptions o;
    o.frames = 96;
    o.size = 80;
    o.particles = 60;
    o.seed = 3;
    return write_demo_inputs(dir.string(), o);
  }();
  return in;
}

std::string description(const std::string& store, const std::string& compute,
                        const std::string& extra = "") {
  const auto& in = inputs();
  return "[run]\nstore = \"" + store + "\"\nchunk = 16\n[frames]\nsource = \"" + in.frames_dir +
         "\"\nrate = 30.0\n[preprocess]\nthreshold = 40\nrescale = \"none\"\nclose_radius = 1\n"
         "[signals.force]\nfile = \"" + in.signals_csv + "\"\ntime = \"time\"\ncolumn = \"force\"\n"
         "[signals.velocity]\nfile = \"" + in.signals_csv + "\"\ntime = \"time\"\ncolumn = \"velocity\"\n"
         "[compute]\n" + compute + extra;
}

const std::string kFull =
    "dims = [0, 1]\nw2 = [0, 1]\nheatmap = [0, 30]\n"
    "[correlate]\npairs = [\"force:tp0\", \"velocity:w2_0\"]\nmax_lag = 10\nsurrogates = 19\n"
    "[events]\nvelocity = \"velocity\"\nbefore = 6\nafter = 3\nseries = [\"tp0\", \"w2_0\"]\n";

RunSummary run(const RunDescription& d, RunOptions o = {}) {
  o.progress = false;
  return execute_run(d, make_plan(d), o);
}

RunDescription parse(const std::string& text) { return parse_run_description(text, "test.toml", ""); }

}  // namespace

TEST(Run, SameStoreContentAtOneAndTwoThreads) {
  const auto dir = scratch_dir();
  auto d1 = parse(description((dir / "t1.h5").string(), kFull));
  auto d2 = parse(description((dir / "t2.h5").string(), kFull));
  RunOptions o1, o2;
  o1.threads = 1;
  o2.threads = 2;
  auto s1 = run(d1, o1);
  auto s2 = run(d2, o2);
  EXPECT_TRUE(s1.complete && s2.complete);
  EXPECT_EQ(s1.frames_computed, 96);
  auto e1 = export_contents(dir / "t1.h5", dir / "e1");
  auto e2 = export_contents(dir / "t2.h5", dir / "e2");
  expect_same_exports(e1, e2);
  EXPECT_TRUE(e1.count("heatmap_dim0.csv") && e1.count("events.csv") && e1.count("diagrams.csv"));
  // The same description at 1 and at 2 threads: the same file, byte for byte.
  fs::rename(dir / "t1.h5", dir / "t1_first.h5");
  RunOptions again;
  again.threads = 2;
  again.restart = true;
  run(d1, again);
  EXPECT_TRUE(read_text(dir / "t1.h5") == read_text(dir / "t1_first.h5"));
}

TEST(Run, InterruptedAndResumedEqualsUninterrupted) {
  const auto dir = scratch_dir();
  auto whole = parse(description((dir / "whole.h5").string(), kFull));
  auto cut = parse(description((dir / "cut.h5").string(), kFull));
  run(whole);
  RunOptions stop;
  stop.stop_after_frames = 40;  // stops after the chunk that passes 40: 48 frames stored
  auto first = run(cut, stop);
  EXPECT_TRUE(first.interrupted);
  EXPECT_FALSE(first.complete);
  EXPECT_EQ(first.frames_computed, 48);
  // The store appears only when complete; until then the journal holds the frames and
  // STORE.partial shows them.
  EXPECT_FALSE(fs::exists(dir / "cut.h5"));
  EXPECT_TRUE(fs::exists(dir / "cut.h5.journal"));
  {
    Store s((dir / "cut.h5.partial").string(), Store::Mode::read);
    EXPECT_EQ(frames_done(s), 48);
    EXPECT_EQ(s.attr_int("/", "complete"), 0);
    EXPECT_FALSE(s.exists("/correlation"));
  }
  auto second = run(cut);
  EXPECT_TRUE(second.complete);
  EXPECT_EQ(second.frames_resumed, 48);
  EXPECT_EQ(second.frames_computed, 96 - 48);  // nothing stored was recomputed
  expect_same_exports(export_contents(dir / "whole.h5", dir / "ew"),
                      export_contents(dir / "cut.h5", dir / "ec"));
  // A third run finds everything stored: no frame and no analysis is recomputed.
  auto third = run(cut);
  EXPECT_EQ(third.frames_computed, 0);
  EXPECT_TRUE(third.analysis_resumed);

  // Byte for byte: the uninterrupted run's file, then the same description interrupted
  // twice (once mid-selection, once at the last chunk) and resumed at the same path.
  fs::rename(dir / "whole.h5", dir / "whole_first.h5");
  RunOptions fresh;
  fresh.restart = true;
  fresh.stop_after_frames = 20;
  EXPECT_TRUE(run(whole, fresh).interrupted);
  RunOptions later;
  later.stop_after_frames = 70;  // stops after 80 of 96
  EXPECT_TRUE(run(whole, later).interrupted);
  EXPECT_TRUE(run(whole).complete);
  EXPECT_TRUE(read_text(dir / "whole.h5") == read_text(dir / "whole_first.h5"))
      << "a resumed store differs from the uninterrupted one";
  for (const char* left : {".journal", ".partial", ".lock", ".journal.tmp"})
    EXPECT_FALSE(fs::exists(dir / ("whole.h5" + std::string(left)))) << left << " left behind";
}

TEST(Run, ResumeRefusesAnotherDescriptionOrChangedInputs) {
  const auto dir = scratch_dir();
  const auto store = (dir / "r.h5").string();
  RunOptions stop;
  stop.stop_after_frames = 1;
  run(parse(description(store, "dims = [0]\n")), stop);
  try {
    run(parse(description(store, "dims = [0, 1]\n")));
    FAIL() << "resumed a store written from another description";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("different run description"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--restart"), std::string::npos);
  }
  RunOptions restart;
  restart.restart = true;
  EXPECT_TRUE(run(parse(description(store, "dims = [0, 1]\n")), restart).complete);

  // A stored frame whose bytes changed is found by its checksum.
  const auto frames = dir / "frames";
  fs::copy(inputs().frames_dir, frames);
  auto text = description(store, "dims = [0]\n");
  text.replace(text.find(inputs().frames_dir), inputs().frames_dir.size(), frames.string());
  run(parse(text), [&] { RunOptions o; o.restart = true; o.stop_after_frames = 16; return o; }());
  fs::copy_file(frames / "frame_0001.png", frames / "frame_0000.png", fs::copy_options::overwrite_existing);
  try {
    run(parse(text));
    FAIL() << "resumed over a changed frame";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame_0000.png changed"), std::string::npos) << e.what();
  }
}

TEST(Run, PlannerComputesOnlyWhatIsAsked) {
  const auto dir = scratch_dir();
  auto beta0 = parse(description((dir / "b0.h5").string(), "dims = [0]\nw2 = [0]\n"));
  auto plan0 = make_plan(beta0);
  EXPECT_FALSE(plan0.engine_dims.has(1));
  EXPECT_FALSE(plan0.heatmap);
  EXPECT_NE(format_plan(plan0, beta0).find("dim 1 not computed"), std::string::npos);
  run(beta0);
  Store s((dir / "b0.h5").string(), Store::Mode::read);
  EXPECT_FALSE(s.exists("/diagrams/dim1"));
  EXPECT_FALSE(s.exists("/series/tp1"));
  EXPECT_FALSE(s.exists("/series/w2_1"));
  EXPECT_FALSE(s.exists("/distances"));
  EXPECT_EQ(s.read<std::int64_t>("/run/engine_dims"), (std::vector<std::int64_t>{0}));

  // No distances when none are asked for.
  auto none = parse(description((dir / "n.h5").string(), "dims = [0, 1]\n"));
  EXPECT_NE(format_plan(make_plan(none), none).find("no distances"), std::string::npos);

  // Frames outside the selection are never read: a corrupt one there does not matter.
  const auto frames = dir / "frames";
  fs::copy(inputs().frames_dir, frames);
  write_text(frames / "frame_0002.png", "not a png");
  auto text = description((dir / "sel.h5").string(), "dims = [0]\n", "[select]\nfirst = 10\nlast = 50\nstride = 4\n");
  text.replace(text.find(inputs().frames_dir), inputs().frames_dir.size(), frames.string());
  auto sel = parse(text);
  auto plan = make_plan(sel);
  EXPECT_EQ(plan.frames.size(), 11u);
  EXPECT_DOUBLE_EQ(plan.frame_spacing, 4.0 / 30);
  EXPECT_TRUE(run(sel).complete);
  Store ss((dir / "sel.h5").string(), Store::Mode::read);
  auto index = ss.read<std::int64_t>("/frames/index");
  EXPECT_EQ(index.front(), 10);
  EXPECT_EQ(index.back(), 50);
  EXPECT_EQ(index[1], 14);
}

TEST(Run, BadFrameNamesItsFileAndKeepsTheFramesBefore) {
  const auto dir = scratch_dir();
  const auto frames = dir / "frames";
  fs::copy(inputs().frames_dir, frames);
  write_text(frames / "frame_0021.png", "garbage");
  auto text = description((dir / "bad.h5").string(), "dims = [0]\nw2 = [0]\n");
  text.replace(text.find(inputs().frames_dir), inputs().frames_dir.size(), frames.string());
  try {
    run(parse(text));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame_0021.png"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "bad.h5"));
  Store s((dir / "bad.h5.partial").string(), Store::Mode::read);
  EXPECT_EQ(frames_done(s), 21);  // frames 0..20 are stored; fixing 21 resumes there
}

TEST(Run, StoreLayoutIsConsistent) {
  const auto dir = scratch_dir();
  auto d = parse(description((dir / "l.h5").string(), kFull));
  run(d);
  Store s((dir / "l.h5").string(), Store::Mode::read);
  EXPECT_EQ(s.attr_string("/", "format"), "forcescape-store");
  EXPECT_EQ(s.attr_int("/", "complete"), 1);
  EXPECT_EQ(s.read_string("/run/description"), d.text);
  EXPECT_EQ(s.read<std::uint32_t>("/frames/crc32")[5], file_crc32(inputs().frames_dir + "/frame_0005.png"));
  const auto tp0 = s.read<double>("/series/tp0");
  const auto n1 = s.read<double>("/series/n1");
  ASSERT_EQ(tp0.size(), 96u);
  for (std::int64_t k : {0, 17, 95}) {
    auto dg = read_frame_diagram(s, k);
    double tp = 0;
    std::size_t c1 = 0;
    for (const auto& p : dg.points) {
      if (p.dim == 0) tp += p.birth - p.death;
      c1 += p.dim == 1;
    }
    EXPECT_NEAR(tp, tp0[static_cast<std::size_t>(k)], 1e-9 * std::abs(tp));
    EXPECT_EQ(static_cast<double>(c1), n1[static_cast<std::size_t>(k)]);
  }
  auto w2 = s.read<double>("/series/w2_0");
  EXPECT_TRUE(std::isnan(w2[0]));
  EXPECT_GT(w2[1], 0);
  auto hm = s.read<double>("/distances/heatmap_dim0");
  ASSERT_EQ(hm.size(), 30u * 30u);
  EXPECT_EQ(hm[0], 0);
  EXPECT_DOUBLE_EQ(hm[1], w2[1]);        // W2(frame 0, frame 1) is the series' first value
  EXPECT_EQ(hm[3 * 30 + 7], hm[7 * 30 + 3]);
  EXPECT_GT(s.attr_int("/events", "count"), 0);
  EXPECT_TRUE(s.exists("/previews/raw"));
}

// A DEM run on the real LAMMPS shear sample: classical measures beside the topology,
// and interrupt + resume over a streamed dump pair (frames read past, not recomputed).
TEST(DemRun, RealShearSampleResumesToTheSameContent) {
  const fs::path data = fs::path(FORCESCAPE_SHARED_DATA) / "dem" / "B_shear";
  if (!fs::exists(data / "B_shear_particles.dump")) FORCESCAPE_MISSING_DATA() << "no shared DEM data at " << data;
  const auto dir = scratch_dir();
  auto text = [&](const std::string& store) {
    return "[run]\nstore = \"" + store + "\"\nchunk = 2\n[dem]\natoms = \"" +
           (data / "B_shear_particles.dump").string() + "\"\ncontacts = \"" +
           (data / "B_shear_contacts.dump").string() +
           "\"\ncolumns = \"id1=2,id2=3,fn=5,fnx=6,fny=7,fnz=8,ftx=9,fty=10,ftz=11,ft=12\"\n"
           "wall_types = [3, 4]\nmu = 0.5\n[compute]\ndims = [0, 1]\nclassical = true\ndynamic = true\nw2 = [0]\n";
  };
  auto whole = parse(text((dir / "w.h5").string()));
  auto plan = make_plan(whole);
  EXPECT_EQ(plan.sequence_frames, 8);
  EXPECT_EQ(plan.timesteps.front(), 290000);
  run(whole);
  auto cut = parse(text((dir / "c.h5").string()));
  RunOptions stop;
  stop.stop_after_frames = 3;
  EXPECT_EQ(run(cut, stop).frames_computed, 4);
  auto rest = run(cut);
  EXPECT_EQ(rest.frames_resumed, 4);
  EXPECT_EQ(rest.frames_computed, 4);
  expect_same_exports(export_contents(dir / "w.h5", dir / "ew"), export_contents(dir / "c.h5", dir / "ec"));
  Store s((dir / "w.h5").string(), Store::Mode::read);
  // n_contacts of the first frame: the README's 487 rows, all between particles.
  EXPECT_EQ(s.read<double>("/series/n_contacts")[0], 487);
  EXPECT_EQ(s.read<std::int64_t>("/frames/timestep")[7], 1420000);
  auto coord = s.read<double>("/series/coordination");
  EXPECT_DOUBLE_EQ(coord[0], 2.0 * 487 / 532);
  EXPECT_TRUE(s.exists("/inputs/dem/atoms"));
  // Dynamic measures against the previous frame: undefined on the first, then defined
  // (the resumed half read its previous frame again: the exports above are equal).
  auto broken = s.read<double>("/series/broken_ratio");
  ASSERT_EQ(broken.size(), 8u);
  EXPECT_TRUE(std::isnan(broken[0]));
  for (std::size_t k = 1; k < 8; ++k) EXPECT_TRUE(broken[k] >= 0 && broken[k] <= 1) << k;
}

// ---- Nothing lost (issue 12): one writer, no output over an input, no store on a failed start

#include <fcntl.h>
#include <sys/file.h>

namespace {
std::string error_of(const RunDescription& d, RunOptions o = {}) {
  try {
    run(d, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(RunSafety, SecondWriterIsRefusedNamingTheHolder) {
  const auto dir = scratch_dir();
  const auto store = (dir / "l.h5").string();
  // Another run holds the lock (flock conflicts between two open files, even in one process).
  const int fd = ::open((store + ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  ASSERT_EQ(::write(fd, "4242\n", 5), 5);
  for (bool restart : {false, true}) {
    RunOptions o;
    o.restart = restart;
    const auto msg = error_of(parse(description(store, "dims = [0]\n")), o);
    EXPECT_NE(msg.find("process 4242"), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(store + ".journal"));
  }
  ::close(fd);
  EXPECT_TRUE(run(parse(description(store, "dims = [0]\n"))).complete);
  EXPECT_FALSE(fs::exists(store + ".lock"));  // removed at the end of the run
}

TEST(RunSafety, NoOutputIsAnInputOrAnotherOutput) {
  const auto dir = scratch_dir();
  const auto& in = inputs();
  // A copy of the signal file, so that a failure of the check cannot damage the suite's.
  const auto sig = dir / "sig.csv";
  fs::copy_file(in.signals_csv, sig);
  auto with_signal = [&](std::string text) {
    for (std::size_t k; (k = text.find(in.signals_csv)) != std::string::npos;)
      text.replace(k, in.signals_csv.size(), sig.string());
    return text;
  };
  const std::string before = read_text(sig);
  // report = the run's own signal file
  auto d = parse(with_signal(description((dir / "a.h5").string(), "dims = [0]\n")));
  d.report = sig.string();
  auto msg = error_of(d);
  EXPECT_NE(msg.find("would overwrite an input of the run (signal 'force'"), std::string::npos) << msg;
  EXPECT_EQ(read_text(sig), before);
  // store = the run description, with --restart; through a symlink too
  const auto desc = dir / "a2.toml";
  write_text(desc, with_signal(description(desc.string(), "dims = [0]\n")));
  RunOptions restart;
  restart.restart = true;
  msg = error_of(load_run_description(desc.string()), restart);
  EXPECT_NE(msg.find("the store would overwrite an input of the run (the run description"), std::string::npos) << msg;
  fs::create_symlink(sig, dir / "link.h5");
  msg = error_of(parse(with_signal(description((dir / "link.h5").string(), "dims = [0]\n"))), restart);
  EXPECT_NE(msg.find("would overwrite an input"), std::string::npos) << msg;
  EXPECT_EQ(read_text(sig), before);
  // report = store
  d = parse(with_signal(description((dir / "b.h5").string(), "dims = [0]\n")));
  d.report = (dir / "b.h5").string();
  msg = error_of(d);
  EXPECT_NE(msg.find("the report and the store are the same path"), std::string::npos) << msg;
  // an output over a frame
  d = parse(with_signal(description((dir / "c.h5").string(), "dims = [0]\n")));
  d.report = (fs::path(in.frames_dir) / "frame_0003.png").string();
  msg = error_of(d);
  EXPECT_NE(msg.find("would overwrite an input of the run (a frame"), std::string::npos) << msg;
  for (const char* name : {"a.h5", "b.h5", "c.h5", "a.h5.journal", "b.h5.journal", "c.h5.journal"})
    EXPECT_FALSE(fs::exists(dir / name)) << name;
}

TEST(RunSafety, AFailedStartLeavesNoStoreAndBlocksNothing) {
  const auto dir = scratch_dir();
  const auto store = (dir / "f.h5").string();
  auto text = description(store, "dims = [0]\n");
  auto bad = text;
  bad.replace(bad.find("column = \"force\""), 16, "column = \"forse\"");
  const auto msg = error_of(parse(bad));
  EXPECT_NE(msg.find("forse"), std::string::npos) << msg;
  for (const char* left : {"", ".journal", ".partial", ".lock", ".journal.tmp"})
    EXPECT_FALSE(fs::exists(store + left)) << left << " left behind";
  // A first frame that cannot be read: nothing is kept either.
  const auto frames = dir / "frames";
  fs::copy(inputs().frames_dir, frames);
  write_text(frames / "frame_0000.png", "garbage");
  auto t2 = text;
  t2.replace(t2.find(inputs().frames_dir), inputs().frames_dir.size(), frames.string());
  EXPECT_NE(error_of(parse(t2)).find("frame_0000.png"), std::string::npos);
  for (const char* left : {"", ".journal", ".partial", ".lock"})
    EXPECT_FALSE(fs::exists(store + left)) << left << " left behind";
  // The corrected description runs at once (no --restart needed).
  EXPECT_TRUE(run(parse(text)).complete);
}

TEST(RunSafety, StopInsideAChunkKeepsEveryFrameAndResumesIdentically) {
  const auto dir = scratch_dir();
  auto whole = parse(description((dir / "w.h5").string(), kFull));
  RunOptions one;
  one.threads = 1;
  const auto plain = run(whole, one);
  fs::rename(dir / "w.h5", dir / "w0.h5");
  // A stop flag raised while frames compute: the run stops frame by frame, not at the end
  // of its chunk, and keeps every frame it finished. Raised a quarter into the frames'
  // time of the run above (at most 40 ms): a fixed 40 ms had become longer than the
  // frames take, and a stop in the analysis ends the process (exit 130) by design.
  const double frames_s = plain.seconds - plain.stage.analysis - plain.stage.report;
  const auto delay = std::chrono::microseconds(
      std::clamp<std::int64_t>(static_cast<std::int64_t>(0.25e6 * frames_s), 1000, 40000));
  std::atomic<bool> stop{false};
  RunOptions o;
  o.stop = &stop;
  o.threads = 1;
  std::thread raiser([&] {
    std::this_thread::sleep_for(delay);
    stop = true;
  });
  auto first = run(whole, o);
  raiser.join();
  ASSERT_TRUE(first.interrupted) << "the run finished in " << delay.count() << " us";
  std::printf("stopped after %lld frames (chunk 16)\n", static_cast<long long>(first.frames_computed));
  auto rest = run(whole);
  EXPECT_TRUE(rest.complete);
  EXPECT_EQ(rest.frames_resumed, first.frames_computed);
  // Same bytes: the HDF5 file is written in whole chunks whatever the journal's records.
  EXPECT_TRUE(read_text(dir / "w.h5") == read_text(dir / "w0.h5"))
      << "a store stopped inside a chunk and resumed differs from the uninterrupted one";

  // Deterministically inside a chunk: a bad frame 21 (chunk 16) stops the run with frames
  // 0..20 journaled; once the frame is repaired the same command resumes at 21.
  const auto frames = dir / "frames";
  fs::copy(inputs().frames_dir, frames);
  auto text = description((dir / "x.h5").string(), kFull);
  text.replace(text.find(inputs().frames_dir), inputs().frames_dir.size(), frames.string());
  auto x = parse(text);
  run(x);
  fs::rename(dir / "x.h5", dir / "x0.h5");
  const auto good = read_text(frames / "frame_0021.png");
  write_text(frames / "frame_0021.png", "garbage");
  EXPECT_NE(error_of(x).find("frame_0021.png"), std::string::npos);
  write_text(frames / "frame_0021.png", good);
  auto resumed = run(x);
  EXPECT_EQ(resumed.frames_resumed, 21);
  EXPECT_TRUE(read_text(dir / "x.h5") == read_text(dir / "x0.h5"))
      << "a store resumed from a journal record that ends inside a chunk differs";
}

// issue 14: a report frame out of the selection was clamped (report.frame) or dropped
// (report.diagram_frames) without a word; now the planner refuses it, naming the line.
TEST(Run, ReportFrameOutOfTheSelectionIsRefused) {
  const auto dir = scratch_dir();
  for (const std::string& report : {std::string("[report]\nframe = 500\n"), std::string("[report]\ndiagram_frames = [1, 96]\n")}) {
    auto text = description((dir / "rf.h5").string(), "dims = [0]\n");
    text.replace(text.find("chunk = 16\n"), 11, "chunk = 16\nreport = \"" + (dir / "r.html").string() + "\"\n");
    const auto d = parse(text + report);
    try {
      make_plan(d);
      ADD_FAILURE() << "accepted " << report;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("but the selection holds 96 frames (valid: 0..95)"), std::string::npos) << m;
      EXPECT_NE(m.find(report.find("diagram") != std::string::npos ? "report.diagram_frames: frame 96" : "report.frame = 500"),
                std::string::npos) << m;
    }
  }
}

// Issue 16, item 5: changing only the analysis never recomputes the frames.
TEST(RunReanalyse, EditingTheAnalysisReusesEveryFrame) {
  const auto dir = scratch_dir();
  const auto store = (dir / "a.h5").string();
  run(parse(description(store, kFull)));
  std::string edited = kFull;
  edited.replace(edited.find("max_lag = 10"), 12, "max_lag = 7");
  edited.replace(edited.find("before = 6"), 10, "before = 5");
  edited.replace(edited.find("surrogates = 19"), 15, "surrogates = 9  # fewer");
  auto text2 = description(store, "# a comment\n" + edited);
  text2.replace(text2.find("[run]\n"), 6, "[run]\nname = \"a second look\"\n");
  auto d2 = parse(text2);
  auto again = run(d2);
  EXPECT_TRUE(again.complete);
  EXPECT_EQ(again.frames_computed, 0);
  EXPECT_EQ(again.frames_resumed, 96);
  {
    Store s(store, Store::Mode::read);
    EXPECT_EQ(s.read_string("/run/description"), d2.text);
    EXPECT_EQ(s.read<std::int64_t>("/correlation/force__tp0/lag").size(), 15u);  // 2 * 7 + 1
  }
  // The same bytes as a fresh run of the edited description.
  fs::rename(store, dir / "reanalysed.h5");
  RunOptions restart;
  restart.restart = true;
  EXPECT_EQ(run(d2, restart).frames_computed, 96);
  EXPECT_TRUE(read_text(store) == read_text(dir / "reanalysed.h5"))
      << "a reanalysed store differs from a fresh run of the same description";
  // A change that alters the frames is refused (no silent reuse).
  const auto msg = error_of(parse(description(store, "dims = [0]\n")));
  EXPECT_NE(msg.find("different run description (its frames differ"), std::string::npos) << msg;
  // An unfinished run whose analysis is then edited resumes with its frames.
  const auto store2 = (dir / "b.h5").string();
  RunOptions stop;
  stop.stop_after_frames = 40;
  EXPECT_TRUE(run(parse(description(store2, kFull)), stop).interrupted);
  auto rest = run(parse(description(store2, edited)));
  EXPECT_TRUE(rest.complete);
  EXPECT_EQ(rest.frames_resumed, 48);
  EXPECT_EQ(rest.frames_computed, 48);
}

// Issue 16, item 5: the heat map is an analysis of the stored diagrams: editing its window
// or its dim (a stored one) recomputes no frame; a dim that would add a stored one does.
TEST(RunReanalyse, EditingTheHeatMapReusesEveryFrame) {
  const auto dir = scratch_dir();
  const auto store = (dir / "h.h5").string();
  run(parse(description(store, kFull)));
  std::string edited = kFull;
  edited.replace(edited.find("heatmap = [0, 30]"), 17, "heatmap = [4, 12]\nheatmap_dim = 1");
  const auto d2 = parse(description(store, edited));
  const auto again = run(d2);
  EXPECT_TRUE(again.complete);
  EXPECT_EQ(again.frames_computed, 0);
  {
    Store s(store, Store::Mode::read);
    EXPECT_EQ(s.attr_int("/distances/heatmap_dim1", "first"), 4);
    EXPECT_EQ(s.attr_int("/distances/heatmap_dim1", "count"), 12);
  }
  fs::rename(store, dir / "reanalysed.h5");
  RunOptions restart;
  restart.restart = true;
  EXPECT_EQ(run(d2, restart).frames_computed, 96);
  EXPECT_TRUE(read_text(store) == read_text(dir / "reanalysed.h5"))
      << "a store whose heat map was redone differs from a fresh run of the same description";
  // dims [0] with no w2 store only dim 0: a heat map of dim 1 makes dim 1 stored, so the
  // frames differ and the old store is refused, not silently reused.
  const auto s3 = (dir / "h3.h5").string();
  run(parse(description(s3, "dims = [0]\n")));
  const auto msg = error_of(parse(description(s3, "dims = [0]\nheatmap = [0, 10]\nheatmap_dim = 1\n")));
  EXPECT_NE(msg.find("different run description (its frames differ"), std::string::npos) << msg;
}

// Issue 16, item 5: a failed correlation is reported, the rest of the analysis is kept.
TEST(RunReanalyse, AConstantSeriesFailsItsCorrelationOnly) {
  const auto dir = scratch_dir();
  const auto flat = dir / "flat.csv";
  {
    std::string csv = "time,level\n";
    for (int k = 0; k < 200; ++k) csv += std::to_string(k * 0.02) + ",5\n";
    write_text(flat, csv);
  }
  auto text = description((dir / "c.h5").string(), "dims = [0]\n",
                          "[correlate]\npairs = [\"flat:tp0\", \"force:tp0\"]\nmax_lag = 5\n"
                          "[signals.flat]\nfile = \"" + flat.string() + "\"\ntime = \"time\"\ncolumn = \"level\"\n");
  text.replace(text.find("[run]\n"), 6, "[run]\nreport = \"" + (dir / "c.html").string() + "\"\n");
  auto sum = run(parse(text));
  EXPECT_TRUE(sum.complete);
  Store s((dir / "c.h5").string(), Store::Mode::read);
  ASSERT_TRUE(s.has_attr("/correlation/flat__tp0", "error"));
  EXPECT_FALSE(s.exists("/correlation/flat__tp0/r"));
  EXPECT_TRUE(s.exists("/correlation/force__tp0/r"));
  const auto html = read_text(dir / "c.html");
  EXPECT_NE(html.find("not computed: "), std::string::npos);
  auto ex = export_contents(dir / "c.h5", dir / "ex");
  EXPECT_NE(ex["correlations.csv"].find("flat,tp0,,,,,,,,,,,,\""), std::string::npos) << ex["correlations.csv"];
}

// Issue 14, item 2: the run checks each frame's complex against the memory budget.
#include "forcescape/io/budget.hpp"
TEST(RunSafety, AFrameAboveTheMemoryBudgetIsRefusedBeforeItIsBuilt) {
  const auto dir = scratch_dir();
  const auto store = (dir / "m.h5").string();
  forcescape::io::set_memory_budget(64 * 1024);  // 80x80 frames need about 0.5 MB
  const auto msg = error_of(parse(description(store, "dims = [0, 1]\n")));
  forcescape::io::set_memory_budget(0);
  EXPECT_NE(msg.find("frame_0000.png: the cubical complexes of 80x80 pixels"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--memory-budget"), std::string::npos) << msg;
  for (const char* left : {"", ".journal", ".partial", ".lock"}) EXPECT_FALSE(fs::exists(store + left)) << left;
}

// Issue 16, item 4: correlating differences (the thesis' d2P against d2TP1).
#include "forcescape/correlate/lag_correlation.hpp"
TEST(RunReanalyse, SecondDifferencesAreCorrelatedWhenAsked) {
  const auto dir = scratch_dir();
  const auto store = (dir / "d.h5").string();
  run(parse(description(store, "dims = [0, 1]\n", "[correlate]\npairs = [\"force:tp1\"]\nmax_lag = 6\ndifference = 2\n")));
  Store s(store, Store::Mode::read);
  auto x = read_series(s, "force"), y = read_series(s, "tp1");
  for (int k = 0; k < 2; ++k)
    for (auto* v : {&x, &y}) {
      for (std::size_t i = 0; i + 1 < v->size(); ++i) (*v)[i] = (*v)[i + 1] - (*v)[i];
      v->pop_back();
    }
  forcescape::correlate::LagCorrelationOptions lo;
  lo.max_lag = 6;
  const auto want = forcescape::correlate::lag_correlation(x, y, lo);
  EXPECT_EQ(s.read<double>("/correlation/force__tp1/r"), want.r);
  EXPECT_EQ(s.attr_int("/correlation/force__tp1", "difference"), 2);
  EXPECT_EQ(s.attr_int("/correlation/force__tp1", "first_frame"), 2);
  EXPECT_EQ(s.attr_int("/correlation/force__tp1", "n"), 94);
}

// Issue 16, item 4: the report plots every series it correlates (n0 was missing).
TEST(RunReanalyse, TheReportPlotsEverySeriesItCorrelates) {
  const auto dir = scratch_dir();
  auto text = description((dir / "r.h5").string(), "dims = [0, 1]\n",
                          "[correlate]\npairs = [\"force:n0\", \"velocity:n1\"]\nmax_lag = 4\n");
  text.replace(text.find("[run]\n"), 6, "[run]\nreport = \"" + (dir / "r.html").string() + "\"\n");
  run(parse(text));
  const auto html = read_text(dir / "r.html");
  EXPECT_NE(html.find("series-n0"), std::string::npos);
  EXPECT_NE(html.find("series-n1"), std::string::npos);
}

// Issue 16, item 4: signal files gzipped like the dumps, and a units row kept as units.
#include <zlib.h>
TEST(RunReanalyse, GzippedSignalWithUnitsRowIsReadAndItsUnitsKept) {
  const auto dir = scratch_dir();
  std::string csv = "time,force\n(s),(N)\n";
  for (int k = 0; k < 200; ++k) csv += std::to_string(k * 0.02) + "," + std::to_string(3 + (k % 7)) + "\n";
  write_text(dir / "plain.csv", csv);
  {
    gzFile gz = gzopen((dir / "sig.csv.gz").c_str(), "wb");
    ASSERT_NE(gz, nullptr);
    ASSERT_EQ(gzwrite(gz, csv.data(), static_cast<unsigned>(csv.size())), static_cast<int>(csv.size()));
    gzclose(gz);
  }
  auto with = [&](const fs::path& store, const fs::path& file) {
    return "[run]\nstore = \"" + store.string() + "\"\n[frames]\nsource = \"" + inputs().frames_dir +
           "\"\nrate = 30.0\n[signals.load]\nfile = \"" + file.string() +
           "\"\ntime = \"time\"\ncolumn = \"force\"\n[compute]\ndims = [0]\n";
  };
  run(parse(with(dir / "p.h5", dir / "plain.csv")));
  run(parse(with(dir / "g.h5", dir / "sig.csv.gz")));
  Store p((dir / "p.h5").string(), Store::Mode::read), g((dir / "g.h5").string(), Store::Mode::read);
  EXPECT_EQ(p.read<double>("/signals/load"), g.read<double>("/signals/load"));
  EXPECT_EQ(g.attr_string("/signals/load", "units"), "(N)");
  // Cut short: one line naming the file.
  const auto bytes = read_text(dir / "sig.csv.gz");
  write_text(dir / "cut.csv.gz", bytes.substr(0, bytes.size() / 2));
  const auto msg = error_of(parse(with(dir / "c.h5", dir / "cut.csv.gz")));
  EXPECT_NE(msg.find("cut.csv.gz: corrupt or truncated gzip stream"), std::string::npos) << msg;
}

// Issue 16, item 4: measures over the points living longer than min_lifespan, with or
// without the essential classes; the stored diagrams stay whole.
TEST(RunReanalyse, MinLifespanAndEssentialsFilterTheMeasuresOnly) {
  const auto dir = scratch_dir();
  const auto store = (dir / "f.h5").string();
  run(parse(description(store, "dims = [0, 1]\nmeasures = [\"tp\", \"count\"]\nmin_lifespan = 2.5\nessentials = false\n")));
  Store s(store, Store::Mode::read);
  const auto tp0 = s.read<double>("/series/tp0"), n0 = s.read<double>("/series/n0"), n1 = s.read<double>("/series/n1");
  bool some_dropped = false;
  for (std::int64_t k = 0; k < 96; k += 7) {
    const auto dg = read_frame_diagram(s, k);
    double tp = 0;
    std::size_t n0k = 0, n1k = 0, all0 = 0;
    for (const auto& p : dg.points) {
      all0 += p.dim == 0;
      if (p.essential || !(p.birth - p.death > 2.5)) continue;
      if (p.dim == 0) tp += p.birth - p.death, ++n0k;
      if (p.dim == 1) ++n1k;
    }
    EXPECT_DOUBLE_EQ(tp0[static_cast<std::size_t>(k)], tp) << k;
    EXPECT_EQ(n0[static_cast<std::size_t>(k)], static_cast<double>(n0k)) << k;
    EXPECT_EQ(n1[static_cast<std::size_t>(k)], static_cast<double>(n1k)) << k;
    some_dropped |= n0k < all0;
  }
  EXPECT_TRUE(some_dropped) << "the filter dropped nothing: the test checks nothing";
  try {
    parse(description((dir / "g.h5").string(), "dims = [0]\nmin_lifespan = -1\n"));
    ADD_FAILURE() << "min_lifespan = -1 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("compute.min_lifespan must be"), std::string::npos) << e.what();
  }
}

// Issue 16, item 2: moving-window correlation and predictive power in a run description.
#include "forcescape/correlate/moving_correlation.hpp"
#include "forcescape/correlate/predictive_power.hpp"
TEST(RunReanalyse, MovingWindowAndPredictivePowerAreRunKeys) {
  const auto dir = scratch_dir();
  auto text = description((dir / "w.h5").string(), "dims = [0]\nw2 = [0]\n",
                          "[correlate]\npairs = [\"force:tp0\"]\nmax_lag = 4\nwindow = 20\nwindow_step = 5\n"
                          "window_lag = 2\n[events]\nvelocity = \"velocity\"\npredict = [\"tp0\", \"w2_0\"]\n"
                          "horizon = 6\nbootstrap = 50\n");
  text.replace(text.find("[run]\n"), 6, "[run]\nreport = \"" + (dir / "w.html").string() + "\"\n");
  run(parse(text));
  Store s((dir / "w.h5").string(), Store::Mode::read);
  // The window r equals the library's on the stored series.
  const auto x = read_series(s, "force"), y = read_series(s, "tp0");
  forcescape::correlate::MovingWindowOptions mo;
  mo.window = 20;
  mo.step = 5;
  mo.lag = 2;
  const auto want = forcescape::correlate::moving_correlation(x, y, mo);
  const auto r = s.read<double>("/correlation/force__tp0/window/r");
  const auto centre = s.read<std::int64_t>("/correlation/force__tp0/window/centre");
  ASSERT_EQ(r.size(), want.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_EQ(centre[i], static_cast<std::int64_t>(want[i].center));
    if (std::isnan(want[i].r)) EXPECT_TRUE(std::isnan(r[i])); else EXPECT_EQ(r[i], want[i].r);
  }
  // The AUC equals the library's for the stored events.
  const auto st = s.read<std::int64_t>("/events/start"), en = s.read<std::int64_t>("/events/end");
  ASSERT_FALSE(st.empty()) << "the synthetic slider has no slip: the test checks nothing";
  std::vector<forcescape::correlate::EventSpan> spans;
  for (std::size_t i = 0; i < st.size(); ++i)
    spans.push_back({static_cast<std::size_t>(st[i]), static_cast<std::size_t>(en[i])});
  forcescape::correlate::PredictionOptions po;
  po.horizon = 6;
  po.bootstrap = 50;
  const auto pp = forcescape::correlate::slip_predictive_power(y, spans, po);
  EXPECT_EQ(s.attr_double("/events/predict/tp0", "auc"), pp.roc.auc);
  EXPECT_EQ(s.attr_double("/events/predict/tp0", "boot_low"), pp.boot_low);
  EXPECT_TRUE(s.exists("/events/predict/w2_0"));
  const auto html = read_text(dir / "w.html");
  EXPECT_NE(html.find("Predictive power for the coming slip"), std::string::npos);
  EXPECT_NE(html.find("mw-force__tp0"), std::string::npos);
}

// Issue 17, item 1: change maps. Frames 0-4 are one frame, frames 5-9 the same with a
// known region R darkened: every map is empty but the one of the pair (4, 5), whose mass
// is W_1 and lies mostly in R, and the store resumes to the same bytes.
#include "forcescape/imaging/image_io.hpp"
TEST(RunChangeMaps, TheMassOfAChangeLiesWhereTheFrameChanged) {
  const auto dir = scratch_dir();
  const auto frames = dir / "frames";
  fs::create_directories(frames);
  const auto base = forcescape::imaging::read_grey_image((fs::path(inputs().frames_dir) / "frame_0010.png").string());
  ASSERT_EQ(base.bits, 8);
  const std::int64_t rx0 = 40, ry0 = 10, rx1 = 70, ry1 = 45;  // R: x in [40, 70), y in [10, 45)
  for (int k = 0; k < 10; ++k) {
    auto g = base;
    if (k >= 5)
      for (std::int64_t y = ry0; y < ry1; ++y)
        for (std::int64_t x = rx0; x < rx1; ++x) g.u8[static_cast<std::size_t>(y * g.width + x)] /= 2;
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", k);
    forcescape::imaging::write_png((frames / name).string(), g);
  }
  const auto text = "[run]\nstore = \"" + (dir / "c.h5").string() + "\"\nchunk = 4\n[frames]\nsource = \"" +
                    frames.string() + "\"\n[preprocess]\nthreshold = \"none\"\nrescale = \"none\"\nclose_radius = 0\n"
                    "[compute]\ndims = [0, 1]\nw2 = [0, 1]\nq = 1\nchange_maps = true\nchange_block = 8\n";
  run(parse(text));
  Store s((dir / "c.h5").string(), Store::Mode::read);
  for (int dim : {0, 1}) {
    const std::string g = "/changes/dim" + std::to_string(dim);
    const auto off = s.read<std::int64_t>(g + "/offsets");
    const auto x = s.read<std::int64_t>(g + "/x"), y = s.read<std::int64_t>(g + "/y");
    const auto cost = s.read<double>(g + "/cost"), raster = s.read<double>(g + "/raster");
    const auto w = s.read<double>("/series/w2_" + std::to_string(dim));
    const auto nx = s.attr_int(g, "nx"), ny = s.attr_int(g, "ny");
    EXPECT_EQ(nx, 10);  // 80 / 8
    ASSERT_EQ(off.size(), 11u);
    for (std::size_t k = 1; k < 10; ++k) {
      double mass = 0, inside = 0, near = 0, ras = 0;
      for (auto i = off[k]; i < off[k + 1]; ++i) {
        mass += cost[static_cast<std::size_t>(i)];
        const auto xi = x[static_cast<std::size_t>(i)], yi = y[static_cast<std::size_t>(i)];
        if (xi >= rx0 && xi < rx1 && yi >= ry0 && yi < ry1) inside += cost[static_cast<std::size_t>(i)];
        if (xi >= rx0 - 3 && xi < rx1 + 3 && yi >= ry0 - 3 && yi < ry1 + 3) near += cost[static_cast<std::size_t>(i)];
      }
      for (std::int64_t c = 0; c < nx * ny; ++c) ras += raster[static_cast<std::size_t>(k) * static_cast<std::size_t>(nx * ny) + static_cast<std::size_t>(c)];
      EXPECT_NEAR(mass, w[k], 1e-9 * std::max(1.0, w[k])) << "dim " << dim << " pair " << k;  // q = 1: mass = W_1
      EXPECT_NEAR(ras, mass, 1e-9 * std::max(1.0, mass));
      if (k != 5) {
        EXPECT_EQ(mass, 0) << "dim " << dim << " pair " << k << ": nothing changed there";
      } else {
        ASSERT_GT(mass, 0);
        const double area = static_cast<double>((rx1 - rx0) * (ry1 - ry0)) / (80.0 * 80.0);
        std::printf("dim %d: W_1 = %g, %.1f%% of the map in the changed region R (%.1f%% of the frame), "
                    "%.1f%% within 3 pixels of it\n", dim, mass, 100 * inside / mass, 100 * area, 100 * near / mass);
        // A darkened region moves the births inside it and the saddles where its clusters
        // meet the unchanged frame, some a disk radius away: the mass is in R or near it,
        // not spread over the frame. Measured (q = 1): dims 0/1 68/70% in R (16% of the
        // frame: 4.1-4.2x its share), 86/88% within 3 pixels of R. Required with margin:
        // 3x the share in R, 80% within 3 pixels.
        EXPECT_GE(inside / mass, 3 * area) << "dim " << dim;
        EXPECT_GE(near / mass, 0.8) << "dim " << dim;
      }
    }
    EXPECT_TRUE(std::isnan(raster[0]));  // frame 0 has no earlier frame
  }
  // Resumed after a stop: the same bytes (the maps travel in the journal).
  fs::rename(dir / "c.h5", dir / "c0.h5");
  RunOptions stop;
  stop.restart = true;
  stop.stop_after_frames = 5;
  EXPECT_TRUE(run(parse(text), stop).interrupted);
  run(parse(text));
  EXPECT_TRUE(read_text(dir / "c.h5") == read_text(dir / "c0.h5"));
  // A second look (only the analysis changed) keeps the maps: the same bytes as a fresh run.
  const auto text2 = text + "[correlate]\npairs = [\"w2_0:tp0\"]\nmax_lag = 2\n";
  EXPECT_EQ(run(parse(text2)).frames_computed, 0);
  fs::rename(dir / "c.h5", dir / "c2.h5");
  RunOptions restart;
  restart.restart = true;
  run(parse(text2), restart);
  EXPECT_TRUE(read_text(dir / "c.h5") == read_text(dir / "c2.h5")) << "a reanalysed store lost or changed its maps";
  // Asked for where they cannot be made: one line, before any frame.
  try {
    parse("[run]\nstore = \"x.h5\"\n[frames]\nsource = \"" + frames.string() +
          "\"\n[compute]\ndims = [0]\nchange_maps = true\n");
    ADD_FAILURE() << "change maps without distances accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("change_maps needs the distances"), std::string::npos) << e.what();
  }
}

// Issue 14, item 6: the store records the build that wrote it (version and commit), and a
// store of another build is not reused.
#include "forcescape/commit.hpp"
#include "forcescape/version.hpp"
TEST(RunSafety, AStoreOfAnotherBuildIsRefusedNamingBoth) {
  const auto dir = scratch_dir();
  const auto store = (dir / "v.h5").string();
  run(parse(description(store, "dims = [0]\n")));
  std::string mine;
  {
    Store s(store, Store::Mode::write);
    mine = s.attr_string("/", "forcescape_version");
    s.set_attr("/", "forcescape_version", "0.1.0 (commit 0123456789ab)");
  }
  EXPECT_EQ(mine, std::string(forcescape::version) + " (commit " + forcescape::commit + ")");
  const auto msg = error_of(parse(description(store, "dims = [0]\n")));
  EXPECT_NE(msg.find("written by forcescape 0.1.0 (commit 0123456789ab), this is " + mine), std::string::npos) << msg;
}

#include "forcescape/imaging/frame_source.hpp"
// Issue 16, item 1: mean brightness and mean G^2 beside the topology, over the ROI, from
// the frame as read. The oracle: a Sobel 3x3 / 8 written here (border reflect-101).
TEST(RunReanalyse, ImageMeasuresAreMeanBrightnessAndSobelG2OverTheRoi) {
  const auto dir = scratch_dir();
  auto text = description((dir / "g.h5").string(), "dims = [0]\nimage_measures = true\n");
  text.replace(text.find("close_radius = 1\n"), 17, "close_radius = 1\nroi = \"10,5,60,50\"\n");
  run(parse(text));
  Store s((dir / "g.h5").string(), Store::Mode::read);
  const auto mb = s.read<double>("/series/mean_brightness"), mg = s.read<double>("/series/mean_g2");
  for (std::int64_t k : {0, 37, 95}) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04lld.png", static_cast<long long>(k));
    const auto g = forcescape::imaging::read_grey_image((fs::path(inputs().frames_dir) / name).string(),
                                                        forcescape::imaging::ChannelMix::parse("luminance"));
    auto at = [&](std::int64_t x, std::int64_t y) {  // reflect-101
      if (x < 0) x = -x;
      if (y < 0) y = -y;
      if (x >= g.width) x = 2 * g.width - 2 - x;
      if (y >= g.height) y = 2 * g.height - 2 - y;
      return static_cast<double>(g.u8[static_cast<std::size_t>(x + g.width * y)]);
    };
    double si = 0, sg = 0;
    int n = 0;
    for (std::int64_t y = 5; y < 55; ++y)
      for (std::int64_t x = 10; x < 70; ++x) {
        const double gx = (at(x + 1, y - 1) + 2 * at(x + 1, y) + at(x + 1, y + 1) - at(x - 1, y - 1) -
                           2 * at(x - 1, y) - at(x - 1, y + 1)) / 8;
        const double gy = (at(x - 1, y + 1) + 2 * at(x, y + 1) + at(x + 1, y + 1) - at(x - 1, y - 1) -
                           2 * at(x, y - 1) - at(x + 1, y - 1)) / 8;
        si += at(x, y);
        sg += gx * gx + gy * gy;
        ++n;
      }
    EXPECT_DOUBLE_EQ(mb[static_cast<std::size_t>(k)], si / n) << k;
    EXPECT_NEAR(mg[static_cast<std::size_t>(k)], sg / n, 1e-5 * (sg / n)) << k;
    EXPECT_GT(sg, 0) << "a flat frame: the test checks nothing";
  }
}

// Issue 14.2: `run --dry-run` of a DEM run read the whole dump to count its frames (the
// --help promises "reads file names, no frame"; a 300,000-frame dump took as long to
// plan as to read). A dry plan estimates the count from the file's size and its first
// 64 KB: a dump damaged past that still plans (the real plan refuses it), a gzip dump
// is scaled by its compression ratio, and a file that fits in the sample is counted.
namespace {

// `frames` frames of `atoms` atoms (id type x y z radius), timesteps 1000, 1100, ...
std::string dump_text(int frames, int atoms) {
  std::string s;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 10);
  char row[160];
  for (int f = 0; f < frames; ++f) {
    s += "ITEM: TIMESTEP\n" + std::to_string(1000 + 100 * f) + "\nITEM: NUMBER OF ATOMS\n" +
         std::to_string(atoms) + "\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\nITEM: ATOMS id type x y z radius\n";
    for (int a = 1; a <= atoms; ++a) {
      std::snprintf(row, sizeof row, "%d 1 %.6f %.6f %.6f 0.5\n", a, u(rng), u(rng), u(rng));
      s += row;
    }
  }
  return s;
}

RunDescription dem_description(const fs::path& dir, const fs::path& atoms, const std::string& select = "") {
  return parse_run_description("[run]\nstore = \"" + (dir / "d.h5").string() + "\"\n[dem]\natoms = \"" +
                                   atoms.string() + "\"\ncontacts = \"" + (dir / "c.dump").string() +
                                   "\"\ncolumns = \"id1=1,id2=2,fn=3\"\n" + select + "[compute]\ndims = [0]\n",
                               "dem.toml", "");
}

}  // namespace

TEST(PlanDryRun, DumpFramesAreEstimatedNotRead) {
  const auto dir = scratch_dir();
  // 1,200 frames of 40 atoms (~1.5 KB each, ~1.9 MB), 30 frames of 2,500 atoms (~90 KB
  // each: one frame is more than a sample window)
  for (const auto& [frames, atoms] : {std::pair{1200, 40}, std::pair{30, 2500}}) {
    const auto f = dir / ("a" + std::to_string(atoms) + ".dump");
    write_text(f, dump_text(frames, atoms));
    const auto d = dem_description(dir, f);
    const Plan real = make_plan(d);
    EXPECT_EQ(real.sequence_frames, frames);
    EXPECT_FALSE(real.frames_estimated);
    const Plan dry = make_plan(d, PlanOptions{true});
    EXPECT_TRUE(dry.frames_estimated);
    EXPECT_NEAR(static_cast<double>(dry.sequence_frames), frames, 0.05 * frames) << atoms << " atoms";
    EXPECT_EQ(dry.timesteps.size(), static_cast<std::size_t>(dry.sequence_frames));
    EXPECT_EQ(dry.timesteps[1], atoms == 40 ? 1100 : 1001);  // the step when the sample holds two frames
    EXPECT_NE(format_plan(dry, d).find(": ~" + std::to_string(dry.sequence_frames) + " frames (estimated"),
              std::string::npos) << format_plan(dry, d);
    // damaged mid-file: the real plan reads it and refuses, the dry one does not parse it
    std::string text = read_text(f);
    text.replace(text.size() / 2, 40, "ITEM: TIMESTEP\nnot a timestep at all\n");
    write_text(dir / "damaged.dump", text);
    const auto dd = dem_description(dir, dir / "damaged.dump");
    EXPECT_THROW(make_plan(dd), InputError);
    EXPECT_NO_THROW(make_plan(dd, PlanOptions{true}));
    // gzip: the size scaled by the sample's compression ratio
    ASSERT_EQ(run_shell("gzip -kf '" + f.string() + "'"), 0);
    const Plan gz = make_plan(dem_description(dir, f.string() + ".gz"), PlanOptions{true});
    EXPECT_TRUE(gz.frames_estimated);
    EXPECT_NEAR(static_cast<double>(gz.sequence_frames), frames, 0.15 * frames) << atoms << " atoms, gzip";
    std::printf("%d frames of %d atoms: dry estimate %lld, gzip %lld\n", frames, atoms,
                static_cast<long long>(dry.sequence_frames), static_cast<long long>(gz.sequence_frames));
  }
  // a dump of at most 1 MB is counted, not estimated
  write_text(dir / "small.dump", dump_text(5, 10));
  const Plan small = make_plan(dem_description(dir, dir / "small.dump"), PlanOptions{true});
  EXPECT_FALSE(small.frames_estimated);
  EXPECT_EQ(small.sequence_frames, 5);
  // a selection past the estimate is the run's to check, and said
  const auto far = dem_description(dir, dir / "a40.dump", "[select]\nfirst = 10\nlast = 1900\n");
  EXPECT_THROW(make_plan(far), InputError);
  const Plan dry_far = make_plan(far, PlanOptions{true});
  EXPECT_EQ(dry_far.frames.size(), 1891u);
  EXPECT_NE(format_plan(dry_far, far).find("[select] reaches frame 1900, past the ~"), std::string::npos)
      << format_plan(dry_far, far);
  // not a dump: one line naming the file (a 2 MB gzip of spaces: 1 MB of it read)
  write_text(dir / "spaces.dump", std::string(200000, ' '));
  try {
    make_plan(dem_description(dir, dir / "spaces.dump"), PlanOptions{true});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "spaces.dump").string() +
                                         ": not a LAMMPS dump: no ITEM: TIMESTEP line followed by its timestep in the file");
  }
  write_text(dir / "spaces2.dump", std::string(2000000000 / 1000, ' ') + std::string(1, '\n'));
  ASSERT_EQ(run_shell("for k in 1 2 3 4 5 6 7 8 9 10; do cat '" + (dir / "spaces2.dump").string() + "'; done | gzip -c > '" +
                      (dir / "spaces.dump.gz").string() + "'; true"), 0);
  try {
    make_plan(dem_description(dir, dir / "spaces.dump.gz"), PlanOptions{true});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "spaces.dump.gz").string() +
                                         ": not a LAMMPS dump: no ITEM: TIMESTEP line followed by its timestep in its first 1024 KB");
  }
}

// The estimate on the real dumps of ../shared/data (particle and contact files, 0.1-1.1
// MB): within 10% of the count the full plan makes.
TEST(PlanDryRun, RealDumpsAreEstimatedWithinTenPercent) {
  const fs::path data = fs::path(FORCESCAPE_SHARED_DATA) / "dem";
  if (!fs::exists(data / "B_shear" / "B_shear_particles.dump")) FORCESCAPE_MISSING_DATA() << "no shared DEM data at " << data;
  const auto dir = scratch_dir();
  int seen = 0;
  for (const auto& e : fs::recursive_directory_iterator(data)) {
    if (e.path().extension() != ".dump") continue;
    const auto d = dem_description(dir, e.path());
    const Plan real = make_plan(d), dry = make_plan(d, PlanOptions{true});
    EXPECT_NEAR(static_cast<double>(dry.sequence_frames), static_cast<double>(real.sequence_frames),
                0.1 * static_cast<double>(real.sequence_frames)) << e.path();
    std::printf("%s: %lld frames, dry estimate %lld%s\n", e.path().filename().c_str(),
                static_cast<long long>(real.sequence_frames), static_cast<long long>(dry.sequence_frames),
                dry.frames_estimated ? "" : " (counted)");
    ++seen;
  }
  EXPECT_GE(seen, 4);
}

// Issue 16, item 2: every analysis option of the command line has a run key that does
// what the option does. Each key's stored result is the library's on the stored series
// (as xcorr, movcorr, events and epoch compute it), and a second look with the keys
// edited recomputes no frame (item 5).
#include "forcescape/correlate/epoch_average.hpp"
#include "forcescape/correlate/slip_events.hpp"
#include "forcescape/correlate/surrogates.hpp"
#include "forcescape/common/number_format.hpp"
TEST(RunKeys, CorrelateNanLevelSurrogateBlockAndWindowFirstAreXcorrsAndMovcorrs) {
  namespace fc = forcescape::correlate;
  const auto dir = scratch_dir();
  const auto store = (dir / "k.h5").string();
  {
    std::string csv = "gap\n";  // one row per frame, a missing value at frame 50
    for (int k = 0; k < 96; ++k) csv += (k == 50 ? std::string("NA") : std::to_string(std::sin(0.3 * k) + 0.01 * k)) + "\n";
    write_text(dir / "gap.csv", csv);
  }
  const std::string signal = "[signals.gap]\nfile = \"" + (dir / "gap.csv").string() + "\"\ncolumn = \"gap\"\n";
  const std::string analysis = "[correlate]\npairs = [\"force:tp0\", \"gap:tp0\"]\nmax_lag = 4\nlevel = 0.9\n"
                               "surrogates = 9\nsurrogate = \"block\"\nblock = 5\nwindow = 20\nwindow_step = 5\n"
                               "window_first = 7\n";
  run(parse(description(store, "dims = [0]\n", analysis + signal)));
  {
    Store s(store, Store::Mode::read);
    const auto x = read_series(s, "force"), y = read_series(s, "tp0");
    fc::LagCorrelationOptions lo;
    lo.max_lag = 4;
    const auto r = fc::lag_correlation(x, y, lo);
    const std::string g = "/correlation/force__tp0";
    EXPECT_EQ(s.attr_double(g, "level"), 0.9);
    EXPECT_EQ(s.attr_double(g, "white_noise_band"), fc::white_noise_band(r.n, 0.9));
    EXPECT_NE(s.attr_double(g, "white_noise_band"), fc::white_noise_band(r.n, 0.95));
    EXPECT_EQ(s.attr_double(g, "white_noise_band_all_lags"), fc::white_noise_band_all_lags(r.n, r.max_lag, 0.9));
    fc::SurrogateOptions so;
    so.count = 9;
    so.kind = fc::SurrogateKind::block;
    so.block = 5;
    so.level = 0.9;
    const auto block = fc::surrogate_test(x, y, lo, so);
    so.kind = fc::SurrogateKind::phase;
    const auto phase = fc::surrogate_test(x, y, lo, so);
    EXPECT_EQ(s.attr_string(g, "surrogate"), "block");
    EXPECT_EQ(s.attr_int(g, "surrogate_block"), 5);
    EXPECT_EQ(s.attr_double(g, "surrogate_band"), block.band);
    EXPECT_EQ(s.attr_double(g, "surrogate_p"), block.p_value);
    EXPECT_NE(block.band, phase.band) << "block and phase surrogates agree here: the test checks nothing";
    // The windows' centres start at window_first and their r is movcorr's --first 7.
    fc::MovingWindowOptions mo;
    mo.window = 20;
    mo.step = 5;
    mo.first_center = 7;
    const auto want = fc::moving_correlation(x, y, mo);
    const auto centre = s.read<std::int64_t>(g + "/window/centre");
    const auto wr = s.read<double>(g + "/window/r");
    ASSERT_EQ(centre.size(), want.size());
    ASSERT_FALSE(centre.empty());
    EXPECT_EQ(centre[0], 7);
    EXPECT_EQ(s.attr_int(g + "/window", "first"), 7);
    for (std::size_t i = 0; i < want.size(); ++i) {
      EXPECT_EQ(centre[i], static_cast<std::int64_t>(want[i].center));
      if (std::isnan(want[i].r)) EXPECT_TRUE(std::isnan(wr[i])); else EXPECT_EQ(wr[i], want[i].r);
    }
    // The default skips the gap, as xcorr --nan skip.
    lo.nan = fc::NanPolicy::skip;
    const auto gap = fc::lag_correlation(read_series(s, "gap"), y, lo);
    EXPECT_EQ(s.attr_string("/correlation/gap__tp0", "nan"), "skip");
    EXPECT_EQ(s.read<double>("/correlation/gap__tp0/r"), gap.r);
  }
  // A second look with nan = "refuse": the gap fails its pair only (said, stored), no frame is recomputed.
  auto again = run(parse(description(store, "dims = [0]\n", analysis + "nan = \"refuse\"\n" + signal)));
  EXPECT_EQ(again.frames_computed, 0);
  EXPECT_EQ(again.frames_resumed, 96);
  Store s(store, Store::Mode::read);
  ASSERT_TRUE(s.has_attr("/correlation/gap__tp0", "error"));
  EXPECT_NE(s.attr_string("/correlation/gap__tp0", "error").find("correlate.nan"), std::string::npos);
  EXPECT_FALSE(s.exists("/correlation/gap__tp0/r"));
  EXPECT_TRUE(s.exists("/correlation/force__tp0/r"));
  EXPECT_EQ(s.attr_string("/correlation/force__tp0", "nan"), "refuse");
}

TEST(RunKeys, EventKeysAreEventsAndEpochsOptions) {
  namespace fc = forcescape::correlate;
  const auto dir = scratch_dir();
  const auto store = (dir / "e.h5").string();
  {  // a stick-slip record with four slips, one of them a single frame long
    std::string csv = "time,v,x\n";
    double x = 0;
    for (int k = 0; k < 96; ++k) {
      double v = 0.1 + 0.01 * std::sin(1.7 * k);
      if (k >= 10 && k < 15) v = 2;
      if (k == 30) v = 1.5;
      if (k >= 45 && k < 51) v = 3;
      if (k >= 70 && k < 74) v = 1;
      x += 1.5 * v / 30;  // the position's travel is not the velocity's integral
      csv += forcescape::common::format_double(k / 30.0) + "," + forcescape::common::format_double(v) + "," +
             forcescape::common::format_double(x) + "\n";
    }
    write_text(dir / "slips.csv", csv);
  }
  const std::string position = "[signals.slipv]\nfile = \"" + (dir / "slips.csv").string() +
                               "\"\ntime = \"time\"\ncolumn = \"v\"\n[signals.slipx]\nfile = \"" +
                               (dir / "slips.csv").string() + "\"\ntime = \"time\"\ncolumn = \"x\"\n";
  const std::string events = "[events]\nvelocity = \"slipv\"\nposition = \"slipx\"\nraw = true\nmin_samples = 2\n"
                             "stats = true\nbefore = 6\nafter = 3\nseries = [\"tp0\"]\nderivative = true\n"
                             "keep_into_previous = true\nexclude_into_next = true\npredict = [\"tp0\"]\n"
                             "horizon = 6\nbootstrap = 20\nblock = 8\nseed = 5\nlevel = 0.9\n";
  run(parse(description(store, "dims = [0]\n", position + events + "size_groups = 2\n")));
  std::vector<fc::EventSpan> spans;
  std::vector<double> sizes;
  std::vector<double> dtp0;
  fc::EpochOptions eo;
  eo.before = 6;
  eo.after = 3;
  eo.exclude_into_previous = false;
  eo.exclude_into_next = true;
  {
    Store s(store, Store::Mode::read);
    const auto v = read_series(s, "slipv"), pos = read_series(s, "slipx");
    const auto t = s.read<double>("/frames/time");
    fc::SlipEventOptions so;
    so.raw = true;
    so.min_samples = 2;
    const auto det = fc::detect_slip_events(v, so, t, 1.0, pos);
    ASSERT_GE(det.events.size(), 2u) << "the synthetic slider has too few slips: the test checks nothing";
    EXPECT_EQ(s.attr_int("/events", "count"), static_cast<std::int64_t>(det.events.size()));
    EXPECT_EQ(s.attr_int("/events", "min_samples"), 2);
    so.min_samples = 1;
    EXPECT_GT(fc::detect_slip_events(v, so, t, 1.0, pos).events.size(), det.events.size())
        << "no candidate of 1 frame here: min_samples is not tested";
    so.min_samples = 2;
    EXPECT_EQ(s.attr_string("/events", "size_from"), "slipx");
    for (const auto& e : det.events) {
      sizes.push_back(e.size);
      spans.push_back({e.start, e.end});
    }
    EXPECT_EQ(s.read<double>("/events/size"), sizes);
    const auto by_velocity = fc::detect_slip_events(v, so, t);
    ASSERT_FALSE(by_velocity.events.empty());
    EXPECT_NE(by_velocity.events[0].size, det.events[0].size) << "the position's travel is the integral of v here";
    // events --stats over the slips that are not truncated
    std::vector<double> full;
    for (const auto& e : det.events)
      if (!e.truncated) full.push_back(e.size);
    std::sort(full.begin(), full.end());
    EXPECT_EQ(s.attr_int("/events/stats/size", "count"), static_cast<std::int64_t>(full.size()));
    if (!full.empty()) {
      EXPECT_EQ(s.attr_double("/events/stats/size", "min"), full.front());
      EXPECT_EQ(s.attr_double("/events/stats/size", "max"), full.back());
    }
    EXPECT_TRUE(s.has_attr("/events/stats/duration", "median"));
    // epoch --derivative --keep-into-previous --exclude-into-next, and --size-groups 2
    dtp0 = fc::derivative(read_series(s, "tp0"), t[1] - t[0]);
    const auto all = fc::epoch_average(dtp0, spans, eo);
    EXPECT_EQ(s.read<double>("/events/aligned/tp0/mean"), all.mean);
    EXPECT_EQ(s.attr_int("/events/aligned/tp0", "used"), static_cast<std::int64_t>(all.events_used));
    const auto edges = fc::quantile_edges(sizes, 2);
    const auto group = fc::bin_by_edges(sizes, edges);
    for (int k = 0; k < 2; ++k) {
      std::vector<std::size_t> sel;
      for (std::size_t i = 0; i < group.size(); ++i)
        if (group[i] == k) sel.push_back(i);
      const std::string gk = "/events/aligned/tp0/group" + std::to_string(k + 1);
      EXPECT_EQ(s.attr_int(gk, "events"), static_cast<std::int64_t>(sel.size()));
      EXPECT_EQ(s.attr_double(gk, "size_low"), edges[static_cast<std::size_t>(k)]);
      if (!sel.empty()) { EXPECT_EQ(s.read<double>(gk + "/mean"), fc::epoch_average(dtp0, spans, eo, sel).mean); }
    }
    // epoch --auc-horizon 6 --bootstrap 20 --block 8 --seed 5 --level 0.9 on the derivative
    fc::PredictionOptions po;
    po.horizon = 6;
    po.bootstrap = 20;
    po.block = 8;
    po.seed = 5;
    po.level = 0.9;
    const auto pp = fc::slip_predictive_power(dtp0, spans, po);
    EXPECT_EQ(s.attr_double("/events/predict/tp0", "auc"), pp.roc.auc);
    EXPECT_EQ(s.attr_double("/events/predict/tp0", "ci_low"), pp.roc.ci_low);
    EXPECT_EQ(s.attr_double("/events/predict/tp0", "boot_low"), pp.boot_low);
    EXPECT_EQ(s.attr_double("/events/predict/tp0", "boot_high"), pp.boot_high);
    EXPECT_EQ(s.attr_int("/events/predict/tp0", "seed"), 5);
  }
  // A second look with size_edges instead: no frame recomputed, the groups are the edges'.
  const std::vector<double> edges{0, sizes[0], 1e9};
  auto again = run(parse(description(store, "dims = [0]\n", position + events + "size_edges = [0, " +
                                                                 forcescape::common::format_double(sizes[0]) + ", 1e9]\n")));
  EXPECT_EQ(again.frames_computed, 0);
  EXPECT_EQ(again.frames_resumed, 96);
  Store s(store, Store::Mode::read);
  const auto group = fc::bin_by_edges(sizes, edges);
  std::vector<std::size_t> sel;
  for (std::size_t i = 0; i < group.size(); ++i)
    if (group[i] == 1) sel.push_back(i);
  EXPECT_EQ(s.attr_int("/events/aligned/tp0/group2", "events"), static_cast<std::int64_t>(sel.size()));
  EXPECT_EQ(s.attr_double("/events/aligned/tp0/group2", "size_high"), 1e9);
  if (!sel.empty()) { EXPECT_EQ(s.read<double>("/events/aligned/tp0/group2/mean"), fc::epoch_average(dtp0, spans, eo, sel).mean); }
}

TEST(RunKeys, MistakesInTheNewKeysNameTheirLine) {
  const std::string base = description("/tmp/never.h5", "dims = [0]\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"[correlate]\npairs = [\"force:tp0\"]\nnan = \"drop\"\n", "correlate.nan: expected \"refuse\" or \"skip\", got 'drop'"},
      {"[correlate]\npairs = [\"force:tp0\"]\nlevel = 1\n", "correlate.level must be in (0, 1)"},
      {"[correlate]\npairs = [\"force:tp0\"]\nsurrogate = \"block\"\n", "correlate.surrogate needs correlate.surrogates = N"},
      {"[correlate]\npairs = [\"force:tp0\"]\nsurrogates = 9\nblock = 4\n", "correlate.block is the block length of surrogate = \"block\""},
      {"[correlate]\npairs = [\"force:tp0\"]\nwindow_first = 3\n", "correlate.window_first needs correlate.window"},
      {"[events]\nvelocity = \"velocity\"\nposition = \"pos\"\n", "events.position must name a signal ([signals.pos])"},
      {"[events]\nvelocity = \"velocity\"\nmin_samples = 0\n", "events.min_samples must be in 1.."},
      {"[events]\nvelocity = \"velocity\"\nseries = [\"tp0\"]\nsize_groups = 2\nsize_edges = [0, 1]\n",
       "events.size_groups or events.size_edges, not both"},
      {"[events]\nvelocity = \"velocity\"\nseries = [\"tp0\"]\nsize_edges = [1, 0]\n", "events.size_edges must be finite and increasing"},
      {"[events]\nvelocity = \"velocity\"\nderivative = true\n", "events.derivative applies to the event-aligned averages"},
      {"[events]\nvelocity = \"velocity\"\npredict = [\"tp0\"]\nblock = 8\n", "events.block is the block length of the bootstrap"},
      {"[events]\nvelocity = \"velocity\"\npredict = [\"tp0\"]\nseed = 8\n", "events.seed seeds the bootstrap"},
      {"[events]\nvelocity = \"velocity\"\nlevel = 0.9\n", "events.level is the confidence level of the AUC intervals"},
  };
  for (const auto& [extra, want] : cases) {
    try {
      parse(base + extra);
      ADD_FAILURE() << "accepted " << extra;
    } catch (const InputError& e) {
      // the offending key is the last line of `extra`, after the 20 lines of the base
      const auto line = 20 + std::count(extra.begin(), extra.end(), '\n');
      const std::string full = "test.toml:" + std::to_string(line) + ": " + want;
      EXPECT_NE(std::string(e.what()).find(full), std::string::npos) << e.what() << "\nwanted: " << full;
    }
  }
}

// [dem] wall_ids, dimension, skip_unmatched: the import options of `measures dem`
// (--wall-ids, --dimension, --skip-unmatched), through the run's dem::FrameSource.
TEST(RunKeys, DemWallIdsDimensionAndSkipUnmatchedAreTheImportOptions) {
  const auto dir = scratch_dir();
  // 4 atom frames, 3 contact frames (timestep 2000 missing); particle 4 (type `wall_type`)
  // touches particle 3 with the strongest contact, 5. Every z is 0 in a box 4 deep.
  auto dumps = [&](int wall_type) {
    std::string a, c;
    for (int step = 0; step < 4; ++step) {
      a += "ITEM: TIMESTEP\n" + std::to_string(step * 1000) + "\nITEM: NUMBER OF ATOMS\n4\nITEM: BOX BOUNDS ff ff ff\n"
           "0 4\n0 4\n0 4\nITEM: ATOMS id type x y z radius\n1 1 1 1 0 0.6\n2 1 2 1 0 0.6\n3 1 1.5 1.9 0 0.6\n"
           "4 " + std::to_string(wall_type) + " 1.5 3 0 0.6\n";
      if (step == 2) continue;
      c += "ITEM: TIMESTEP\n" + std::to_string(step * 1000) + "\nITEM: NUMBER OF ENTRIES\n4\nITEM: BOX BOUNDS ff ff ff\n"
           "0 4\n0 4\n0 4\nITEM: ENTRIES a b f\n1 2 " + std::to_string(step + 1) + "\n2 3 2\n1 3 3\n3 4 5\n";
    }
    write_text(dir / "a.dump", a);
    write_text(dir / "c.dump", c);
  };
  auto text = [&](const std::string& store, const std::string& extra) {
    return "[run]\nstore = \"" + (dir / store).string() + "\"\n[dem]\natoms = \"" + (dir / "a.dump").string() +
           "\"\ncontacts = \"" + (dir / "c.dump").string() + "\"\ncolumns = \"id1=1,id2=2,fn=3\"\n" + extra +
           "[compute]\ndims = [0, 1]\nclassical = true\n";
  };
  dumps(1);
  // Without skip_unmatched the missing timestep stops the run, naming it.
  const auto msg = error_of(parse(text("x.h5", "")));
  EXPECT_NE(msg.find("2000"), std::string::npos) << msg;
  run(parse(text("ids.h5", "skip_unmatched = true\nwall_ids = [4]\nexclude_walls = true\ndimension = 3\n")));
  run(parse(text("auto.h5", "skip_unmatched = true\n")));
  dumps(2);
  run(parse(text("types.h5", "skip_unmatched = true\nwall_types = [2]\nexclude_walls = true\ndimension = 3\n")));
  Store ids((dir / "ids.h5").string(), Store::Mode::read), types((dir / "types.h5").string(), Store::Mode::read),
      autod((dir / "auto.h5").string(), Store::Mode::read);
  const std::vector<std::int64_t> steps{0, 1000, 3000};
  EXPECT_EQ(ids.read<std::int64_t>("/frames/timestep"), steps);
  EXPECT_EQ(autod.read<std::int64_t>("/frames/timestep"), steps);
  // wall_ids = [4] is wall_types with particle 4's type: the same walls, the same networks.
  const int dims[2] = {0, 1};
  bool born_at_5 = false;
  for (std::int64_t j = 0; j < 3; ++j) {
    const auto a = read_frame_diagram(ids, j, dims), b = read_frame_diagram(types, j, dims);
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t k = 0; k < a.points.size(); ++k) {
      EXPECT_EQ(a.points[k].birth, b.points[k].birth);
      EXPECT_EQ(a.points[k].death, b.points[k].death);
      EXPECT_NE(a.points[k].birth, 5.0) << "the wall's contact is in the network";
    }
    for (const auto& p : read_frame_diagram(autod, j, dims).points) born_at_5 |= p.birth == 5.0;
  }
  EXPECT_TRUE(born_at_5) << "without walls the contact 3-4 (5) should be in the network";
  // dimension = 3: the spheres' volume fraction in the 4x4x4 box; auto (every z equal): the
  // disks' area fraction in the 4x4 box.
  const double pi = std::acos(-1.0), r = 0.6;
  EXPECT_NEAR(read_series(ids, "volume_fraction")[0], 4 * (4.0 / 3.0) * pi * r * r * r / 64, 1e-12);
  EXPECT_NEAR(read_series(autod, "volume_fraction")[0], 4 * pi * r * r / 16, 1e-12);
}
