// wasserstein_matching (issue 17): the optimal matching behind W_q. Every point is in
// exactly one pair, each pair's cost is d_inf^q (or (lifespan/2)^q), the costs sum to
// W_q^q (1e-12 relative), the distance is wasserstein()'s to the bit, ties are broken
// by index, and the refusals. The oracle comparison (POT's ot.emd plan, scipy's
// linear_sum_assignment) is in test_cli_matching.py.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "distance_test_util.hpp"
#include "forcescape/topology/wasserstein.hpp"

namespace ft = forcescape::topology;
using fstest::Diagram;
using fstest::pt;

namespace {

double linf(const ft::PersistencePoint& a, const ft::PersistencePoint& b) {
  return std::max(std::fabs(a.birth - b.birth), std::fabs(a.death - b.death));
}

// The checks every matching must pass; returns the pairs.
std::vector<ft::MatchedPair> check_matching(const Diagram& a, const Diagram& b, int dim,
                                            const ft::WassersteinOptions& opt) {
  const auto m = ft::wasserstein_matching(a, b, dim, opt);
  const auto w = ft::wasserstein(a, b, dim, opt);
  EXPECT_EQ(m.distance.value, w.value);  // same solve, same bits
  const auto pa = a.of_dim(dim).size(), pb = b.of_dim(dim).size();
  std::vector<ft::PersistencePoint> va, vb;
  for (const auto& p : a.points)
    if (p.dim == dim) va.push_back(p);
  for (const auto& p : b.points)
    if (p.dim == dim) vb.push_back(p);
  std::vector<int> seen_a(pa, 0), seen_b(pb, 0);
  double sum = 0;
  for (const auto& pr : m.pairs) {
    EXPECT_TRUE(pr.a >= 0 || pr.b >= 0);
    double d = 0;
    if (pr.a >= 0) {
      EXPECT_LT(pr.a, static_cast<std::int64_t>(pa));
      ++seen_a[pr.a];
    }
    if (pr.b >= 0) {
      EXPECT_LT(pr.b, static_cast<std::int64_t>(pb));
      ++seen_b[pr.b];
    }
    if (pr.a >= 0 && pr.b >= 0) {
      d = linf(va[pr.a], vb[pr.b]);
      if (opt.essentials_separately) {
        EXPECT_EQ(va[pr.a].essential, vb[pr.b].essential);
      }
    } else if (pr.a >= 0) {
      d = 0.5 * va[pr.a].lifespan();
    } else {
      d = 0.5 * vb[pr.b].lifespan();
    }
    const double c = d > 0 ? std::pow(d, opt.q) : 0;
    EXPECT_NEAR(pr.cost, c, 1e-13 * c) << pr.a << "," << pr.b;
    sum += pr.cost;
  }
  for (auto s : seen_a) EXPECT_EQ(s, 1);
  for (auto s : seen_b) EXPECT_EQ(s, 1);
  EXPECT_EQ(sum, m.total_cost);
  const double wq = std::pow(w.value, opt.q);
  EXPECT_LE(std::fabs(sum - wq), 1e-12 * wq) << "sum " << sum << " W^q " << wq;
  // sorted by a, diagonal-to-b last
  for (std::size_t i = 1; i < m.pairs.size(); ++i) {
    const auto& l = m.pairs[i - 1];
    const auto& r = m.pairs[i];
    if (l.a >= 0 && r.a >= 0) {
      EXPECT_LT(l.a, r.a);
    }
    if (l.a < 0) {
      EXPECT_TRUE(r.a < 0 && l.b < r.b);
    }
  }
  return m.pairs;
}

ft::WassersteinOptions q_opt(double q, bool sep = false) {
  ft::WassersteinOptions o;
  o.q = q;
  o.essentials_separately = sep;
  return o;
}

}  // namespace

TEST(Matching, RandomPairsSumToWq) {
  std::mt19937_64 rng(17);
  for (double q : {1.0, 2.0, 3.0, 3.5, 12.0}) {
    for (int rep = 0; rep < 6; ++rep) {
      const auto a = fstest::random_diagram(rng, 50 + 40 * rep);
      const auto b = rep % 2 ? fstest::next_frame(rng, a, 0.01, 0.1)
                             : fstest::random_diagram(rng, 30 + 50 * rep);
      SCOPED_TRACE("q " + std::to_string(q) + " rep " + std::to_string(rep));
      check_matching(a, b, 0, q_opt(q));
    }
  }
}

TEST(Matching, LargeRandomPair) {
  std::mt19937_64 rng(5);
  const auto a = fstest::random_diagram(rng, 3000);
  const auto b = fstest::next_frame(rng, a, 0.002, 0.05);
  check_matching(a, b, 0, q_opt(2));
}

TEST(Matching, DuplicatesExpandedByIndex) {
  std::mt19937_64 rng(3);
  for (int rep = 0; rep < 5; ++rep) {
    const auto a = fstest::integer_diagram(rng, 400, 8);
    const auto b = fstest::integer_diagram(rng, 300, 8);
    const auto p1 = check_matching(a, b, 0, q_opt(2));
    const auto p2 = check_matching(a, b, 0, q_opt(2));
    ASSERT_EQ(p1.size(), p2.size());
    for (std::size_t i = 0; i < p1.size(); ++i) {
      EXPECT_EQ(p1[i].a, p2[i].a);
      EXPECT_EQ(p1[i].b, p2[i].b);
    }
    // copies of one point take their partners in ascending index: among the copies of a
    // point of A matched to copies of one point of B, the order is preserved.
    for (std::size_t i = 1; i < p1.size(); ++i) {
      const auto &l = p1[i - 1], &r = p1[i];
      if (l.a >= 0 && r.a >= 0 && l.b >= 0 && r.b >= 0 && a.points[l.a] == a.points[r.a] &&
          b.points[l.b] == b.points[r.b]) {
        EXPECT_LT(l.b, r.b);
      }
    }
  }
}

TEST(Matching, ShuffledInputSameTotal) {
  std::mt19937_64 rng(9);
  auto a = fstest::integer_diagram(rng, 300, 12);
  auto b = fstest::random_diagram(rng, 200, 12.0);
  const auto m1 = ft::wasserstein_matching(a, b, 0, q_opt(2));
  std::shuffle(a.points.begin(), a.points.end(), rng);
  std::shuffle(b.points.begin(), b.points.end(), rng);
  const auto m2 = ft::wasserstein_matching(a, b, 0, q_opt(2));
  EXPECT_EQ(m1.distance.value, m2.distance.value);
  EXPECT_LE(std::fabs(m1.total_cost - m2.total_cost), 1e-12 * m1.total_cost);
  check_matching(a, b, 0, q_opt(2));
}

TEST(Matching, EqualDiagramsIdentity) {
  std::mt19937_64 rng(4);
  const auto a = fstest::integer_diagram(rng, 200, 6);
  auto b = a;
  std::reverse(b.points.begin(), b.points.end());
  for (double q : {2.0, 20.0}) {
    const auto m = ft::wasserstein_matching(a, b, 0, q_opt(q));
    EXPECT_EQ(m.distance.value, 0);
    EXPECT_EQ(m.total_cost, 0);
    ASSERT_EQ(m.pairs.size(), a.points.size());
    for (const auto& pr : m.pairs) {
      ASSERT_GE(pr.a, 0);
      ASSERT_GE(pr.b, 0);
      EXPECT_EQ(a.points[pr.a], b.points[pr.b]);
    }
  }
}

TEST(Matching, EmptyOneSidedZeroLifespanOtherDims) {
  Diagram e, a;
  EXPECT_TRUE(ft::wasserstein_matching(e, e, 0).pairs.empty());
  a.points = {pt(5, 1), pt(3, 3), pt(4, 0, 1), pt(2, 1)};
  auto m = ft::wasserstein_matching(a, e, 0);
  ASSERT_EQ(m.pairs.size(), 3u);  // dim-0 points: (5,1), (3,3), (2,1)
  EXPECT_EQ(m.pairs[0].a, 0);
  EXPECT_EQ(m.pairs[0].b, -1);
  EXPECT_EQ(m.pairs[0].cost, 4.0);
  EXPECT_EQ(m.pairs[1].a, 1);  // zero lifespan: to the diagonal at no cost
  EXPECT_EQ(m.pairs[1].cost, 0.0);
  EXPECT_EQ(m.pairs[2].a, 2);
  EXPECT_EQ(m.pairs[2].cost, 0.25);
  EXPECT_DOUBLE_EQ(m.total_cost, 4.25);
  check_matching(e, a, 0, q_opt(2));
  check_matching(a, e, 1, q_opt(2));
  // hand-computed: (5,1) vs (5,1.5): matched at 0.5^2; (2,1) vs nothing: 0.25
  Diagram b;
  b.points = {pt(5, 1.5)};
  m = ft::wasserstein_matching(a, b, 0);
  EXPECT_DOUBLE_EQ(m.total_cost, 0.25 + 0.25);
  EXPECT_EQ(m.pairs[0].a, 0);
  EXPECT_EQ(m.pairs[0].b, 0);
}

TEST(Matching, EssentialsSeparately) {
  std::mt19937_64 rng(11);
  for (int rep = 0; rep < 4; ++rep) {
    auto a = fstest::random_diagram(rng, 80);
    auto b = fstest::random_diagram(rng, 60);
    for (int k = 0; k < 3 + rep; ++k) a.points.push_back(pt(1.0 + 0.1 * k, 0, 0, true));
    for (int k = 0; k < 2; ++k) b.points.push_back(pt(1.05 + 0.2 * k, 0, 0, true));
    check_matching(a, b, 0, q_opt(2, true));
    check_matching(a, b, 0, q_opt(2, false));
  }
}

TEST(Matching, ExtremeMagnitudes) {
  std::mt19937_64 rng(2);
  for (double s : {1e-100, 1e100}) {
    const auto a = fstest::scaled(fstest::random_diagram(rng, 100), s);
    const auto b = fstest::scaled(fstest::random_diagram(rng, 90), s);
    check_matching(a, b, 0, q_opt(2));
  }
}

TEST(Matching, Refusals) {
  std::mt19937_64 rng(1);
  const auto a = fstest::random_diagram(rng, 10);
  ft::WassersteinOptions o;
  o.rel_error = 0.01;
  EXPECT_THROW(ft::wasserstein_matching(a, a, 0, o), std::invalid_argument);
  o.rel_error = 0;
  o.q = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ft::wasserstein_matching(a, a, 0, o), std::invalid_argument);
  o.q = 0.5;
  EXPECT_THROW(ft::wasserstein_matching(a, a, 0, o), std::invalid_argument);
  Diagram bad;
  bad.points = {pt(1, 2)};
  EXPECT_THROW(ft::wasserstein_matching(bad, a, 0), std::invalid_argument);
  try {
    o = {};
    o.rel_error = 0.1;
    ft::wasserstein_matching(a, a, 0, o);
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}
