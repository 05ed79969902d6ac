// Differential tests of the cohomology path of flag_persistence (dense graphs, dim 1,
// docs/engine.md): forced on every input, it must give exactly the boundary pass's
// diagram (values, cells, order) and GUDHI's multiset, on random dense and sparse graphs
// with ties and floors, disconnected graphs, complete graphs K_n, and byte-identical
// results when frames are computed on 1 or 2 threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <set>

#include "flag_reference.hpp"
#include "forcescape/common/parallel.hpp"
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

ft::Diagram run(const ft::WeightedGraph& g, DimSet dims, double floor, ft::FlagAlgorithm alg) {
  ft::FlagOptions opt;
  opt.dims = dims;
  opt.floor = floor;
  opt.algorithm = alg;
  return ft::flag_persistence(g, opt);
}

// cohomology == boundary point by point; both == GUDHI as multisets (when asked)
void expect_same(const ft::WeightedGraph& g, double floor, const std::string& what, bool gudhi = true) {
  for (DimSet dims : {DimSet{0, 1}, DimSet{1}}) {
    const ft::Diagram c = run(g, dims, floor, ft::FlagAlgorithm::cohomology);
    const ft::Diagram b = run(g, dims, floor, ft::FlagAlgorithm::boundary);
    const ft::Diagram a = run(g, dims, floor, ft::FlagAlgorithm::automatic);
    ASSERT_EQ(c.points.size(), b.points.size()) << what << ", dims mask " << dims.mask();
    for (std::size_t i = 0; i < c.points.size(); ++i)
      ASSERT_TRUE(c.points[i] == b.points[i]) << what << ", dims mask " << dims.mask() << ", point " << i;
    ASSERT_TRUE(a.points == b.points) << what;
    if (gudhi) {
      ASSERT_EQ(fo::diff(fo::from_diagram(c), fo::flag(g, dims, floor)), "") << what;
    }
  }
}

// G(n, p) with weights from `levels` (ties) or continuous, ids dense or spread out,
// edges shuffled and randomly oriented.
ft::WeightedGraph gnp(ti::Rand& r, int n, double p, const std::vector<double>& levels, bool spread_ids) {
  ft::WeightedGraph g;
  auto id = [&](int i) { return spread_ids ? std::int64_t{7919} * i + 3 : std::int64_t{i}; };
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (r.coin(p)) {
        const double w = levels.empty() ? r.uniform() : levels[r.below(levels.size())];
        if (r.coin(0.5)) g.edges.push_back({id(i), id(j), w});
        else g.edges.push_back({id(j), id(i), w});
      }
  r.shuffle(g.edges);
  return g;
}

ft::WeightedGraph complete(int n, ti::Rand& r, const std::vector<double>& levels) { return gnp(r, n, 1.0, levels, false); }

}  // namespace

TEST(FlagDense, RandomDenseWithTies) {
  ti::Rand r(20261217);
  for (int k = 0; k < 120; ++k) {
    const int n = static_cast<int>(r.range(3, 45));
    const double p = std::vector<double>{0.25, 0.5, 0.8, 1.0}[r.below(4)];
    const int nl = std::vector<int>{0, 1, 2, 5, 40}[r.below(5)];
    const auto levels = nl ? ti::level_set(r, nl, 0, 10, r.coin(0.5)) : std::vector<double>{};
    const auto g = gnp(r, n, p, levels, r.coin(0.3));
    const double floor = r.coin(0.5) ? 0.0 : (levels.empty() ? r.uniform() : levels[r.below(levels.size())]);
    expect_same(g, floor, "G(" + std::to_string(n) + ", " + std::to_string(p) + ") #" + std::to_string(k));
  }
}

TEST(FlagDense, CompleteGraphs) {
  ti::Rand r(13);
  for (int n = 2; n <= 24; ++n)
    for (int nl : {0, 1, 3}) {
      const auto levels = nl ? ti::level_set(r, nl, 1, 9, true) : std::vector<double>{};
      expect_same(complete(n, r, levels), 0, "K" + std::to_string(n) + " levels " + std::to_string(nl));
    }
  // larger, against the boundary pass only (GUDHI's expansion of K_n is slow)
  for (int n : {60, 90}) expect_same(complete(n, r, {}), 0, "K" + std::to_string(n), false);
  // K_n is contractible: no essential loop, but finite ones
  const auto d = run(complete(40, r, {}), {1}, 0, ft::FlagAlgorithm::cohomology);
  EXPECT_FALSE(d.points.empty());
  for (const auto& p : d.points) EXPECT_FALSE(p.essential);
}

TEST(FlagDense, Disconnected) {
  ti::Rand r(77);
  for (int k = 0; k < 40; ++k) {
    ft::WeightedGraph g;
    std::int64_t base = 0;
    const int parts = static_cast<int>(r.range(2, 5));
    const auto levels = ti::level_set(r, 4, 0, 5, false);
    for (int c = 0; c < parts; ++c) {
      const int n = static_cast<int>(r.range(1, 14));
      const auto part = gnp(r, n, r.coin(0.5) ? 1.0 : 0.6, r.coin(0.5) ? levels : std::vector<double>{}, false);
      for (auto e : part.edges) g.edges.push_back({e.u + base, e.v + base, e.weight});
      base += n + static_cast<std::int64_t>(r.below(3));  // gaps: isolated ids
    }
    r.shuffle(g.edges);
    expect_same(g, r.coin(0.5) ? 0.0 : levels[1], "disconnected #" + std::to_string(k));
  }
}

TEST(FlagDense, SparseGraphsAndPackings) {
  ti::Rand r(4242);
  for (int k = 0; k < 60; ++k) {
    const auto levels = ti::level_set(r, static_cast<int>(r.range(1, 30)), 0, 20, r.coin(0.5));
    const auto g = ti::random_graph(r, static_cast<int>(r.range(1, 6)), 40, levels, 0.7);
    expect_same(g, r.coin(0.6) ? 0.0 : levels[levels.size() / 2], "sparse #" + std::to_string(k));
  }
  int k = 0;
  for (int dim : {2, 3})
    for (int levels : {0, 3}) {
      fs::PackingOptions o;
      o.n_particles = dim == 2 ? 3000 : 1500;
      o.seed = 900 + static_cast<std::uint64_t>(k++);
      o.force_levels = levels;
      const auto g = fs::contact_graph(dim == 2 ? fs::disk_packing_2d(o) : fs::sphere_packing_3d(o));
      expect_same(g, 0, "packing " + std::to_string(k));
    }
}

TEST(FlagDense, SameBytesOnOneAndTwoThreads) {
  // frames computed in parallel (each thread its own buffers) give the bytes of a serial run
  ti::Rand r(99);
  std::vector<ft::WeightedGraph> frames;
  for (int k = 0; k < 12; ++k)
    frames.push_back(gnp(r, static_cast<int>(r.range(20, 70)), k % 3 == 0 ? 1.0 : 0.5,
                         k % 2 ? ti::level_set(r, 6, 0, 4, false) : std::vector<double>{}, false));
  auto bytes = [](const ft::Diagram& d) {
    std::string s;
    for (std::size_t i = 0; i < d.points.size(); ++i) {
      const auto& p = d.points[i];
      std::string one;
      for (double v : {p.birth, p.death}) one.append(reinterpret_cast<const char*>(&v), sizeof v);
      for (std::int64_t v : {p.birth_cell, p.death_cell}) one.append(reinterpret_cast<const char*>(&v), sizeof v);
      one += static_cast<char>(p.dim);
      one += static_cast<char>(p.essential);
      s += one;
    }
    return s;
  };
  for (unsigned threads : {1u, 2u}) {
    std::vector<std::string> out(frames.size()), ref(frames.size());
    forcescape::common::parallel_for(frames.size(), threads, [&](std::size_t i) {
      out[i] = bytes(run(frames[i], {0, 1}, 0, ft::FlagAlgorithm::automatic));
    });
    for (std::size_t i = 0; i < frames.size(); ++i) {
      ref[i] = bytes(run(frames[i], {0, 1}, 0, ft::FlagAlgorithm::boundary));
      EXPECT_EQ(out[i], ref[i]) << "frame " << i << ", threads " << threads;
    }
  }
}

TEST(FlagDense, DimTwoStaysOnTheBoundaryPass) {
  ti::Rand r(5);
  const auto g = complete(14, r, {});
  const auto c = run(g, {0, 1, 2}, 0, ft::FlagAlgorithm::cohomology);
  EXPECT_EQ(fo::diff(fo::from_diagram(c), fo::flag(g, {0, 1, 2}, 0)), "");
}

TEST(FlagOrder, AnyEdgeOrderAndOrientationGivesTheSameDiagram) {
  // The tie order is (weight desc, min id, max id) whatever the order and orientation of
  // g.edges: a shuffled, flipped copy gives the same points, and the same cells once
  // mapped back through the permutation. Inputs with long runs of equal weights (more
  // than 32 edges a weight: the runs are radix-sorted by ends) and with none, on both
  // dim-1 passes. (Points equal in dim, birth and death are in the order of their cells'
  // indices, the canonical order, which follows g.edges: compared after the mapping.)
  ti::Rand r(31);
  std::vector<std::pair<std::string, ft::WeightedGraph>> inputs;
  for (int nl : {0, 1, 2, 7})
    for (double p : {0.3, 1.0}) {
      const auto levels = nl ? ti::level_set(r, nl, 0, 6, true) : std::vector<double>{};
      inputs.push_back({"G(30, " + std::to_string(p) + ") levels " + std::to_string(nl), gnp(r, 30, p, levels, nl == 2)});
    }
  for (int levels : {0, 2}) {
    fs::PackingOptions o;
    o.n_particles = 1500;
    o.seed = 61 + static_cast<std::uint64_t>(levels);
    o.force_levels = levels;
    inputs.push_back({"packing levels " + std::to_string(levels), fs::contact_graph(fs::disk_packing_2d(o))});
  }
  std::size_t points = 0;
  for (const auto& [what, g] : inputs) {
    std::vector<std::size_t> perm(g.edges.size());
    for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
    r.shuffle(perm);
    ft::WeightedGraph h;  // h.edges[i] = g.edges[perm[i]], flipped at random
    for (std::size_t i : perm) {
      const auto& e = g.edges[i];
      h.edges.push_back(r.coin(0.5) ? ft::WeightedEdge{e.v, e.u, e.weight} : e);
    }
    auto back = [&](std::int64_t c) { return c < 0 ? c : static_cast<std::int64_t>(perm[static_cast<std::size_t>(c)]); };
    for (DimSet dims : {DimSet{0, 1}, DimSet{1}, DimSet{0, 1, 2}})
      for (ft::FlagAlgorithm alg : {ft::FlagAlgorithm::boundary, ft::FlagAlgorithm::cohomology}) {
        const ft::Diagram a = run(g, dims, 0, alg);
        ft::Diagram b = run(h, dims, 0, alg);
        ASSERT_EQ(a.points.size(), b.points.size()) << what;
        points += a.points.size();
        for (auto& q : b.points) {
          q.birth_cell = back(q.birth_cell);
          q.death_cell = back(q.death_cell);
        }
        ASSERT_TRUE(std::is_sorted(a.points.begin(), a.points.end(), ft::canonical_less)) << what;
        std::sort(b.points.begin(), b.points.end(), ft::canonical_less);
        for (std::size_t i = 0; i < a.points.size(); ++i)
          ASSERT_TRUE(a.points[i] == b.points[i]) << what << ", dims mask " << dims.mask() << ", point " << i;
      }
  }
  EXPECT_GT(points, 1000u);  // (a single weight level may be 0, the floor: no point)
}
