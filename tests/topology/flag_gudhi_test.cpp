// Differential tests: the engine's superlevel flag-complex persistence against GUDHI
// 3.7.1's Simplex_tree (insert, expansion, Z/2 cohomology; gudhi_oracle.hpp) on seeded
// random graphs with ties, several components and isolated edges, and on synthetic 2D
// disk packings (planar-like, many triangles) and 3D sphere packings (tetrahedra).
// Exact multiset equality of (dim, birth, death, essential).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <thread>

#include "flag_reference.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "gudhi_oracle.hpp"
#include "test_inputs.hpp"

namespace fo = forcescape::oracle;
namespace ft = forcescape::topology;
namespace fs = forcescape::synthetic;
namespace ti = forcescape::testinputs;
using ft::DimSet;

namespace {

void expect_same(const ft::WeightedGraph& g, DimSet dims, double floor, const std::string& what) {
  ft::FlagOptions opt;
  opt.dims = dims;
  opt.floor = floor;
  const ft::Diagram d = ft::flag_persistence(g, opt);
  ASSERT_EQ(fo::diff(fo::from_diagram(d), fo::flag(g, dims, floor)), "")
      << what << " (" << g.edges.size() << " edges, dims mask " << dims.mask() << ", floor "
      << floor << ")";
  ft::Diagram sorted = d;  // returned in canonical order
  sorted.canonicalize();
  ASSERT_TRUE(sorted.points == d.points) << what;
  for (const auto& p : d.points) {
    ASSERT_GT(p.birth, p.death) << what;
    ASSERT_GE(p.birth_cell, 0) << what;
    ASSERT_LT(p.birth_cell, static_cast<std::int64_t>(g.edges.size())) << what;
    // Every simplex takes its value from an edge: the cells carry the values.
    ASSERT_EQ(g.edges[static_cast<std::size_t>(p.birth_cell)].weight, p.birth) << what;
    if (!p.essential) {
      ASSERT_GE(p.death_cell, 0) << what;
      ASSERT_EQ(g.edges[static_cast<std::size_t>(p.death_cell)].weight, p.death) << what;
    }
  }
}

const DimSet kDimSets[] = {{0, 1}, {0}, {1}, {0, 1, 2}, {2}, {0, 2}, {1, 2}};

// The engine's diagram equals the reference algorithm's (flag_reference.hpp) point by
// point: values, birth/death cells and order.
void expect_same_cells(const ft::WeightedGraph& g, DimSet dims, double floor, const std::string& what) {
  ft::FlagOptions opt;
  opt.dims = dims;
  opt.floor = floor;
  const ft::Diagram d = ft::flag_persistence(g, opt);
  const ft::Diagram ref = forcescape::flagref::flag_persistence(g, opt);
  ASSERT_EQ(d.points.size(), ref.points.size()) << what << ", dims mask " << dims.mask();
  for (std::size_t i = 0; i < d.points.size(); ++i)
    ASSERT_TRUE(d.points[i] == ref.points[i]) << what << ", dims mask " << dims.mask() << ", point " << i;
  EXPECT_EQ(d.cell_kind, ref.cell_kind);
  EXPECT_EQ(d.floor, ref.floor);
}

// Random geometric graph: n points in the unit square (dim 2) or cube (dim 3), an edge
// between points closer than `radius` (dense: many triangles sharing their last edge,
// K4s and K5s); weights from `levels` (ties) or continuous when levels is empty. Ids
// dense (0..n-1) or huge and sparse; edges shuffled, random orientation.
ft::WeightedGraph geometric_graph(ti::Rand& r, int n, int dim, double radius,
                                  const std::vector<double>& levels, bool huge_ids) {
  std::vector<std::array<double, 3>> x(static_cast<std::size_t>(n));
  for (auto& p : x) p = {r.uniform(), r.uniform(), dim == 3 ? r.uniform() : 0.0};
  auto id = [&](int i) { return huge_ids ? std::int64_t{1000003} * i + 12345 : std::int64_t{i}; };
  ft::WeightedGraph g;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const auto &p = x[static_cast<std::size_t>(i)], &q = x[static_cast<std::size_t>(j)];
      const double d2 = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]);
      if (d2 >= radius * radius) continue;
      const double w = levels.empty() ? 10 * r.uniform() : levels[r.below(levels.size())];
      if (r.coin(0.5)) g.edges.push_back({id(i), id(j), w});
      else g.edges.push_back({id(j), id(i), w});
    }
  r.shuffle(g.edges);
  return g;
}

fs::Packing small_packing(int dim, std::int64_t n, std::uint64_t seed, fs::ForceModel model,
                          int levels) {
  fs::PackingOptions o;
  o.n_particles = n;
  o.seed = seed;
  o.force_model = model;
  o.force_levels = levels;
  return dim == 2 ? fs::disk_packing_2d(o) : fs::sphere_packing_3d(o);
}

}  // namespace

TEST(FlagVsGudhi, RandomGraphsWithTies) {
  ti::Rand r(201);
  for (int trial = 0; trial < 300; ++trial) {
    const int n_levels = trial % 5 == 4 ? 1000 : static_cast<int>(r.range(1, 4));
    const auto levels = ti::level_set(r, n_levels, 0, 10, n_levels < 10 && trial % 2 == 0);
    const auto g = ti::random_graph(r, static_cast<int>(r.range(1, 4)), 14, levels,
                                    0.3 + 0.6 * r.uniform());
    const DimSet dims = kDimSets[trial % 7];
    double floor = 0;
    if (trial % 3 == 1) floor = levels[r.below(levels.size())];  // ties with the floor
    if (trial % 3 == 2) floor = 10 * r.uniform();
    expect_same(g, dims, floor, "trial " + std::to_string(trial));
  }
}

TEST(FlagVsGudhi, DenseCliquesAndZeroWeights) {
  ti::Rand r(202);
  for (int trial = 0; trial < 60; ++trial) {
    // Near-complete graphs on up to 9 vertices: K4s and K5s, octahedra, ...
    ft::WeightedGraph g;
    const auto n = r.range(2, 9);
    const auto levels = ti::level_set(r, static_cast<int>(r.range(1, 3)), 0, 3, true);  // 0 included often
    for (std::int64_t a = 0; a < n; ++a)
      for (std::int64_t b = a + 1; b < n; ++b)
        if (r.coin(0.8)) g.edges.push_back({3 * a + 100, 3 * b + 100, levels[r.below(levels.size())]});
    if (g.edges.empty()) continue;
    expect_same(g, kDimSets[trial % 7], 0, "trial " + std::to_string(trial));
  }
}

TEST(FlagVsGudhi, SingleEdgesAndEmpty) {
  expect_same(ft::WeightedGraph{{{7, 3, 2.5}}}, {0, 1}, 0, "one edge");
  expect_same(ft::WeightedGraph{{{7, 3, 2.5}, {8, 9, 2.5}, {1, 2, 0}}}, {0, 1, 2}, 0, "three isolated edges");
  expect_same(ft::WeightedGraph{{{7, 3, 2.5}}}, {0}, 3, "floor above everything");
  const ft::Diagram d = ft::flag_persistence(ft::WeightedGraph{}, {});
  EXPECT_TRUE(d.points.empty());
}

TEST(FlagVsGudhi, DiskPackings2D) {
  int k = 0;
  for (auto model : {fs::ForceModel::overlap, fs::ForceModel::exponential}) {
    for (int levels : {0, 3, 12}) {
      for (std::int64_t n : {60, 400}) {
        const auto p = small_packing(2, n, 300 + static_cast<std::uint64_t>(k), model, levels);
        const auto g = fs::contact_graph(p);
        const DimSet dims = kDimSets[static_cast<std::size_t>(k++) % 7];
        expect_same(g, dims, 0, "2D packing n=" + std::to_string(n) + " levels=" + std::to_string(levels));
      }
    }
  }
}

TEST(FlagVsGudhi, DiskPacking2DThesisSize) {
  const auto p = small_packing(2, 2500, 11, fs::ForceModel::overlap, 0);
  expect_same(fs::contact_graph(p), {0, 1}, 0, "2,500 disks");
  const auto q = small_packing(2, 2500, 12, fs::ForceModel::exponential, 8);
  expect_same(fs::contact_graph(q), {0, 1}, 2, "2,500 disks, 8 force levels, floor 2");
}

TEST(FlagVsGudhi, SpherePackings3D) {
  int k = 0;
  for (auto model : {fs::ForceModel::overlap, fs::ForceModel::exponential}) {
    for (int levels : {0, 4}) {
      for (std::int64_t n : {50, 300}) {
        const auto p = small_packing(3, n, 400 + static_cast<std::uint64_t>(k), model, levels);
        const auto g = fs::contact_graph(p);
        const DimSet dims = (k++ % 2) ? DimSet{0, 1, 2} : DimSet{0, 2};
        expect_same(g, dims, 0, "3D packing n=" + std::to_string(n) + " levels=" + std::to_string(levels));
      }
    }
  }
}

TEST(FlagVsGudhi, SpherePacking3DThesisSize) {
  const auto p = small_packing(3, 5000, 13, fs::ForceModel::overlap, 0);
  expect_same(fs::contact_graph(p), {0, 1, 2}, 0, "5,000 spheres");
}

TEST(FlagVsGudhi, GeometricGraphsWithTiesAndTetrahedra) {
  // Triangles and tetrahedra entering with the same edge (the engine reduces all but the
  // first of an edge's triangles), equal weights everywhere, floors on a level.
  ti::Rand r(203);
  for (int trial = 0; trial < 120; ++trial) {
    const int dim = trial % 3 == 0 ? 2 : 3;
    const int n = static_cast<int>(r.range(8, 45));
    const double radius = (dim == 2 ? 0.25 : 0.38) + 0.2 * r.uniform();
    const int kind = trial % 4;  // 1, 2, 3 levels or continuous
    const auto levels = kind == 3 ? std::vector<double>{} : ti::level_set(r, kind + 1, 0, 5, trial % 2 == 0);
    const auto g = geometric_graph(r, n, dim, radius, levels, trial % 5 == 0);
    if (g.edges.empty()) continue;
    const DimSet dims = kDimSets[static_cast<std::size_t>(trial) % 7];
    const double floor = trial % 3 == 1 && !levels.empty() ? levels[r.below(levels.size())] : 0;
    expect_same(g, dims, floor, "geometric trial " + std::to_string(trial));
  }
}

TEST(FlagVsGudhi, HugeIdsAndNegativeZero) {
  // Ids far beyond the edge count (compacted, not used as they are) and -0 weights
  // (equal to +0, reported as +0).
  ti::Rand r(204);
  for (int trial = 0; trial < 60; ++trial) {
    const auto levels = ti::level_set(r, static_cast<int>(r.range(1, 4)), 0, 4, true);
    auto g = ti::random_graph(r, static_cast<int>(r.range(1, 4)), 14, levels, 0.7);
    for (auto& e : g.edges) {
      e.u = e.u * 7919 + (std::int64_t{1} << 40);
      e.v = e.v * 7919 + (std::int64_t{1} << 40);
      if (e.weight == 0 && r.coin(0.5)) e.weight = -0.0;
    }
    expect_same(g, kDimSets[static_cast<std::size_t>(trial) % 7], 0, "trial " + std::to_string(trial));
  }
}

TEST(FlagCells, SameAsReferenceAlgorithm) {
  // GUDHI checks values; the cells (which edges) and the order are checked here against
  // the straightforward reduction, on every kind of input above.
  ti::Rand r(205);
  for (int trial = 0; trial < 200; ++trial) {
    const int n_levels = trial % 5 == 4 ? 1000 : static_cast<int>(r.range(1, 4));
    const auto levels = ti::level_set(r, n_levels, 0, 10, n_levels < 10 && trial % 2 == 0);
    const auto g = ti::random_graph(r, static_cast<int>(r.range(1, 5)), 30, levels, 0.3 + 0.7 * r.uniform());
    const double floor = trial % 3 == 1 ? levels[r.below(levels.size())] : trial % 3 == 2 ? 10 * r.uniform() : 0;
    for (DimSet dims : kDimSets) expect_same_cells(g, dims, floor, "random trial " + std::to_string(trial));
    const int dim = trial % 2 ? 2 : 3;
    const auto lv = trial % 4 == 3 ? std::vector<double>{} : ti::level_set(r, trial % 4 + 1, 0, 5, true);
    const auto h = geometric_graph(r, static_cast<int>(r.range(8, 60)), dim, dim == 2 ? 0.25 : 0.35, lv, trial % 7 == 0);
    expect_same_cells(h, {0, 1, 2}, 0, "geometric trial " + std::to_string(trial));
    expect_same_cells(h, {0, 2}, lv.empty() ? 2.5 : lv[0], "geometric trial " + std::to_string(trial));
  }
  int k = 0;
  for (auto model : {fs::ForceModel::overlap, fs::ForceModel::exponential})
    for (int levels : {0, 2, 12})
      for (int dim : {2, 3}) {
        const auto g = fs::contact_graph(small_packing(dim, dim == 2 ? 1500 : 800, 500 + static_cast<std::uint64_t>(k++), model, levels));
        for (DimSet dims : kDimSets) expect_same_cells(g, dims, 0, "packing " + std::to_string(k));
        expect_same_cells(g, {0, 1, 2}, levels ? 1.0 : 0.4, "packing with floor " + std::to_string(k));
      }
}

TEST(FlagCells, WideRangeCrowdedWeightsSortedAsTheReference) {
  // From 8,192 edges on, a wide range of weights is sorted by the top 33 bits of its
  // keys and each run of equal prefixes is then put in order (flag_persistence.cpp,
  // sort_weight_keys): weights crowded into one prefix (1 + k ulp: runs of hundreds,
  // unsorted, and of a few), equal weights inside such runs, and a range from 1e-300 to
  // 1e300 (every binade between) must come out in the reference algorithm's order,
  // cells included, and as GUDHI's diagram.
  ti::Rand r(207);
  for (int trial = 0; trial < 6; ++trial) {
    const int n = 2500 + 500 * trial;
    ft::WeightedGraph g;
    std::set<std::pair<std::int64_t, std::int64_t>> used;
    std::vector<int> centre(300);
    for (int& c : centre) c = static_cast<int>(r.range(-900, 900));
    while (g.edges.size() < 9000 + 700 * static_cast<std::size_t>(trial)) {
      // a local graph (vertex i to i + 1..12): triangles and loops to pair
      const auto u = static_cast<std::int64_t>(r.below(static_cast<std::uint64_t>(n)));
      const auto v = std::min<std::int64_t>(n - 1, u + r.range(1, 12));
      if (u == v || !used.insert({u, v}).second) continue;
      double w;
      const auto kind = r.below(10);
      if (kind < 4) w = std::nextafter(1.0, 2.0) + std::ldexp(static_cast<double>(r.below(trial % 2 ? 40 : 4000)), -52);
      else if (kind < 5)  // short runs: a few values 2^-40 apart around one of 300 points
        w = std::ldexp(1.0 + std::ldexp(static_cast<double>(r.below(16)), -40),
                       centre[static_cast<std::size_t>(r.below(centre.size()))]);
      else if (kind < 6) w = 1e-300 * static_cast<double>(1 + r.below(1000));
      else if (kind < 7) w = 1e300 / static_cast<double>(1 + r.below(1000));
      else w = std::ldexp(1.0 + r.uniform(), static_cast<int>(r.range(-990, 990)));
      if (r.coin(0.5)) g.edges.push_back({u, v, w});
      else g.edges.push_back({v, u, w});
    }
    r.shuffle(g.edges);
    expect_same_cells(g, {0, 1}, 0, "crowded trial " + std::to_string(trial));
    expect_same_cells(g, {1}, 1.0, "crowded trial with floor " + std::to_string(trial));
    if (trial < 2) expect_same(g, {0, 1}, 0, "crowded trial " + std::to_string(trial));
  }
}

TEST(FlagCells, ReusedBuffersAndThreads) {
  // The engine keeps its buffers per thread: results must not depend on what ran before
  // in the thread, nor on another thread running at the same time.
  const auto big = fs::contact_graph(small_packing(3, 3000, 21, fs::ForceModel::overlap, 0));
  const auto small = fs::contact_graph(small_packing(2, 200, 22, fs::ForceModel::exponential, 3));
  ft::FlagOptions all;
  all.dims = {0, 1, 2};
  const ft::Diagram b1 = ft::flag_persistence(big, all);
  const ft::Diagram s1 = ft::flag_persistence(small, all);
  const ft::Diagram b0 = ft::flag_persistence(big, {});
  EXPECT_TRUE(ft::flag_persistence(big, all).points == b1.points);
  EXPECT_TRUE(ft::flag_persistence(small, all).points == s1.points);
  EXPECT_THROW(ft::flag_persistence(ft::WeightedGraph{{{0, 1, 1}, {1, 0, 2}}}, all), std::invalid_argument);
  EXPECT_TRUE(ft::flag_persistence(big, {}).points == b0.points);
  bool ok_a = true, ok_b = true;
  std::thread ta([&] {
    for (int i = 0; i < 20; ++i) ok_a = ok_a && ft::flag_persistence(big, all).points == b1.points;
  });
  std::thread tb([&] {
    for (int i = 0; i < 20; ++i) ok_b = ok_b && ft::flag_persistence(small, all).points == s1.points;
  });
  ta.join();
  tb.join();
  EXPECT_TRUE(ok_a);
  EXPECT_TRUE(ok_b);
}

TEST(FlagVsGudhi, DefectsThrow) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const ft::WeightedGraph bad[] = {
      {{{0, 1, 1}, {1, 2, -0.5}}},  // negative weight
      {{{0, 1, nan}}},              // non-finite
      {{{0, 1, inf}}},
      {{{0, 0, 1}}},                // self-loop
      {{{0, 1, 1}, {0, 1, 2}}},     // duplicate
      {{{0, 1, 1}, {1, 0, 1}}},     // duplicate, other orientation
      {{{-1, 1, 1}}},               // negative id
      {{{5, 6, 1}, {6, 5, 2}, {1, 2, 3}, {2, 1, 1}, {3, 3, 1}}},  // self-loop reported before duplicates
      {{{5, 6, 1}, {6, 5, 2}, {1, 2, 3}, {4, 9, 1}, {2, 1, 1}}},  // the smallest duplicate pair
      {{{1LL << 50, 3, 1}, {3, 1LL << 50, 1}}},                  // duplicate among huge ids
      {{{0, 1, 1}, {1, 2, -0.0}, {2, 3, nan}, {3, 4, -1}}},       // the first defect wins
  };
  for (const auto& g : bad) {
    const auto defect = ft::find_defect(g);
    ASSERT_TRUE(defect.has_value());
    // flag_persistence reports exactly find_defect's defect, whatever the dims
    for (DimSet dims : {DimSet{}, DimSet{0}, DimSet{0, 1, 2}, DimSet{0, 3}}) {
      ft::FlagOptions opt;
      opt.dims = dims;
      try {
        (void)ft::flag_persistence(g, opt);
        ADD_FAILURE() << "no exception for " << defect->what;
      } catch (const std::invalid_argument& e) {
        EXPECT_EQ(std::string(e.what()), "edge " + std::to_string(defect->edge) + ": " + defect->what);
      }
    }
  }
  ft::FlagOptions three;
  three.dims = {0, 3};
  EXPECT_THROW(ft::flag_persistence(ft::WeightedGraph{{{0, 1, 1}}}, three), std::invalid_argument);
  EXPECT_FALSE(ft::find_defect(ft::WeightedGraph{{{0, 1, 0}, {1, 2, 3}}}).has_value());
}
