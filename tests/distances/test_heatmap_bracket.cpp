// The approximate heat map's brackets without a solve (issue 13.4, wasserstein_bracket.cpp):
// the plan of (A, B) composed with the plan of (B, C) is an actual matching of (A, C)
// (every point's mass once, its cost the upper bound), and the dual from A's potentials
// of (A, B), c-transformed twice, is a lower bound: lb <= W_q(A, C)^q <= ub, against a
// cold exact solve, on random diagrams, integer points (ties), empty diagrams, points on
// the diagonal, essential points and duplicates, q = 1, 2, 3.5. Then the 1% heat map with
// bracketed pairs (they must occur: the count is checked) certified pair by pair, the same
// bytes at 1 and 3 threads and shuffled; and the same on real diagrams (the dim-1 flag
// diagrams of the A_mu0p1 LIGGGHTS frames in ../shared/data, drifted as bench_distances
// heatmap drifts them).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "../support/require.hpp"
#include "distance_test_util.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/lammps_import.hpp"
#include "forcescape/topology/distance_series.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "forcescape/topology/wasserstein.hpp"
#include "wasserstein_detail.hpp"

namespace ft = forcescape::topology;
namespace fd = forcescape::topology::detail;
using fstest::Diagram;
using fstest::pt;

namespace {

constexpr double kRound = 1e-12;

Diagram with_specials(std::mt19937_64& rng, Diagram d) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 3; ++k) {
    const double x = u(rng);
    d.points.push_back(pt(x, x));  // on the diagonal
  }
  for (int k = 0; k < 3; ++k) d.points.push_back(pt(u(rng), 0.0, 0, true));  // essential
  if (!d.points.empty()) d.points.push_back(d.points.front());                // duplicate
  return d;
}

// Every point of a's and c's mass exactly once in the plan.
void expect_complete(const fd::PreparedPoints& a, const fd::PreparedPoints& c,
                     const std::vector<fd::PlanEntry>& plan, const std::string& what) {
  std::vector<std::int64_t> ma(a.x.size(), 0), mc(c.x.size(), 0);
  for (const auto& e : plan) {
    EXPECT_GT(e.amount, 0) << what;
    if (e.a >= 0) ma[static_cast<std::size_t>(e.a)] += e.amount;
    if (e.b >= 0) mc[static_cast<std::size_t>(e.b)] += e.amount;
  }
  EXPECT_EQ(ma, a.w) << what;
  EXPECT_EQ(mc, c.w) << what;
}

struct Triple {
  std::string name;
  Diagram a, b, c;
};

std::vector<Triple> triples(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Triple> v;
  for (std::size_t n : {1, 9, 60, 250}) {
    auto a = fstest::random_diagram(rng, n);
    auto b = fstest::next_frame(rng, a, 0.02, 0.1);
    auto c = fstest::next_frame(rng, b, 0.02, 0.1);
    v.push_back({"drifting " + std::to_string(n), a, b, c});
    v.push_back({"independent " + std::to_string(n), fstest::random_diagram(rng, n),
                 fstest::random_diagram(rng, n), fstest::random_diagram(rng, n + 3)});
    v.push_back({"specials " + std::to_string(n), with_specials(rng, a), with_specials(rng, b),
                 with_specials(rng, c)});
    auto ia = fstest::integer_diagram(rng, n, 6);
    auto ib = fstest::integer_diagram(rng, n, 6);
    v.push_back({"integer ties " + std::to_string(n), ia, ib, fstest::integer_diagram(rng, n + 1, 6)});
    v.push_back({"far scale " + std::to_string(n), a, b, fstest::scaled(c, 1.5)});
  }
  const auto some = fstest::random_diagram(rng, 30);
  const Diagram none;
  v.push_back({"empty A", none, some, fstest::next_frame(rng, some, 0.02, 0.1)});
  v.push_back({"empty B", some, none, fstest::next_frame(rng, some, 0.02, 0.1)});
  v.push_back({"empty C", some, fstest::next_frame(rng, some, 0.02, 0.1), none});
  v.push_back({"all empty", none, none, none});
  v.push_back({"equal", some, some, some});
  Diagram diag_only;
  for (double x : {0.1, 0.5, 0.5, 2.0}) diag_only.points.push_back(pt(x, x));
  v.push_back({"diagonal only", diag_only, some, diag_only});
  return v;
}

}  // namespace

TEST(HeatMapBracket, ComposedPlanAndDualBracketTheOptimum) {
  std::size_t checked = 0;
  for (double q : {1.0, 2.0, 3.5}) {
    for (const auto& t : triples(7)) {
      const std::string what = t.name + ", q = " + std::to_string(q);
      const auto A = fd::prepare_frame(t.a.points, 0, false);
      const auto B = fd::prepare_frame(t.b.points, 0, false);
      const auto C = fd::prepare_frame(t.c.points, 0, false);
      std::vector<fd::PlanEntry> ab, bc, ac;
      fd::WarmStart wab, wbc;
      fd::wasserstein_cost(A.all, B.all, q, 0, &ab, &wab);
      fd::wasserstein_cost(B.all, C.all, q, 0, &bc, &wbc);
      const double scale = 0.5;  // any power of two: the bounds are sums of (d / scale)^q
      const fd::Power pw(q, scale);
      const double ub = fd::compose_plans(A.all, B.all, C.all, ab, bc, pw, ac);
      ASSERT_TRUE(std::isfinite(ub)) << what;
      expect_complete(A.all, C.all, ac, what);
      EXPECT_EQ(ub, fd::plan_cost(A.all, C.all, ac, pw)) << what;
      // A's potentials of (A, B) in this scale (any u gives a valid bound; these give a good one).
      std::vector<double> u = wab.u;
      if (wab.scale > 0)
        for (auto& x : u) x *= std::pow(wab.scale / scale, q);
      const double lb = fd::dual_bound(A.all, C.all, u, pw);
      ft::WassersteinOptions ox;
      ox.q = q;
      const double w = ft::wasserstein(t.a, t.c, 0, ox).value;
      const double wq = std::pow(w / scale, q);
      EXPECT_LE(lb, wq * (1 + kRound) + 1e-300) << what << ": lb " << lb << " W^q " << wq;
      EXPECT_GE(ub, wq * (1 - kRound)) << what << ": ub " << ub << " W^q " << wq;
      // The dual is feasible for every pair: u' <= diagonal costs (checked through the bound
      // with no potentials: only the diagonal costs, at most the optimum).
      std::vector<double> none;
      const double lb0 = fd::dual_bound(A.all, C.all, none, pw);
      EXPECT_LE(lb0, wq * (1 + kRound) + 1e-300) << what;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 3u * triples(7).size());
}

namespace {

// Two far blocks of slowly drifting frames (consecutive frames 1% apart, the blocks a
// force scale apart): the pairs across the blocks are bracketed without a solve.
std::vector<Diagram> blocks_of_frames(std::mt19937_64& rng, std::size_t per_block, std::size_t n) {
  std::vector<Diagram> frames;
  for (int block = 0; block < 2; ++block) {
    Diagram d = with_specials(rng, fstest::random_diagram(rng, n, block == 0 ? 1.0 : 3.0));
    for (std::size_t t = 0; t < per_block; ++t) {
      frames.push_back(d);
      d = fstest::next_frame(rng, d, 0.003, 0.01);
    }
  }
  return frames;
}

// Every pair of a 1% matrix certified against an exact solve (cold: ft::wasserstein; or
// the exact matrix, whose values test_distance_series.cpp checks against cold solves to
// 1e-12); returns the pairs bracketed without a solve, on this thread, through the row
// solver the matrix uses.
std::size_t check_heat_map(const std::vector<Diagram>& frames, int dim, double q, const std::string& what,
                           bool cold_reference = true) {
  ft::WassersteinOptions oa, ox;
  oa.q = ox.q = q;
  oa.rel_error = 0.01;
  const auto m1 = ft::distance_matrix(frames, dim, oa, {}, 1);
  const auto m3 = ft::distance_matrix(frames, dim, oa, {}, 3);
  auto shuffled = frames;
  std::mt19937_64 rng(5);
  for (auto& f : shuffled) std::shuffle(f.points.begin(), f.points.end(), rng);
  const auto ms = ft::distance_matrix(shuffled, dim, oa, {}, 2);
  ft::DistanceMatrix mx;
  if (!cold_reference) mx = ft::distance_matrix(frames, dim, ox, {}, 2);
  for (std::size_t i = 0; i < m1.n; ++i)
    for (std::size_t j = 0; j < m1.n; ++j) {
      const auto& r = m1.at(i, j);
      for (const auto* other : {&m3.at(i, j), &ms.at(i, j)}) {
        EXPECT_EQ(r.value, other->value) << what << ": " << i << "," << j;
        EXPECT_EQ(r.lower, other->lower) << what << ": " << i << "," << j;
        EXPECT_EQ(r.upper, other->upper) << what << ": " << i << "," << j;
      }
      if (i == j) continue;
      const double w = cold_reference ? ft::wasserstein(frames[i], frames[j], dim, ox).value : mx.at(i, j).value;
      const std::string at = what + ": pair " + std::to_string(i) + "," + std::to_string(j);
      EXPECT_LE(r.lower, w * (1 + kRound)) << at;
      EXPECT_LE(w, r.upper * (1 + kRound)) << at;
      EXPECT_LE(r.upper, 1.01 * r.lower * (1 + kRound)) << at;
      EXPECT_EQ(r.value, r.upper) << at;
    }
  // The same rows on this thread, counting the bracketed pairs (and the same values).
  const auto plan = fd::plan_matrix(frames, dim, oa, 1);
  const auto before = fd::bracket_stats().bracketed;
  for (std::size_t i = 0; i + 1 < frames.size(); ++i)
    fd::solve_row(plan, i, oa, [&](std::size_t j, const ft::DistanceResult& r) {
      EXPECT_EQ(r.value, m1.at(i, j).value) << what << ": " << i << "," << j;
    });
  return fd::bracket_stats().bracketed - before;
}

}  // namespace

TEST(HeatMapBracket, CertifiedDeterministicAndUsed) {
  for (double q : {1.0, 2.0}) {
    std::mt19937_64 rng(11);
    auto frames = blocks_of_frames(rng, 6, 80);
    frames.insert(frames.begin() + 8, Diagram{});  // an empty frame inside the second block
    const auto bracketed = check_heat_map(frames, 0, q, "blocks, q = " + std::to_string(q));
    std::printf("blocks q=%g: %zu bracketed\n", q, bracketed);
    EXPECT_GT(bracketed, 10u) << "q = " << q;
  }
}

TEST(HeatMapBracket, RealDemDiagrams) {
  namespace dem = forcescape::dem;
  const std::string base = std::string(FORCESCAPE_SHARED_DATA) + "/dem/A_mu0p1/A_mu0p1";
  if (!std::filesystem::exists(base + "_contacts.dump")) FORCESCAPE_MISSING_DATA() << base + "_contacts.dump";
  dem::DumpPairReader reader(base + "_particles.dump", base + "_contacts.dump",
                             dem::ColumnMap::parse("id1=1,id2=2,fnx=7,fny=8,fnz=9,ftx=10,fty=11,ftz=12"));
  std::vector<ft::WeightedGraph> graphs;
  dem::ContactNetwork net;
  while (reader.next(net) && graphs.size() < 3) {
    ft::WeightedGraph g;
    dem::graph_view(net, dem::GraphViewOptions{}, g);
    graphs.push_back(std::move(g));
  }
  ASSERT_GE(graphs.size(), 3u);
  // Frames 1 and 2 of the run, each drifted over 6 frames (bench_distances heatmap's law:
  // every contact force times exp(0.02 (t - t_k) g_e)).
  std::mt19937_64 rng(1);
  std::normal_distribution<double> gauss;
  ft::FlagOptions fo;
  fo.dims = ft::DimSet{1};
  std::vector<Diagram> frames;
  for (std::size_t k : {1, 2}) {
    std::vector<double> g(graphs[k].edges.size());
    for (auto& x : g) x = gauss(rng);
    for (int t = 0; t < 6; ++t) {
      ft::WeightedGraph w = graphs[k];
      for (std::size_t e = 0; e < w.edges.size(); ++e) w.edges[e].weight *= std::exp(0.02 * (t - 3) * g[e]);
      frames.push_back(ft::flag_persistence(w, fo));
    }
  }
  const auto bracketed = check_heat_map(frames, 1, 2.0, "A_mu0p1 frames 1, 2", false);
  std::printf("A_mu0p1: %zu pairs bracketed\n", bracketed);
  EXPECT_GT(bracketed, 5u);  // the pairs across the two frames' blocks
}

// Far from 1 the brackets' sums of (d / scale)^q must neither overflow nor underflow: the
// scale is the previous solve's (a power of two near W); a non-finite bound means a solve.
TEST(HeatMapBracket, ExtremeMagnitudesCertified) {
  for (double mag : {1e-150, 1e150}) {
    std::mt19937_64 rng(13);
    auto frames = blocks_of_frames(rng, 5, 40);
    for (auto& f : frames) f = fstest::scaled(f, mag);
    const auto bracketed = check_heat_map(frames, 0, 2.0, "magnitude " + std::to_string(mag));
    EXPECT_GT(bracketed, 3u) << "magnitude " << mag;
  }
}
