// Wasserstein / bottleneck distances: differential tests against POT (through
// gudhi.wasserstein) and GUDHI's exact bottleneck, against Hera, closed forms, metric
// properties, approximate bounds, invariance under point order, and the edge cases of
// issue 3 (empty, on/near the diagonal, multiplicity, one point, 1e-12..1e12, q=1,2,3,inf).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "../support/require.hpp"
#include "distance_test_util.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "forcescape/topology/distance_series.hpp"
#include "forcescape/topology/wasserstein.hpp"

#include "hera_oracle.hpp"

namespace ft = forcescape::topology;
using fstest::Diagram;
using fstest::pt;
using fstest::rel_diff;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double exact(const Diagram& a, const Diagram& b, double q, int dim = 0) {
  ft::WassersteinOptions o;
  o.q = q;
  const auto r = ft::wasserstein(a, b, dim, o);
  EXPECT_EQ(r.lower, r.value);
  EXPECT_EQ(r.upper, r.value);
  return r.value;
}

fstest::HeraPoints hera_pts(const Diagram& d, int dim = 0) {
  fstest::HeraPoints v;
  for (const auto& p : d.points)
    if (p.dim == dim) v.emplace_back(p.birth, p.death);
  return v;
}

double hera_w(const Diagram& a, const Diagram& b, double q, double delta) {
  return fstest::hera_wasserstein(hera_pts(a), hera_pts(b), q, delta);
}

// Cases of issue 3 for the POT/GUDHI comparison.
void add_cases(fstest::OracleBatch& batch) {
  std::mt19937_64 rng(20261213);
  const double qs[] = {1, 2, 3, 1.5, kInf};
  for (double q : qs) {
    for (std::size_t n : {1, 2, 5, 20, 80, 200}) {
      auto a = fstest::random_diagram(rng, n);
      auto b = fstest::random_diagram(rng, n + n / 3);
      batch.add(a, b, 0, q);
      batch.add(a, fstest::next_frame(rng, a, 0.01, 0.05), 0, q);
    }
    // empty vs non-empty, both empty
    batch.add(Diagram{}, fstest::random_diagram(rng, 7), 0, q);
    batch.add(fstest::random_diagram(rng, 7), Diagram{}, 0, q);
    // duplicates
    batch.add(fstest::integer_diagram(rng, 150, 6), fstest::integer_diagram(rng, 130, 6), 0, q);
    batch.add(fstest::integer_diagram(rng, 300, 3), fstest::integer_diagram(rng, 200, 4), 0, q);
    // near the diagonal
    {
      Diagram a, b;
      for (int i = 0; i < 60; ++i) {
        a.points.push_back(pt(0.5 + 0.01 * i + 1e-9, 0.5 + 0.01 * i));
        b.points.push_back(pt(0.503 + 0.01 * i + 2e-9 * i, 0.503 + 0.01 * i));
      }
      a.points.push_back(pt(1, 0));
      batch.add(a, b, 0, q);
    }
    // magnitudes
    for (double s : {1e-12, 1e-6, 1e6, 1e12}) {
      auto a = fstest::random_diagram(rng, 60);
      batch.add(fstest::scaled(a, s), fstest::scaled(fstest::next_frame(rng, a, 0.02, 0.1), s), 0, q);
    }
    // mixed magnitudes in one diagram
    {
      auto a = fstest::random_diagram(rng, 40);
      auto b = fstest::next_frame(rng, a, 0.05, 0.1);
      for (double s : {1e-12, 1e12}) {
        auto x = fstest::scaled(fstest::random_diagram(rng, 20), s);
        auto y = fstest::scaled(fstest::random_diagram(rng, 20), s);
        a.points.insert(a.points.end(), x.points.begin(), x.points.end());
        b.points.insert(b.points.end(), y.points.begin(), y.points.end());
      }
      batch.add(a, b, 0, q);
    }
  }
}

// Real diagrams: the engine's superlevel cubical persistence of consecutive synthetic
// frames (dims 0 and 1, essential points included), float and 8-bit (many duplicates).
std::vector<std::pair<Diagram, Diagram>> engine_pairs() {
  std::mt19937_64 rng(99);
  std::vector<std::pair<Diagram, Diagram>> out;
  for (int side : {12, 40, 90}) {
    auto [f0, f1] = fstest::frame_pair(rng, side, 0.1);
    ft::GridView<float> g0{f0.data(), side, side, 1}, g1{f1.data(), side, side, 1};
    out.emplace_back(ft::cubical_persistence(g0), ft::cubical_persistence(g1));
    std::vector<std::uint8_t> u0(f0.size()), u1(f1.size());
    for (std::size_t i = 0; i < f0.size(); ++i) {
      u0[i] = static_cast<std::uint8_t>(std::clamp((f0[i] - 9.0f) * 120.0f, 0.0f, 255.0f));
      u1[i] = static_cast<std::uint8_t>(std::clamp((f1[i] - 9.0f) * 120.0f, 0.0f, 255.0f));
    }
    ft::GridView<std::uint8_t> h0{u0.data(), side, side, 1}, h1{u1.data(), side, side, 1};
    out.emplace_back(ft::cubical_persistence(h0), ft::cubical_persistence(h1));
  }
  return out;
}

}  // namespace

TEST(Wasserstein, EngineDiagramsAgreeWithPot) {
  fstest::OracleBatch batch;
  const auto pairs = engine_pairs();
  for (const auto& [a, b] : pairs)
    for (int dim : {0, 1})
      for (double q : {1.0, 2.0, 3.0, kInf}) batch.add(a, b, dim, q);
  std::vector<double> ref;
  std::string why;
  bool missing = false;
  if (!batch.run(ref, why, &missing)) {
    if (missing) FORCESCAPE_MISSING_ORACLE() << why;
    FAIL() << why;
  }
  std::size_t essentials = 0, points = 0;
  for (const auto& [a, b] : pairs)
    for (const auto& p : a.points) essentials += p.essential, ++points;
  EXPECT_GT(essentials, 0u);
  EXPECT_GT(points, 500u);
  for (std::size_t i = 0; i < batch.cases.size(); ++i) {
    const auto& c = batch.cases[i];
    const double v = exact(c.a, c.b, c.q, c.dim);
    EXPECT_LE(rel_diff(v, ref[i]), std::isinf(c.q) ? 1e-12 : 1e-9)
        << "case " << i << " dim " << c.dim << " q=" << c.q << " ours=" << v << " oracle=" << ref[i];
    if (!std::isinf(c.q)) {
      // the generator-identity matching is a certified upper bound
      EXPECT_LE(v, ft::identity_matching_distance(c.a, c.b, c.dim, c.q) * (1 + 1e-12));
    }
  }
}

TEST(Wasserstein, AgreesWithPotExactAndGudhiBottleneck) {
  fstest::OracleBatch batch;
  add_cases(batch);
  std::vector<double> ref;
  std::string why;
  bool missing = false;
  if (!batch.run(ref, why, &missing)) {
    if (missing) FORCESCAPE_MISSING_ORACLE() << why;
    FAIL() << why;
  }
  double worst = 0;
  for (std::size_t i = 0; i < batch.cases.size(); ++i) {
    const auto& c = batch.cases[i];
    const double v = exact(c.a, c.b, c.q, c.dim);
    const double tolerance = std::isinf(c.q) ? 1e-12 : 1e-9;
    EXPECT_LE(rel_diff(v, ref[i]), tolerance)
        << "case " << i << " q=" << c.q << " |A|=" << c.a.size() << " |B|=" << c.b.size()
        << " ours=" << v << " oracle=" << ref[i];
    worst = std::max(worst, rel_diff(v, ref[i]));
  }
  std::printf("[          ] %zu pairs vs POT/GUDHI, worst relative difference %.3g\n",
              batch.cases.size(), worst);
}

TEST(Wasserstein, BottleneckAgreesWithHeraExact) {
  std::mt19937_64 rng(7);
  for (int rep = 0; rep < 40; ++rep) {
    const std::size_t n = 1 + rng() % 300;
    auto a = fstest::random_diagram(rng, n);
    auto b = rep % 2 ? fstest::next_frame(rng, a, 0.01, 0.05) : fstest::random_diagram(rng, n / 2 + 1);
    const double h = fstest::hera_bottleneck_exact(hera_pts(a), hera_pts(b));
    EXPECT_LE(rel_diff(exact(a, b, kInf), h), 1e-12) << "rep " << rep;
  }
}

TEST(Wasserstein, ExactLiesWithinHeraBounds) {
  std::mt19937_64 rng(11);
  for (double q : {1.0, 2.0, 3.0}) {
    for (int rep = 0; rep < 10; ++rep) {
      const std::size_t n = 5 + rng() % 400;
      auto a = fstest::random_diagram(rng, n);
      auto b = rep % 2 ? fstest::next_frame(rng, a, 0.02, 0.05) : fstest::random_diagram(rng, n);
      const double delta = 1e-3;
      const double h = hera_w(a, b, q, delta);
      const double e = exact(a, b, q);
      // Hera: its value is a matching's cost with relative error <= delta.
      EXPECT_LE(e, h * (1 + 1e-12)) << "q=" << q << " rep " << rep;
      EXPECT_GE(e * (1 + delta) * (1 + 1e-12), h) << "q=" << q << " rep " << rep;
    }
  }
}

TEST(Wasserstein, ApproximateBoundsContainExact) {
  std::mt19937_64 rng(12);
  for (double q : {1.0, 2.0, 3.0, kInf}) {
    for (double eps : {0.5, 0.1, 0.01, 1e-4}) {
      for (int rep = 0; rep < 8; ++rep) {
        const std::size_t n = 1 + rng() % 500;
        auto a = rep % 3 == 2 ? fstest::integer_diagram(rng, n, 8) : fstest::random_diagram(rng, n);
        auto b = rep % 2 ? fstest::next_frame(rng, a, 0.02, 0.05) : fstest::random_diagram(rng, n);
        const double e = exact(a, b, q);
        ft::WassersteinOptions o;
        o.q = q;
        o.rel_error = eps;
        const auto r = ft::wasserstein(a, b, 0, o);
        EXPECT_LE(r.lower, e * (1 + 1e-12)) << q << " " << eps << " " << rep;
        EXPECT_GE(r.upper, e * (1 - 1e-12)) << q << " " << eps << " " << rep;
        EXPECT_LE(r.upper, (1 + eps) * r.lower * (1 + 1e-12)) << q << " " << eps << " " << rep;
        EXPECT_EQ(r.value, r.upper);
      }
    }
  }
}

TEST(Wasserstein, MetricProperties) {
  std::mt19937_64 rng(13);
  for (double q : {1.0, 2.0, 3.0, kInf}) {
    for (int rep = 0; rep < 15; ++rep) {
      const std::size_t n = 1 + rng() % 120;
      auto a = fstest::random_diagram(rng, n);
      auto b = fstest::next_frame(rng, a, 0.05, 0.2);
      auto c = rep % 2 ? fstest::random_diagram(rng, n / 2 + 1) : fstest::next_frame(rng, b, 0.05, 0.2);
      const double ab = exact(a, b, q), ba = exact(b, a, q), bc = exact(b, c, q),
                   ac = exact(a, c, q);
      EXPECT_LE(rel_diff(ab, ba), 1e-12);
      EXPECT_EQ(exact(a, a, q), 0.0);
      EXPECT_LE(ac, (ab + bc) * (1 + 1e-12));
      EXPECT_LE(ab, (ac + bc) * (1 + 1e-12));
      EXPECT_GT(ab, 0.0);
    }
  }
}

TEST(Wasserstein, IndependentOfPointOrder) {
  std::mt19937_64 rng(14);
  for (double q : {1.0, 2.0, kInf}) {
    auto a = fstest::integer_diagram(rng, 300, 12);
    auto b = fstest::random_diagram(rng, 250, 12);
    const double v = exact(a, b, q);
    for (int rep = 0; rep < 5; ++rep) {
      std::shuffle(a.points.begin(), a.points.end(), rng);
      std::shuffle(b.points.begin(), b.points.end(), rng);
      EXPECT_EQ(exact(a, b, q), v);  // bit-identical
    }
  }
}

TEST(Wasserstein, EdgeCasesClosedForm) {
  Diagram empty;
  EXPECT_EQ(exact(empty, empty, 2), 0.0);
  EXPECT_EQ(exact(empty, empty, kInf), 0.0);
  Diagram one;
  one.points.push_back(pt(3, 1));
  EXPECT_DOUBLE_EQ(exact(one, empty, 2), 1.0);
  EXPECT_DOUBLE_EQ(exact(empty, one, 1), 1.0);
  EXPECT_DOUBLE_EQ(exact(one, empty, kInf), 1.0);
  Diagram two;
  two.points.push_back(pt(3.5, 1));
  EXPECT_DOUBLE_EQ(exact(one, two, 2), 0.5);
  EXPECT_DOUBLE_EQ(exact(one, two, kInf), 0.5);
  // Points on the diagonal are ignored: no cost, no hang.
  Diagram diag;
  for (int i = 0; i < 20000; ++i) diag.points.push_back(pt(0.25 * (i % 7), 0.25 * (i % 7)));
  EXPECT_EQ(exact(diag, empty, 2), 0.0);
  EXPECT_DOUBLE_EQ(exact(diag, one, 2), 1.0);
  EXPECT_DOUBLE_EQ(exact(diag, one, kInf), 1.0);
  // Other dimensions are not looked at.
  Diagram d1 = one;
  d1.points.push_back(pt(100, 0, 1));
  EXPECT_DOUBLE_EQ(exact(d1, one, 2, 0), 0.0);
  EXPECT_DOUBLE_EQ(exact(d1, one, 2, 1), 50.0);
}

TEST(Wasserstein, HighMultiplicityClosedFormNoHang) {
  // N copies of p against M copies of p': each pair costs min(d^q, c + c'), the rest go
  // to the diagonal. Hera hangs on inputs like this.
  const auto t0 = std::chrono::steady_clock::now();
  for (double q : {1.0, 2.0, 3.0}) {
    for (auto [N, M, dx] : {std::tuple{50000, 40000, 0.1}, std::tuple{3000, 7000, 5.0}}) {
      Diagram a, b;
      for (int i = 0; i < N; ++i) a.points.push_back(pt(10, 2));
      for (int i = 0; i < M; ++i) b.points.push_back(pt(10 + dx, 2));
      const double c = std::pow(4.0, q), cp = std::pow(0.5 * (8 + dx), q), d = std::pow(dx, q);
      const int m = std::min(N, M);
      const double cost = m * std::min(d, c + cp) + (N - m) * c + (M - m) * cp;
      EXPECT_LE(rel_diff(exact(a, b, q), std::pow(cost, 1 / q)), 1e-12) << q << " " << N;
    }
  }
  {
    Diagram a, b;
    for (int i = 0; i < 30000; ++i) a.points.push_back(pt(10, 2));
    for (int i = 0; i < 20000; ++i) b.points.push_back(pt(10.5, 2));
    EXPECT_DOUBLE_EQ(exact(a, b, kInf), 4.0);
  }
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(secs, 120.0);  // a hang guard (wall time on a shared machine), not a benchmark
}

TEST(Wasserstein, EssentialsSeparately) {
  Diagram a, b;
  a.points.push_back(pt(10, 0, 0, true));
  a.points.push_back(pt(9, 8));
  b.points.push_back(pt(9, 0));       // finite, near a's essential
  b.points.push_back(pt(9, 8.5));
  ft::WassersteinOptions o;
  o.q = 1;
  // together: (10,0)-(9,0) costs 1, (9,8)-(9,8.5) costs 0.5
  EXPECT_DOUBLE_EQ(ft::wasserstein(a, b, 0, o).value, 1.5);
  o.essentials_separately = true;
  // separately: a's essential alone goes to the diagonal (5); b's (9,0) competes with
  // (9,8) only: min(9, 4.5 + 0.5) -> both to the diagonal 5, or (9,8)-(9,8.5) 0.5 + 4.5.
  EXPECT_DOUBLE_EQ(ft::wasserstein(a, b, 0, o).value, 5 + 0.5 + 4.5);
}

TEST(Wasserstein, RejectsBadInput) {
  Diagram a, b;
  a.points.push_back(pt(1, 2));
  EXPECT_THROW(ft::wasserstein(a, b, 0), std::invalid_argument);
  Diagram n;
  n.points.push_back(pt(std::nan(""), 0));
  EXPECT_THROW(ft::wasserstein(n, b, 0), std::invalid_argument);
  ft::WassersteinOptions o;
  o.q = 0.5;
  EXPECT_THROW(ft::wasserstein(b, b, 0, o), std::invalid_argument);
  o.q = 2;
  o.rel_error = -1;
  EXPECT_THROW(ft::wasserstein(b, b, 0, o), std::invalid_argument);
}

TEST(Wasserstein, LargeConsecutiveFramesCertifiedAndFast) {
  std::mt19937_64 rng(15);
  auto a = fstest::random_diagram(rng, 20000);
  auto b = fstest::next_frame(rng, a, 0.002, 0.02);
  const auto t0 = std::chrono::steady_clock::now();
  const double e = exact(a, b, 2);
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto st = ft::last_wasserstein_stats();
  std::printf("[          ] 20k consecutive: W2=%.17g in %.3f s, %zu edges, %zu rounds, %zu searches, %zu settled\n", e,
              secs, st.edges, st.rounds, st.searches, st.settled);
  // Strong duality: the matching's cost equals the objective of a dual feasible for all
  // pairs, so the value is optimal independently of any oracle.
  EXPECT_LE(rel_diff(st.primal, st.dual), 1e-12);
  // The identity matching is an upper bound; the exact optimum cannot exceed it.
  const double id = ft::identity_matching_distance(a, b, 0, 2);
  EXPECT_LE(e, id * (1 + 1e-12));
  ft::WassersteinOptions o;
  o.rel_error = 0.01;
  const auto r = ft::wasserstein(a, b, 0, o);
  EXPECT_LE(r.lower, e * (1 + 1e-12));
  EXPECT_GE(r.upper, e * (1 - 1e-12));
}

// Issue 14, item 3: numbers right at every q. d^q over- or underflows for large q in any
// unscaled form (53.5^300 = inf, 0.5^1100 = 0: the CLI printed inf and 0); the solver works
// in units of a lower bound on W_q. Values worked out by hand.
namespace {
const double kDegrees[] = {1, 2, 3.5, 50, 300, 1100, kInf};

// (x^q + y^q)^(1/q) for x >= y > 0, written so that it neither over- nor underflows.
double two_term(double x, double y, double q) {
  return std::isinf(q) ? x : x * std::exp(std::log1p(std::pow(y / x, q)) / q);
}

Diagram diagram(std::initializer_list<std::pair<double, double>> pts) {
  Diagram d;
  for (auto [b, de] : pts) d.points.push_back(pt(b, de));
  return d;
}
}  // namespace

TEST(Wasserstein, HandComputedAtEveryDegree) {
  const Diagram empty;
  for (double q : kDegrees) {
    SCOPED_TRACE("q = " + std::to_string(q));
    // one point against nothing: half its lifespan, at every q (the reproducers)
    EXPECT_DOUBLE_EQ(exact(diagram({{200, 93}}), empty, q), 53.5);
    EXPECT_DOUBLE_EQ(exact(empty, diagram({{200, 93}}), q), 53.5);
    EXPECT_DOUBLE_EQ(exact(diagram({{2, 1}}), empty, q), 0.5);
    // both empty, identical (also with multiplicities), identical up to order
    EXPECT_EQ(exact(empty, empty, q), 0.0);
    const auto same = diagram({{5, 1}, {5, 1}, {3, 2}, {1e6, 0}, {0.25, 0.125}});
    EXPECT_EQ(exact(same, same, q), 0.0);
    EXPECT_EQ(exact(same, diagram({{0.25, 0.125}, {5, 1}, {1e6, 0}, {3, 2}, {5, 1}}), q), 0.0);
    // a twin of lower multiplicity: one copy goes to the diagonal (lifespan/2 = 1)
    EXPECT_DOUBLE_EQ(exact(diagram({{2, 0}, {2, 0}}), diagram({{2, 0}}), q), 1.0);
    // two points to the diagonal: (2^q + 1)^(1/q)
    EXPECT_DOUBLE_EQ(exact(diagram({{4, 0}, {2, 0}}), empty, q), two_term(2, 1, q));
    // equal small terms: 0.1 * 2^(1/q) (0.1^1100 underflows unscaled)
    EXPECT_DOUBLE_EQ(exact(diagram({{0.2, 0}, {0.6, 0.4}}), empty, q), two_term(0.1, 0.1, q));
    // a matched pair far from the diagonal: d_inf = 0.5 (0.5^1100 = 0 unscaled)
    EXPECT_DOUBLE_EQ(exact(diagram({{10, 0}}), diagram({{10.5, 0.25}}), q), 0.5);
    // large points matched at distance 1: the diagonal costs (5e5)^q = inf unscaled
    EXPECT_DOUBLE_EQ(exact(diagram({{1e6, 0}}), diagram({{1e6 + 1, 0}}), q), 1.0);
    // matched pair + a small point to the diagonal: (0.5^q + 0.25^q)^(1/q)
    EXPECT_DOUBLE_EQ(exact(diagram({{10, 0}, {0.5, 0}}), diagram({{10.5, 0.25}}), q),
                     two_term(0.5, 0.25, q));
    // essentials split off: (1^q + 2^q)^(1/q) both ways (two solves, two scales)
    Diagram ess;
    ess.points = {pt(2, 0), pt(4, 0, 0, true)};
    ft::WassersteinOptions o;
    o.q = q;
    o.essentials_separately = true;
    EXPECT_DOUBLE_EQ(ft::wasserstein(ess, empty, 0, o).value, two_term(2, 1, q));
    o.essentials_separately = false;
    EXPECT_DOUBLE_EQ(ft::wasserstein(ess, empty, 0, o).value, two_term(2, 1, q));
    // approximate mode: certified bounds around the exact value
    o.rel_error = 0.01;
    const auto a = diagram({{10, 0}, {0.5, 0}, {7, 3}}), b = diagram({{10.5, 0.25}, {6.5, 3.2}});
    const double e = exact(a, b, q);
    const auto r = ft::wasserstein(a, b, 0, o);
    EXPECT_TRUE(std::isfinite(r.value) && r.value > 0) << r.value;
    EXPECT_LE(r.lower, e * (1 + 1e-12));
    EXPECT_GE(r.upper, e * (1 - 1e-12));
    EXPECT_LE(r.upper, r.lower * 1.01 * (1 + 1e-12));
    // q = inf is the bottleneck distance
    if (std::isinf(q)) EXPECT_EQ(e, ft::bottleneck(a, b, 0).value);
  }
}

TEST(Wasserstein, HighDegreesMonotoneTowardsTheBottleneck) {
  // W_q decreases in q towards W_inf (for a fixed matching the q-norm does; the minimum of
  // decreasing functions decreases): finite everywhere, never below the bottleneck.
  std::mt19937_64 rng(31);
  for (int k = 0; k < 6; ++k) {
    const auto a = fstest::random_diagram(rng, 40 + 10 * k, k % 2 ? 1e-3 : 1e3);
    const auto b = fstest::next_frame(rng, a, 0.02, 0.1);
    const double w_inf = exact(a, b, kInf);
    double prev = kInf;
    for (double q : {1.0, 2.0, 3.5, 10.0, 50.0, 300.0, 1100.0, 1e5}) {
      const double w = exact(a, b, q);
      ASSERT_TRUE(std::isfinite(w) && w > 0) << "q=" << q << " W=" << w;
      EXPECT_LE(w, prev * (1 + 1e-12)) << "q=" << q;
      EXPECT_GE(w, w_inf * (1 - 1e-12)) << "q=" << q;
      prev = w;
    }
    EXPECT_LE(prev, w_inf * (1 + 1e-3));  // q = 1e5: (n)^(1/q) - 1 < 1e-4
  }
}

// q = 3.5 .. 1100 against the oracle's scaled problem (oracle_gudhi.py, in units of the
// exact bottleneck distance) solved by POT's ot.emd2 and by scipy's exact assignment.
// POT's network simplex stops short of the optimum on two of these pairs (2e-8 relative at
// q = 50, above ours: ours is the Hungarian value to the last bit), so against POT ours
// must be within 1e-7 and never above it; against the exact assignment within 1e-12.
void high_degree_cases(fstest::OracleBatch& batch) {
  std::mt19937_64 rng(14);
  for (double q : {3.5, 50.0, 300.0, 1100.0}) {
    for (std::size_t n : {1, 5, 20, 80}) {
      auto a = fstest::random_diagram(rng, n);
      batch.add(a, fstest::random_diagram(rng, n + n / 3), 0, q);
      batch.add(a, fstest::next_frame(rng, a, 0.01, 0.05), 0, q);
    }
    batch.add(Diagram{}, fstest::random_diagram(rng, 7), 0, q);
    batch.add(Diagram{}, Diagram{}, 0, q);
    const auto same = fstest::random_diagram(rng, 30);
    batch.add(same, same, 0, q);
    batch.add(fstest::integer_diagram(rng, 150, 6), fstest::integer_diagram(rng, 130, 6), 0, q);
    for (double s : {1e-6, 1e6}) {
      auto a = fstest::random_diagram(rng, 60);
      batch.add(fstest::scaled(a, s), fstest::scaled(fstest::next_frame(rng, a, 0.02, 0.1), s), 0, q);
    }
    batch.add(diagram({{200, 93}}), Diagram{}, 0, q);
    batch.add(diagram({{10, 0}, {0.5, 0}}), diagram({{10.5, 0.25}}), 0, q);
  }
}

TEST(Wasserstein, HighDegreesAgreeWithScaledPotAndExactAssignment) {
  for (const char* solver : {"emd", "lsa"}) {
    SCOPED_TRACE(solver);
    fstest::OracleBatch batch;
    batch.solver = solver;
    high_degree_cases(batch);
    std::vector<double> ref;
    std::string why;
    bool missing = false;
    if (!batch.run(ref, why, &missing)) {
      if (missing) FORCESCAPE_MISSING_ORACLE() << why;
      FAIL() << why;
    }
    const bool pot = std::string(solver) == "emd";
    double worst = 0;
    for (std::size_t i = 0; i < batch.cases.size(); ++i) {
      const auto& c = batch.cases[i];
      const double v = exact(c.a, c.b, c.q, c.dim);
      EXPECT_TRUE(std::isfinite(v)) << "case " << i;
      EXPECT_LE(rel_diff(v, ref[i]), pot ? 1e-7 : 1e-12)
          << "case " << i << " q=" << c.q << " |A|=" << c.a.size() << " |B|=" << c.b.size()
          << " ours=" << v << " oracle=" << ref[i];
      if (pot) EXPECT_LE(v, ref[i] * (1 + 1e-12)) << "case " << i << ": above POT's value";
      worst = std::max(worst, rel_diff(v, ref[i]));
    }
    std::printf("[          ] %zu pairs at q = 3.5..1100 vs scaled %s, worst relative difference %.3g\n",
                batch.cases.size(), pot ? "ot.emd2" : "linear_sum_assignment", worst);
  }
}

TEST(Wasserstein, IdentityBoundScaledAtHighDegrees) {
  // The generator-identity bound in scaled form: 0.5 (matched twins at distance 0.5,
  // 0.5^1100 = 0 unscaled) and the points without a twin to the diagonal.
  Diagram a, b;
  a.points = {pt(10, 0), pt(3, 1)};
  b.points = {pt(10.5, 0.25)};
  a.points[0].birth_cell = b.points[0].birth_cell = 7;
  a.points[0].death_cell = b.points[0].death_cell = 9;
  for (double q : kDegrees) {
    const double id = ft::identity_matching_distance(a, b, 0, q);
    EXPECT_DOUBLE_EQ(id, two_term(1, 0.5, q)) << "q=" << q;
    EXPECT_LE(exact(a, b, q), id * (1 + 1e-12)) << "q=" << q;
  }
}

TEST(Wasserstein, LargeRandomPairHighDegreeWithinBottleneckBounds) {
  // B <= W_q <= (n_A + n_B)^(1/q) B (the bottleneck matching has at most n_A + n_B terms,
  // each <= B). On the benchmark's random 10^4-point pair (bench_distances one exact random
  // 10000 1 50 0) the nearest-neighbour scale gave W_50 = 0.1227 (0.1191 unscaled, before)
  // against B = 0.0208 (bound 0.0254): potentials of 1e70 next to costs of 1e-100. The
  // bottleneck scale above q = 8 bounds the range of costs (now 0.02147).
  std::mt19937_64 rng(1);
  const auto a = fstest::random_diagram(rng, 10000), b = fstest::random_diagram(rng, 10000);
  const double B = exact(a, b, kInf);
  for (double q : {20.0, 50.0}) {
    const double w = exact(a, b, q);
    EXPECT_GE(w, B * (1 - 1e-12)) << "q=" << q;
    EXPECT_LE(w, std::pow(20000.0, 1 / q) * B * (1 + 1e-12)) << "q=" << q << " W=" << w << " B=" << B;
  }
}
