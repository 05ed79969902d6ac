// Tracked generators (issue 17.2, tracks.hpp) on synthetic sequences whose diagrams are
// known in closed form (datasets_synthetic/moving_features.hpp): peaks that move, fade
// to nothing, appear and grow (dim 0), rings that move while their hole fills (dim 1).
// The tracks found must be exactly the features: one track each, over the frames the
// feature exists, with the law's birth, death and apex pixel at every frame, and no
// other track. The laws keep each feature's lifespan apart from the others' by more
// than a frame's change (the matching cannot tell two features apart when their points
// cross: docs/tracks.md), and make the last lifespans multiples of the rate, so the
// optimal plan continues a fading class down to its last frame (L -> L - r costs r^2,
// the diagonal (L/2)^2 + ((L - r)/2)^2, larger for L >= 2r).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <random>
#include <stdexcept>
#include <vector>

#include "forcescape/synthetic/moving_features.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "forcescape/topology/tracks.hpp"
#include "forcescape/topology/wasserstein.hpp"

namespace ft = forcescape::topology;
namespace fsyn = forcescape::synthetic;

namespace {

constexpr std::int64_t kFrames = 60;

std::vector<ft::Diagram> diagrams(const fsyn::MovingFeatures& s, std::int64_t n) {
  std::vector<ft::Diagram> out;
  for (std::int64_t t = 0; t < n; ++t) {
    const auto f = fsyn::moving_features_frame(s, t);
    auto d = ft::cubical_persistence(ft::GridView<std::uint8_t>{f.pixels.data(), f.width, f.height, 1});
    d.canonicalize();
    out.push_back(std::move(d));
  }
  return out;
}

// Lifespans (h - b, b = 20): 230 essential (dies at the floor 0), 220 constant while
// moving (+2, +1) a frame, 200 - 2t fading while moving (-1, 0), 60 - 4t fading out
// (last frame 14), t - 20 appearing at frame 20 (first present at 21) and growing.
fsyn::MovingFeatures peaks() {
  fsyn::MovingFeatures s;
  s.peaks = {{30, 30, 0, 0, 250, 0, 0},   {60, 120, 2, 1, 240, 0, 0}, {280, 40, -1, 0, 220, -2, 0},
             {280, 200, 0, 0, 80, -4, 0}, {240, 120, 0, 0, 20, 1, 20}};
  return s;
}

struct Expected {
  std::int64_t first, last;
};

TEST(Tracks, PeaksThatMoveFadeAndAppearAreTheTracks) {
  const auto s = peaks();
  const auto d = diagrams(s, kFrames);
  const auto tr = ft::track_sequence(d, 0);
  const std::vector<Expected> want = {{0, 59}, {0, 59}, {0, 59}, {0, 14}, {21, 59}};
  ASSERT_EQ(tr.tracks.size(), want.size()) << "one track per feature, no other";
  std::vector<std::int64_t> id_of(want.size(), -1);
  for (std::size_t f = 0; f < want.size(); ++f) {
    const auto a = fsyn::peak_at(s.peaks[f], want[f].first);
    const auto pts = d[static_cast<std::size_t>(want[f].first)].of_dim(0);
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (pts[i].birth_cell == a.x + s.width * a.y) id_of[f] = tr.ids[static_cast<std::size_t>(want[f].first)][i];
    ASSERT_GE(id_of[f], 0) << "feature " << f << " has no point at its apex";
  }
  for (std::size_t f = 0; f < want.size(); ++f) {
    const auto& t = tr.tracks[static_cast<std::size_t>(id_of[f])];
    EXPECT_EQ(t.id, id_of[f]);
    EXPECT_EQ(t.first, want[f].first) << "feature " << f;
    EXPECT_EQ(t.last, want[f].last) << "feature " << f;
    for (std::int64_t k = t.first; k <= t.last; ++k) {
      const auto pts = d[static_cast<std::size_t>(k)].of_dim(0);
      const auto& ids = tr.ids[static_cast<std::size_t>(k)];
      const auto it = std::find(ids.begin(), ids.end(), t.id);
      ASSERT_NE(it, ids.end()) << "feature " << f << " frame " << k;
      const auto& p = pts[static_cast<std::size_t>(it - ids.begin())];
      const auto a = fsyn::peak_at(s.peaks[f], k);
      EXPECT_EQ(p.birth, a.height) << "feature " << f << " frame " << k;
      EXPECT_EQ(p.death, f == 0 ? 0.0 : s.background) << "feature " << f << " frame " << k;
      EXPECT_EQ(p.essential, f == 0);
      EXPECT_EQ(p.birth_cell, a.x + s.width * a.y) << "feature " << f << " frame " << k;
    }
  }
  // The peak is the first frame of largest lifespan: the fading peak's is frame 0, the
  // growing one's its last.
  EXPECT_EQ(tr.tracks[static_cast<std::size_t>(id_of[2])].peak_frame, 0);
  EXPECT_EQ(tr.tracks[static_cast<std::size_t>(id_of[4])].peak_frame, 59);
  EXPECT_EQ(tr.tracks[static_cast<std::size_t>(id_of[4])].peak_birth, 59.0);
  // Ids in order of first frame, then of the point's index.
  for (std::size_t i = 1; i < tr.tracks.size(); ++i) EXPECT_LE(tr.tracks[i - 1].first, tr.tracks[i].first);
}

// Ring 1 moves (+1, 0) a frame while its hole fills (lifespan 94 - 2t, last frame 46);
// ring 2 stands still (lifespan 140).
TEST(Tracks, RingsWhoseHolesFillAreTheDim1Tracks) {
  fsyn::MovingFeatures s;
  s.rings = {{60, 100, 1, 0, 6, 10, 100, 0, 6, 2}, {250, 150, 0, 0, 8, 12, 150, 0, 10, 0}};
  const auto d = diagrams(s, kFrames);
  const auto tr = ft::track_sequence(d, 1);
  ASSERT_EQ(tr.tracks.size(), 2u);
  for (const auto& t : tr.tracks) {
    const bool moving = t.peak_birth == 100;
    const auto& ring = s.rings[moving ? 0 : 1];
    EXPECT_EQ(t.first, 0);
    EXPECT_EQ(t.last, moving ? 46 : 59);
    for (std::int64_t k = t.first; k <= t.last; ++k) {
      const auto pts = d[static_cast<std::size_t>(k)].of_dim(1);
      const auto& ids = tr.ids[static_cast<std::size_t>(k)];
      const auto it = std::find(ids.begin(), ids.end(), t.id);
      ASSERT_NE(it, ids.end());
      const auto& p = pts[static_cast<std::size_t>(it - ids.begin())];
      const auto a = fsyn::ring_at(ring, k);
      EXPECT_EQ(p.birth, a.v);
      EXPECT_EQ(p.death, a.hole);
      auto dist = [&](std::int64_t cell) {
        return std::max(std::abs(cell % s.width - a.cx), std::abs(cell / s.width - a.cy));
      };
      EXPECT_GT(dist(p.birth_cell), ring.inner) << "born on the ring, frame " << k;
      EXPECT_LE(dist(p.birth_cell), ring.outer) << "born on the ring, frame " << k;
      EXPECT_LE(dist(p.death_cell), ring.inner) << "dies inside, frame " << k;
    }
  }
}

// The chain is a sequential scan of matchings that may be computed in any order (the
// run solves them in parallel): solving them backwards, feeding the chain frame by
// frame and collecting ended tracks as they end gives the same ids and tracks.
TEST(Tracks, StreamedChainOfMatchingsSolvedInAnyOrderIsTheSame) {
  const auto d = diagrams(peaks(), kFrames);
  const auto whole = ft::track_sequence(d, 0);
  std::vector<std::vector<std::int64_t>> pred(d.size());
  for (std::size_t k = d.size() - 1; k >= 1; --k)
    pred[k] = ft::matched_predecessors(ft::wasserstein_matching(d[k - 1], d[k], 0), d[k].count(0));
  ft::TrackChain chain(0);
  std::vector<ft::TrackSummary> got;
  std::size_t max_live = 0;
  for (std::size_t k = 0; k < d.size(); ++k) {
    const auto pts = d[k].of_dim(0);
    EXPECT_EQ(chain.step(static_cast<std::int64_t>(k) + 100, pts, pred[k]), whole.ids[k]);
    for (auto& t : chain.take_ended()) got.push_back(t);
    max_live = std::max(max_live, chain.live());
  }
  for (auto& t : chain.finish()) got.push_back(t);
  EXPECT_LE(max_live, 5u);
  std::sort(got.begin(), got.end(), [](auto& a, auto& b) { return a.id < b.id; });
  ASSERT_EQ(got.size(), whole.tracks.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    auto w = whole.tracks[i];
    w.first += 100;
    w.last += 100;
    w.peak_frame += 100;
    EXPECT_EQ(got[i], w);
  }
  EXPECT_EQ(chain.started(), static_cast<std::int64_t>(got.size()));
}

// Random diagrams: every point gets one id, a track's frames are consecutive and its
// points chained by the matching; ids are in order of first frame.
TEST(Tracks, RandomSequencesChainTheMatchings) {
  std::mt19937_64 rng(17);
  for (int rep = 0; rep < 20; ++rep) {
    std::vector<ft::Diagram> d(8);
    for (auto& f : d) {
      const int n = static_cast<int>(rng() % 12);
      for (int i = 0; i < n; ++i) {
        ft::PersistencePoint p;
        p.death = static_cast<double>(rng() % 8);
        p.birth = p.death + 1 + static_cast<double>(rng() % 8);  // ties on purpose
        p.birth_cell = static_cast<std::int64_t>(rng() % 50);
        f.points.push_back(p);
      }
      f.canonicalize();
    }
    const auto tr = ft::track_sequence(d, 0);
    std::map<std::int64_t, std::vector<std::int64_t>> frames_of;
    for (std::size_t k = 0; k < d.size(); ++k) {
      ASSERT_EQ(tr.ids[k].size(), d[k].size());
      for (auto id : tr.ids[k]) frames_of[id].push_back(static_cast<std::int64_t>(k));
    }
    ASSERT_EQ(frames_of.size(), tr.tracks.size());
    for (std::size_t i = 0; i < tr.tracks.size(); ++i) {
      const auto& t = tr.tracks[i];
      ASSERT_EQ(t.id, static_cast<std::int64_t>(i));
      const auto& fr = frames_of[t.id];
      EXPECT_EQ(fr.front(), t.first);
      EXPECT_EQ(fr.back(), t.last);
      EXPECT_EQ(static_cast<std::int64_t>(fr.size()), t.frames()) << "consecutive, once a frame";
      if (i > 0) {
        EXPECT_LE(tr.tracks[i - 1].first, t.first);
      }
    }
    for (std::size_t k = 1; k < d.size(); ++k) {  // continued exactly where matched
      const auto pred = ft::matched_predecessors(ft::wasserstein_matching(d[k - 1], d[k], 0), d[k].size());
      for (std::size_t i = 0; i < pred.size(); ++i)
        if (pred[i] >= 0) {
          EXPECT_EQ(tr.ids[k][i], tr.ids[k - 1][static_cast<std::size_t>(pred[i])]);
        } else {
          EXPECT_EQ(tr.tracks[static_cast<std::size_t>(tr.ids[k][i])].first, static_cast<std::int64_t>(k));
        }
    }
  }
}

TEST(Tracks, BadChainsAreOneLineErrors) {
  std::vector<ft::PersistencePoint> two(2);
  for (auto& p : two) p.birth = 1;
  ft::TrackChain c(0);
  c.step(0, two, {});
  const std::vector<std::int64_t> dup = {0, 0}, out = {0, 2}, short_pred = {0};
  EXPECT_THROW(c.step(1, two, dup), std::invalid_argument);
  EXPECT_THROW(c.step(1, two, out), std::invalid_argument);
  EXPECT_THROW(c.step(1, two, short_pred), std::invalid_argument);
  EXPECT_THROW(c.step(3, two, {}), std::invalid_argument);
  std::vector<ft::PersistencePoint> one_dim1(1);
  one_dim1[0].dim = 1;
  EXPECT_THROW(c.step(1, one_dim1, {}), std::invalid_argument);
  ft::WassersteinMatching m;
  m.pairs = {{0, 5, 1.0}};
  EXPECT_THROW(ft::matched_predecessors(m, 2), std::invalid_argument);
  m.pairs = {{0, 1, 1.0}, {1, 1, 1.0}};
  EXPECT_THROW(ft::matched_predecessors(m, 2), std::invalid_argument);
}

}  // namespace
