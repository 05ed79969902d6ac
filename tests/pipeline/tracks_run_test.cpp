// Tracked generators in runs (issue 17.2, [compute] tracks): on frames of moving, fading
// and appearing peaks (datasets_synthetic/moving_features.hpp) the store's track table
// is the library's chaining of the stored diagrams (topology/tracks.hpp) and holds one
// track per feature; the same bytes at 1 and 2 threads, after a stop and resume, and
// after a second look; tracks asked for where they cannot be made are one line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "forcescape/imaging/image_io.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/pipeline/export.hpp"
#include "forcescape/pipeline/plan.hpp"
#include "forcescape/pipeline/run.hpp"
#include "forcescape/pipeline/run_description.hpp"
#include "forcescape/pipeline/store.hpp"
#include "forcescape/pipeline/store_layout.hpp"
#include "forcescape/synthetic/moving_features.hpp"
#include "forcescape/topology/tracks.hpp"
#include "support.hpp"
#include "../support/require.hpp"

using namespace forcescape::pipeline;
namespace ft = forcescape::topology;
namespace fsyn = forcescape::synthetic;

namespace {

constexpr int kFrames = 24;

// The peaks of tests/topology/tracks_test.cpp: essential, moving, moving and fading,
// fading out at frame 14, appearing at 20 (first present at 21).
fsyn::MovingFeatures peaks() {
  fsyn::MovingFeatures s;
  s.peaks = {{30, 30, 0, 0, 250, 0, 0},   {60, 120, 2, 1, 240, 0, 0}, {280, 40, -1, 0, 220, -2, 0},
             {280, 200, 0, 0, 80, -4, 0}, {240, 120, 0, 0, 20, 1, 20}};
  return s;
}

fs::path write_frames(const fs::path& dir) {
  const auto frames = dir / "frames";
  fs::create_directories(frames);
  const auto s = peaks();
  for (int t = 0; t < kFrames; ++t) {
    const auto f = fsyn::moving_features_frame(s, t);
    forcescape::imaging::GreyImage g;
    g.width = f.width;
    g.height = f.height;
    g.u8 = f.pixels;
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", t);
    forcescape::imaging::write_png((frames / name).string(), g);
  }
  return frames;
}

std::string text_of(const fs::path& store, const fs::path& frames, const std::string& compute) {
  return "[run]\nstore = \"" + store.string() + "\"\nchunk = 4\n[frames]\nsource = \"" + frames.string() +
         "\"\n[preprocess]\nthreshold = \"none\"\nrescale = \"none\"\nclose_radius = 0\n[compute]\n" + compute;
}

RunDescription parse(const std::string& text) { return parse_run_description(text, "test.toml", ""); }
RunSummary run(const RunDescription& d, RunOptions o = {}) {
  o.progress = false;
  return execute_run(d, make_plan(d), o);
}

const std::string kCompute = "dims = [0, 1]\nw2 = [0]\ntracks = true\n";

TEST(RunTracks, TheStoredTracksAreTheLibrarysChainingOfTheStoredDiagrams) {
  const auto dir = scratch_dir();
  const auto frames = write_frames(dir);
  const auto text = text_of(dir / "t.h5", frames, kCompute);
  RunOptions one;
  one.threads = 1;
  run(parse(text), one);
  Store s((dir / "t.h5").string(), Store::Mode::read);
  std::vector<ft::Diagram> d;
  const std::vector<int> dim0 = {0};
  for (int k = 0; k < kFrames; ++k) d.push_back(read_frame_diagram(s, k, dim0));
  const auto want = ft::track_sequence(d, 0);
  ASSERT_EQ(want.tracks.size(), 5u) << "one track per feature";
  const auto off = s.read<std::int64_t>("/diagrams/dim0/offsets");
  const auto track = s.read<std::int64_t>("/tracks/dim0/track");
  const auto previous = s.read<std::int64_t>("/tracks/dim0/previous");
  ASSERT_EQ(track.size(), static_cast<std::size_t>(off.back()));
  ASSERT_EQ(previous.size(), track.size());
  for (int k = 0; k < kFrames; ++k)
    for (std::size_t i = 0; i < want.ids[static_cast<std::size_t>(k)].size(); ++i) {
      const auto row = static_cast<std::size_t>(off[static_cast<std::size_t>(k)]) + i;
      EXPECT_EQ(track[row], want.ids[static_cast<std::size_t>(k)][i]) << "frame " << k << " point " << i;
      if (k == 0) {
        EXPECT_EQ(previous[row], -1);
      }
    }
  const auto id = s.read<std::int64_t>("/tracks/dim0/id"), first = s.read<std::int64_t>("/tracks/dim0/first"),
             last = s.read<std::int64_t>("/tracks/dim0/last"), pf = s.read<std::int64_t>("/tracks/dim0/peak_frame"),
             pbc = s.read<std::int64_t>("/tracks/dim0/peak_birth_cell");
  const auto pb = s.read<double>("/tracks/dim0/peak_birth"), pd = s.read<double>("/tracks/dim0/peak_death");
  ASSERT_EQ(id.size(), want.tracks.size());
  for (std::size_t r = 0; r < id.size(); ++r) {  // rows in the order tracks end: last frame, then id
    if (r > 0) {
      EXPECT_TRUE(last[r - 1] < last[r] || (last[r - 1] == last[r] && id[r - 1] < id[r]));
    }
    const auto& t = want.tracks[static_cast<std::size_t>(id[r])];
    EXPECT_EQ(first[r], t.first);
    EXPECT_EQ(last[r], t.last);
    EXPECT_EQ(pf[r], t.peak_frame);
    EXPECT_EQ(pb[r], t.peak_birth);
    EXPECT_EQ(pd[r], t.peak_death);
    EXPECT_EQ(pbc[r], t.peak_birth_cell);
  }
  // The fading-out peak's track is frames 0..14, the appearing one's 21..23.
  std::vector<std::pair<std::int64_t, std::int64_t>> spans;
  for (std::size_t r = 0; r < id.size(); ++r) spans.emplace_back(first[r], last[r]);
  EXPECT_NE(std::find(spans.begin(), spans.end(), std::pair<std::int64_t, std::int64_t>{0, 14}), spans.end());
  EXPECT_NE(std::find(spans.begin(), spans.end(), std::pair<std::int64_t, std::int64_t>{21, kFrames - 1}), spans.end());
  s.close();

  // Two threads, a stop and resume, a second look: the same bytes.
  const auto bytes = read_text(dir / "t.h5");
  fs::rename(dir / "t.h5", dir / "t1.h5");
  RunOptions two;
  two.threads = 2;
  run(parse(text), two);
  EXPECT_TRUE(read_text(dir / "t.h5") == bytes) << "2 threads";
  RunOptions stop;
  stop.restart = true;
  stop.stop_after_frames = 9;
  EXPECT_TRUE(run(parse(text), stop).interrupted);
  run(parse(text));
  EXPECT_TRUE(read_text(dir / "t.h5") == bytes) << "resumed";
  const auto text2 = text + "[correlate]\npairs = [\"w2_0:tp0\"]\nmax_lag = 2\n";
  EXPECT_EQ(run(parse(text2)).frames_computed, 0);
  fs::rename(dir / "t.h5", dir / "t2.h5");
  RunOptions restart;
  restart.restart = true;
  run(parse(text2), restart);
  EXPECT_TRUE(read_text(dir / "t.h5") == read_text(dir / "t2.h5")) << "a second look lost or changed the tracks";
}

// The report draws the maps over the frame, the hot spots over time, the lifetimes, the
// longest tracks and the longest-lived classes on the preview frame.
TEST(RunTracks, TheReportShowsWhereAndWhich) {
  const auto dir = scratch_dir();
  const auto frames = write_frames(dir);
  auto text = text_of(dir / "r.h5", frames, "dims = [0]\nw2 = [0]\nq = 1\nchange_maps = true\ntracks = true\n");
  text.insert(text.find("chunk = 4\n"), "report = \"" + (dir / "r.html").string() + "\"\n");
  text += "[report]\nframe = 14\n";
  run(parse(text));
  const auto html = read_text(dir / "r.html");
  for (const char* want : {"Where and which: change maps and tracks", "Change maps, dim 0", "hot spot x, dim 0",
                           "hot spot y, dim 0", "share of the costliest block", "track lifetimes, dim 0 (5 tracks)",
                           "The longest-lived tracks", "longest-lived dim-0 classes alive on frame 14",
                           "Frame 14 (t = "})
    EXPECT_NE(html.find(want), std::string::npos) << want;
  // The export: the summaries in store order, every point's track.
  const auto ex = export_contents(dir / "r.h5", dir / "ex");
  ASSERT_TRUE(ex.count("tracks_dim0.csv") && ex.count("track_points_dim0.csv"));
  const auto& summ = ex.at("tracks_dim0.csv");
  EXPECT_EQ(summ.rfind("track,first,last,frames,peak_frame,peak_birth,peak_death,peak_birth_cell,peak_death_cell\n", 0), 0u);
  EXPECT_EQ(std::count(summ.begin(), summ.end(), '\n'), 6);
  EXPECT_NE(summ.find("\n3,0,14,15,0,80,20,"), std::string::npos) << summ;  // the fading-out peak ends first
  // The fading-out peak's track is listed with its birth pixel at its peak frame (0).
  EXPECT_NE(html.find("<td class='l'>(280, 200)</td>"), std::string::npos);
}

// Issue 17.1, DEM: change maps by contact (particle pair) and by particle on the real
// LAMMPS shear sample. Each pair's contact costs add up to W_1 (q = 1: W_q^q = W_1), the
// particle costs to the same mass; pairs u < v ascending, particles ascending; frame 0 is
// empty. Resumed after a stop inside the run (the frame before the first one computed is
// read again for its contacts), at 2 threads and in a second look: the same bytes. With
// tracks on the same run (the matching shared).
TEST(RunTracks, DemChangeMapsByContactAndParticleAddUpAndResume) {
  const fs::path data = fs::path(FORCESCAPE_SHARED_DATA) / "dem" / "B_shear";
  if (!fs::exists(data / "B_shear_particles.dump")) FORCESCAPE_MISSING_DATA() << "no shared DEM data at " << data;
  const auto dir = scratch_dir();
  const auto text = "[run]\nstore = \"" + (dir / "d.h5").string() + "\"\nchunk = 2\n[dem]\natoms = \"" +
                    (data / "B_shear_particles.dump").string() + "\"\ncontacts = \"" +
                    (data / "B_shear_contacts.dump").string() +
                    "\"\ncolumns = \"id1=2,id2=3,fn=5,fnx=6,fny=7,fnz=8,ftx=9,fty=10,ftz=11,ft=12\"\n"
                    "wall_types = [3, 4]\nmu = 0.5\n[compute]\ndims = [0, 1]\nw2 = [0, 1]\nq = 1\n"
                    "change_maps = true\ntracks = true\n";
  RunOptions one;
  one.threads = 1;
  run(parse(text), one);
  {
    Store s((dir / "d.h5").string(), Store::Mode::read);
    for (int dim : {0, 1}) {
      const std::string g = "/changes/dim" + std::to_string(dim);
      const auto off = s.read<std::int64_t>(g + "/offsets"), poff = s.read<std::int64_t>(g + "/particle_offsets");
      const auto u = s.read<std::int64_t>(g + "/u"), v = s.read<std::int64_t>(g + "/v");
      const auto cost = s.read<double>(g + "/cost"), pc = s.read<double>(g + "/particle_cost");
      const auto part = s.read<std::int64_t>(g + "/particle");
      const auto w = s.read<double>("/series/w2_" + std::to_string(dim));
      EXPECT_FALSE(s.exists(g + "/raster"));
      ASSERT_EQ(off.size(), 9u);
      EXPECT_EQ(off[1], 0);
      EXPECT_EQ(poff[1], 0);
      int nonzero = 0;
      for (std::size_t k = 1; k < 8; ++k) {
        double mass = 0, pmass = 0;
        for (auto i = off[k]; i < off[k + 1]; ++i) {
          const auto r = static_cast<std::size_t>(i);
          mass += cost[r];
          EXPECT_LT(u[r], v[r]);
          if (i > off[k]) {
            EXPECT_TRUE(u[r - 1] < u[r] || (u[r - 1] == u[r] && v[r - 1] < v[r]));
          }
        }
        for (auto i = poff[k]; i < poff[k + 1]; ++i) {
          const auto r = static_cast<std::size_t>(i);
          pmass += pc[r];
          if (i > poff[k]) {
            EXPECT_LT(part[r - 1], part[r]);
          }
        }
        EXPECT_NEAR(mass, w[k], 1e-9 * std::max(1.0, w[k])) << "dim " << dim << " pair " << k;
        EXPECT_NEAR(pmass, mass, 1e-9 * std::max(1.0, mass)) << "dim " << dim << " pair " << k;
        nonzero += mass > 0;
      }
      EXPECT_GT(nonzero, 3) << "dim " << dim;
    }
    EXPECT_TRUE(s.exists("/tracks/dim1/id"));
  }
  const auto bytes = read_text(dir / "d.h5");
  fs::rename(dir / "d.h5", dir / "d1.h5");
  RunOptions two;
  two.threads = 2;
  run(parse(text), two);
  EXPECT_TRUE(read_text(dir / "d.h5") == bytes) << "2 threads";
  fs::rename(dir / "d.h5", dir / "d_two.h5");
  RunOptions stop;
  stop.restart = true;
  stop.stop_after_frames = 3;
  EXPECT_EQ(run(parse(text), stop).frames_computed, 4);
  const auto rest = run(parse(text));
  EXPECT_EQ(rest.frames_resumed, 4);
  EXPECT_TRUE(read_text(dir / "d.h5") == bytes) << "resumed";
  const auto text2 = text + "[correlate]\npairs = [\"w2_0:tp0\"]\nmax_lag = 2\n";
  EXPECT_EQ(run(parse(text2)).frames_computed, 0);
  fs::rename(dir / "d.h5", dir / "d2.h5");
  RunOptions restart;
  restart.restart = true;
  run(parse(text2), restart);
  EXPECT_TRUE(read_text(dir / "d.h5") == read_text(dir / "d2.h5")) << "a second look lost or changed the maps";
}

TEST(RunTracks, TracksWhereTheyCannotBeMadeAreOneLineAtPlanning) {
  const auto dir = scratch_dir();
  const fs::path frames = dir / "none";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"dims = [0]\ntracks = true\n", "test.toml:12: compute.tracks needs the matchings they chain: w2 = [dims]"},
      {"dims = [0]\nw2 = [0]\nw2_stride = 2\ntracks = true\n", "w2_stride must be 1"},
      {"dims = [0]\nw2 = [0]\nrel_error = 0.1\ntracks = true\n", "needs exact distances"},
      {"dims = [0]\nw2 = [0]\nq = \"inf\"\ntracks = true\n", "needs a finite q"},
  };
  for (const auto& [compute, msg] : bad) {
    try {
      parse(text_of(dir / "x.h5", frames, compute));
      ADD_FAILURE() << "accepted: " << compute;
    } catch (const forcescape::io::InputError& e) {
      const std::string w = e.what();
      EXPECT_NE(w.find(msg), std::string::npos) << w;
      EXPECT_EQ(w.find('\n'), std::string::npos) << w;
    }
  }
  EXPECT_FALSE(fs::exists(dir / "x.h5"));
}

}  // namespace
