// The approximate mode's certificate (issue 13.4): for rel_error e > 0 every result must
// satisfy lower <= W <= upper <= (1 + e) lower and value = upper, W the true distance.
// Checked against our exact solver and, independently of it, against Hera (its auction
// at the same relative error: both within (1 + e) of W, so each lies within (1 + e) of
// the other), on random diagrams with ties (integer points, exact duplicates), points on
// the diagonal, essential points, empty diagrams, q = 1, 2, 3.5, 20 (exact only) and infinity; and the
// approximate heat map (distance_matrix) at 1 and 3 threads and under shuffled points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "distance_test_util.hpp"
#include "forcescape/topology/distance_series.hpp"
#include "forcescape/topology/wasserstein.hpp"
#include "hera_oracle.hpp"

namespace ft = forcescape::topology;
using fstest::Diagram;
using fstest::pt;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRound = 1e-12;  // rounding of the values themselves

fstest::HeraPoints hera_pts(const Diagram& d) {
  fstest::HeraPoints v;
  for (const auto& p : d.points)
    if (p.dim == 0) v.emplace_back(p.birth, p.death);
  return v;
}

// A few points on the diagonal (they cost nothing), a few essential ones (death = the
// floor 0, flagged) and an exact duplicate of an existing point.
Diagram with_special_points(std::mt19937_64& rng, Diagram d) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 3; ++k) {
    const double x = u(rng);
    d.points.push_back(pt(x, x));
  }
  for (int k = 0; k < 4; ++k) d.points.push_back(pt(u(rng), 0.0, 0, true));
  if (!d.points.empty()) d.points.push_back(d.points.front());
  return d;
}

struct Case {
  std::string name;
  Diagram a, b;
};

std::vector<Case> cases(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Case> v;
  for (std::size_t n : {1, 7, 40, 150}) {
    auto a = fstest::random_diagram(rng, n);
    v.push_back({"random " + std::to_string(n), a, fstest::random_diagram(rng, n + n / 3)});
    v.push_back({"consecutive " + std::to_string(n), a, fstest::next_frame(rng, a, 0.02, 0.05)});
    auto ia = fstest::integer_diagram(rng, n, 8);
    v.push_back({"ties " + std::to_string(n), ia, fstest::integer_diagram(rng, n + 3, 8)});
    v.push_back({"special " + std::to_string(n), with_special_points(rng, a),
                 with_special_points(rng, fstest::next_frame(rng, a, 0.05, 0.1))});
  }
  v.push_back({"empty vs points", Diagram{}, fstest::random_diagram(rng, 30)});
  v.push_back({"points vs empty", fstest::random_diagram(rng, 30), Diagram{}});
  v.push_back({"empty vs empty", Diagram{}, Diagram{}});
  v.push_back({"diagonal only", with_special_points(rng, Diagram{}), Diagram{}});
  auto same = fstest::random_diagram(rng, 60);
  v.push_back({"identical", same, same});
  return v;
}

void expect_certified(const ft::DistanceResult& r, double exact, double eps, const std::string& what) {
  EXPECT_LE(r.lower, exact * (1 + kRound)) << what;
  EXPECT_GE(r.upper, exact * (1 - kRound)) << what;
  EXPECT_LE(r.upper, (1 + eps) * r.lower * (1 + kRound) + 1e-300) << what;
  EXPECT_EQ(r.value, r.upper) << what;
  EXPECT_GE(r.lower, 0.0) << what;
}

}  // namespace

TEST(WassersteinApprox, CertifiedAgainstExactAndHera) {
  const auto all = cases(20261218);
  std::size_t checked = 0;
  for (double q : {1.0, 2.0, 3.5, 20.0, kInf}) {
    for (double eps : {0.01, 0.1}) {
      for (const auto& c : all) {
        const std::string what = c.name + ", q = " + std::to_string(q) + ", e = " + std::to_string(eps);
        ft::WassersteinOptions ox, oa;
        ox.q = oa.q = q;
        oa.rel_error = eps;
        const double exact = ft::wasserstein(c.a, c.b, 0, ox).value;
        const auto r = ft::wasserstein(c.a, c.b, 0, oa);
        expect_certified(r, exact, eps, what);
        // Hera at the same relative error, independent of our exact solver: both values
        // lie in [W, (1 + e) W], so each is within (1 + e) of the other. (Not at q = 20:
        // Hera's auction takes minutes there; our exact solver is checked at high degrees
        // against POT and scipy in test_wasserstein.cpp.)
        ++checked;
        if (q == 20) continue;
        const double h = std::isinf(q)
                             ? fstest::hera_bottleneck_approx(hera_pts(c.a), hera_pts(c.b), eps)
                             : fstest::hera_wasserstein(hera_pts(c.a), hera_pts(c.b), q, eps);
        EXPECT_LE(r.value, (1 + eps) * h * (1 + kRound) + 1e-300) << what << ": Hera " << h;
        EXPECT_LE(h, (1 + eps) * r.value * (1 + kRound) + 1e-300) << what << ": Hera " << h;
        EXPECT_LE(r.lower, h * (1 + kRound) + 1e-300) << what << ": Hera " << h;
      }
    }
  }
  EXPECT_EQ(checked, 5u * 2u * all.size());
}

TEST(WassersteinApprox, EssentialsSeparatelyCertified) {
  std::mt19937_64 rng(31);
  for (double q : {1.0, 2.0, kInf}) {
    for (int rep = 0; rep < 6; ++rep) {
      auto a = with_special_points(rng, fstest::random_diagram(rng, 20 + 30 * rep));
      auto b = with_special_points(rng, fstest::next_frame(rng, a, 0.03, 0.1));
      ft::WassersteinOptions ox, oa;
      ox.q = oa.q = q;
      ox.essentials_separately = oa.essentials_separately = true;
      oa.rel_error = 0.01;
      const double exact = ft::wasserstein(a, b, 0, ox).value;
      expect_certified(ft::wasserstein(a, b, 0, oa), exact, 0.01,
                       "essentials separately, q = " + std::to_string(q) + ", rep " + std::to_string(rep));
    }
  }
}

// The heat map at 1% (rows warm-started, the approximate stop): every pair certified
// against a cold exact solve, the same bytes at 1 and 3 threads and under shuffled points,
// with ties and a change of force scale half-way, q = 1, 2 and 20 (scaled by the
// bottleneck distance).
TEST(WassersteinApprox, HeatMapCertifiedDeterministic) {
  std::mt19937_64 rng(41);
  std::vector<Diagram> frames{with_special_points(rng, fstest::random_diagram(rng, 120))};
  while (frames.size() < 9) frames.push_back(fstest::next_frame(rng, frames.back(), 0.01, 0.05));
  for (std::size_t t = 5; t < frames.size(); ++t)
    for (auto& p : frames[t].points) p.birth *= 1.25, p.death *= 1.25;
  frames[3].points.clear();  // an empty frame in the middle of a row
  auto shuffled = frames;
  for (auto& f : shuffled) std::shuffle(f.points.begin(), f.points.end(), rng);
  for (double q : {1.0, 2.0, 20.0}) {
    ft::WassersteinOptions oa, ox;
    oa.q = ox.q = q;
    oa.rel_error = 0.01;
    const auto m1 = ft::distance_matrix(frames, 0, oa, {}, 1);
    const auto m3 = ft::distance_matrix(frames, 0, oa, {}, 3);
    const auto ms = ft::distance_matrix(shuffled, 0, oa, {}, 2);
    for (std::size_t i = 0; i < m1.n; ++i)
      for (std::size_t j = 0; j < m1.n; ++j) {
        const auto& r = m1.at(i, j);
        for (const auto* other : {&m3.at(i, j), &ms.at(i, j)}) {
          EXPECT_EQ(r.value, other->value) << q << ": " << i << "," << j;
          EXPECT_EQ(r.lower, other->lower) << q << ": " << i << "," << j;
          EXPECT_EQ(r.upper, other->upper) << q << ": " << i << "," << j;
        }
        if (i == j) {
          EXPECT_EQ(r.value, 0.0);
          continue;
        }
        const double exact = ft::wasserstein(frames[i], frames[j], 0, ox).value;
        expect_certified(r, exact, 0.01, "q = " + std::to_string(q) + ", pair " + std::to_string(i) + "," +
                                             std::to_string(j));
      }
  }
}
