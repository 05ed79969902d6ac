// Flag-complex persistence under hostile weights: forces differing in the last bit
// (std::nextafter), all-equal weights, magnitudes 1e-300..1e300 and subnormals, and
// invariance under edge order and edge orientation (ties broken by ids, not positions).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <tuple>

#include "forcescape/topology/flag_persistence.hpp"
#include "forcescape/topology/measures.hpp"
#include "stress_util.hpp"

using namespace forcescape::topology;

namespace {

// Points with their cells replaced by the (min id, max id) of the edge they refer to.
using Key = std::tuple<int, double, double, bool, std::int64_t, std::int64_t, std::int64_t, std::int64_t>;
std::vector<Key> by_edge_identity(const Diagram& d, const WeightedGraph& g) {
  std::vector<Key> out;
  auto ends = [&](std::int64_t e) {
    if (e < 0) return std::pair<std::int64_t, std::int64_t>(-1, -1);
    const auto& ed = g.edges[static_cast<std::size_t>(e)];
    return std::pair(std::min(ed.u, ed.v), std::max(ed.u, ed.v));
  };
  for (const auto& p : d.points) {
    auto b = ends(p.birth_cell), dd = ends(p.death_cell);
    out.emplace_back(p.dim, p.birth, p.death, p.essential, b.first, b.second, dd.first, dd.second);
  }
  std::sort(out.begin(), out.end());
  return out;
}

WeightedGraph random_graph(int n, int m, std::uint32_t seed, const std::vector<double>& levels) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> vx(0, n - 1);
  std::uniform_int_distribution<std::size_t> lv(0, levels.size() - 1);
  std::map<std::pair<int, int>, bool> seen;
  WeightedGraph g;
  while (static_cast<int>(g.edges.size()) < m) {
    int a = vx(rng), b = vx(rng);
    if (a == b || seen[{std::min(a, b), std::max(a, b)}]) continue;
    seen[{std::min(a, b), std::max(a, b)}] = true;
    g.edges.push_back({a * 7 + 3, b * 7 + 3, levels[lv(rng)]});  // sparse ids
  }
  return g;
}

}  // namespace

TEST(StressGraph, WeightsDifferingInTheLastBit) {
  const double w1 = 1.0, w2 = std::nextafter(w1, 0.0), w3 = std::nextafter(w2, 0.0);
  // Two strong contacts joined by a slightly weaker one: (w2, w3) and (w1, floor).
  WeightedGraph g{{{0, 1, w1}, {2, 3, w2}, {1, 2, w3}}};
  Diagram d = flag_persistence(g, {});
  ASSERT_EQ(d.size(), 2u) << stress::csv(d);
  d.canonicalize();
  EXPECT_EQ(d.points[0].birth, w1);
  EXPECT_TRUE(d.points[0].essential);
  EXPECT_EQ(d.points[1].birth, w2);
  EXPECT_EQ(d.points[1].death, w3);
  EXPECT_EQ(d.points[1].lifespan(), w2 - w3);  // one ulp, kept
  EXPECT_GT(d.points[1].lifespan(), 0.0);

  // A 4-cycle closed by a chord one ulp weaker than its weakest side: a loop living one ulp.
  const double c = std::nextafter(0.25, 0.0);
  WeightedGraph sq{{{0, 1, 1.0}, {1, 2, 0.5}, {2, 3, 0.75}, {3, 0, 0.25}, {0, 2, c}}};
  FlagOptions o;
  o.dims = {0, 1};
  Diagram ds = flag_persistence(sq, o);
  ASSERT_EQ(generator_count(ds, 1), 1u) << stress::csv(ds);
  for (const auto& p : ds.points)
    if (p.dim == 1) {
      EXPECT_EQ(p.birth, 0.25);
      EXPECT_EQ(p.death, c);
      EXPECT_FALSE(p.essential);
    }
}

TEST(StressGraph, NearlyTiedRandomGraphsAreOrderInvariant) {
  // Weights from a ladder of consecutive doubles: every comparison is a last-bit one.
  std::vector<double> ladder{1e-3};
  for (int i = 0; i < 5; ++i) ladder.push_back(std::nextafter(ladder.back(), 1.0));
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    WeightedGraph g = random_graph(40, 140, seed, ladder);
    FlagOptions o;
    o.dims = {0, 1, 2};
    Diagram d = flag_persistence(g, o);
    ASSERT_TRUE(stress::all_finite_superlevel(d));
    // Shuffle the edges and flip orientations: same diagram, same generating edges.
    WeightedGraph h = g;
    std::mt19937 rng(seed * 31);
    std::shuffle(h.edges.begin(), h.edges.end(), rng);
    for (std::size_t i = 0; i < h.edges.size(); i += 2) std::swap(h.edges[i].u, h.edges[i].v);
    Diagram dh = flag_persistence(h, o);
    EXPECT_EQ(by_edge_identity(d, g), by_edge_identity(dh, h)) << "seed " << seed;
    for (int dim = 0; dim <= 2; ++dim) EXPECT_EQ(total_persistence(d, dim), total_persistence(dh, dim));
  }
}

TEST(StressGraph, AllEqualWeights) {
  // A 5-cycle (no chords) with equal weights: one component, one loop that never dies.
  WeightedGraph cyc{{{0, 1, 2.0}, {1, 2, 2.0}, {2, 3, 2.0}, {3, 4, 2.0}, {4, 0, 2.0}}};
  FlagOptions o;
  o.dims = {0, 1};
  Diagram d = flag_persistence(cyc, o);
  ASSERT_EQ(d.size(), 2u) << stress::csv(d);
  for (const auto& p : d.points) {
    EXPECT_TRUE(p.essential);
    EXPECT_EQ(p.birth, 2.0);
    EXPECT_EQ(p.death, 0.0);
  }
  // K5 with equal weights: contractible at the one level -> a single essential component.
  WeightedGraph k5;
  for (int a = 0; a < 5; ++a)
    for (int b = a + 1; b < 5; ++b) k5.edges.push_back({a, b, 3.0});
  o.dims = {0, 1, 2};
  Diagram dk = flag_persistence(k5, o);
  ASSERT_EQ(dk.size(), 1u) << stress::csv(dk);
  EXPECT_EQ(dk.points[0].dim, 0);
}

TEST(StressGraph, ExtremeMagnitudesAndSubnormals) {
  const double tiny = std::numeric_limits<double>::denorm_min();
  std::vector<double> levels{tiny, 2 * tiny, 1e-300, 1e-150, 1.0, 1e150, 1e300,
                             std::numeric_limits<double>::max()};
  for (std::uint32_t seed = 1; seed <= 6; ++seed) {
    WeightedGraph g = random_graph(30, 90, seed, levels);
    FlagOptions o;
    o.dims = {0, 1, 2};
    Diagram d = flag_persistence(g, o);
    ASSERT_TRUE(stress::all_finite_superlevel(d));
    for (const auto& p : d.points) {
      ASSERT_GE(p.birth_cell, 0);
      EXPECT_EQ(p.birth, g.edges[static_cast<std::size_t>(p.birth_cell)].weight);
      if (!p.essential) {
        EXPECT_EQ(p.death, g.edges[static_cast<std::size_t>(p.death_cell)].weight);
      }
    }
    // TP0 with DBL_MAX lifespans overflows a plain sum only if more than one is that big;
    // it must be finite or +inf, never NaN.
    for (int dim = 0; dim <= 2; ++dim) EXPECT_FALSE(std::isnan(total_persistence(d, dim)));
    // Replacing the weights by their ranks (same order, same ties) pairs the same edges.
    WeightedGraph s = g;
    for (auto& e : s.edges)
      e.weight = 1.0 + static_cast<double>(std::lower_bound(levels.begin(), levels.end(), e.weight) - levels.begin());
    Diagram ds = flag_persistence(s, o);
    ASSERT_EQ(d.size(), ds.size());
    auto a = by_edge_identity(d, g), b = by_edge_identity(ds, s);
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(std::get<0>(a[i]), std::get<0>(b[i]));
      EXPECT_EQ(std::get<4>(a[i]), std::get<4>(b[i]));
      EXPECT_EQ(std::get<5>(a[i]), std::get<5>(b[i]));
      EXPECT_EQ(std::get<6>(a[i]), std::get<6>(b[i]));
      EXPECT_EQ(std::get<7>(a[i]), std::get<7>(b[i]));
    }
  }
}
