// Differential tests: the engine's superlevel flag-complex persistence against GUDHI
// 3.7.1's Simplex_tree (insert, expansion, Z/2 cohomology; gudhi_oracle.hpp) on seeded
// random graphs with ties, several components and isolated edges, and on synthetic 2D
// disk packings (planar-like, many triangles) and 3D sphere packings (tetrahedra).
// Exact multiset equality of (dim, birth, death, essential).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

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
  };
  for (const auto& g : bad) {
    EXPECT_TRUE(ft::find_defect(g).has_value());
    EXPECT_THROW(ft::flag_persistence(g, {}), std::invalid_argument);
  }
  ft::FlagOptions three;
  three.dims = {0, 3};
  EXPECT_THROW(ft::flag_persistence(ft::WeightedGraph{{{0, 1, 1}}}, three), std::invalid_argument);
  EXPECT_FALSE(ft::find_defect(ft::WeightedGraph{{{0, 1, 0}, {1, 2, 3}}}).has_value());
}
