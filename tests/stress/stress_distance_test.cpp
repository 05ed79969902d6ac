// Wasserstein / bottleneck distances of nearly identical diagrams: points nudged by one
// ulp, duplicated points, magnitudes from 1e-300 to 1e300. Results must be finite,
// non-negative, never NaN, 0 for identical inputs, and below the cost of the obvious
// matching (each point to its twin).
#include <gtest/gtest.h>

#include "forcescape/topology/wasserstein.hpp"
#include "stress_util.hpp"

using namespace forcescape::topology;

namespace {

Diagram random_diagram(std::size_t n, double scale, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Diagram d;
  for (std::size_t i = 0; i < n; ++i) {
    PersistencePoint p;
    p.dim = 1;
    p.death = scale * u(rng);
    p.birth = p.death + scale * (0.01 + u(rng));
    d.points.push_back(p);
    if (i % 7 == 0) d.points.push_back(p);  // multiplicities
  }
  return d;
}

// Every coordinate moved by one ulp up or down, keeping birth > death.
Diagram nudged(const Diagram& d, std::uint32_t seed) {
  std::mt19937 rng(seed);
  Diagram e = d;
  for (auto& p : e.points) {
    const double inf = std::numeric_limits<double>::infinity();
    p.birth = std::nextafter(p.birth, (rng() & 1) ? inf : -inf);
    p.death = std::nextafter(p.death, (rng() & 1) ? inf : -inf);
    if (p.death < 0) p.death = 0;
  }
  return e;
}

// Cost of matching point i of a with point i of b (q = 2), in long double: an upper bound.
long double twin_cost(const Diagram& a, const Diagram& b) {
  long double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    long double db = std::fabs(static_cast<long double>(a.points[i].birth) - b.points[i].birth);
    long double dd = std::fabs(static_cast<long double>(a.points[i].death) - b.points[i].death);
    long double m = std::max(db, dd);
    s += m * m;
  }
  return std::sqrt(s);
}

}  // namespace

TEST(StressDistance, NearlyIdenticalDiagrams) {
  for (double scale : {1.0, 255.0, 1e-3, 1e6}) {
    for (std::uint32_t seed = 1; seed <= 4; ++seed) {
      Diagram a = random_diagram(300, scale, seed), b = nudged(a, seed + 100);
      const double self = wasserstein(a, a, 1).value;
      EXPECT_EQ(self, 0.0);
      EXPECT_EQ(bottleneck(a, a, 1).value, 0.0);
      DistanceResult r = wasserstein(a, b, 1);
      ASSERT_FALSE(std::isnan(r.value));
      EXPECT_GE(r.value, 0.0);
      EXPECT_EQ(r.lower, r.value);
      EXPECT_EQ(r.upper, r.value);
      const long double bound = twin_cost(a, b);
      EXPECT_LE(static_cast<long double>(r.value), bound * (1 + 1e-9L)) << "scale " << scale;
      DistanceResult rb = wasserstein(b, a, 1);
      EXPECT_NEAR(rb.value, r.value, 1e-12 * static_cast<double>(bound) + 1e-300);
      const double bn = bottleneck(a, b, 1).value;
      EXPECT_GE(bn, 0.0);
      EXPECT_LE(bn, 2 * std::numeric_limits<double>::epsilon() * 2 * scale + 1e-300);
      WassersteinOptions approx;
      approx.rel_error = 0.01;
      DistanceResult ra = wasserstein(a, b, 1, approx);
      ASSERT_FALSE(std::isnan(ra.value) || std::isnan(ra.lower) || std::isnan(ra.upper));
      EXPECT_GE(ra.lower, 0.0);
      EXPECT_LE(ra.lower, ra.upper);
      EXPECT_LE(ra.lower, r.value * (1 + 1e-12));
      EXPECT_GE(ra.upper, r.value * (1 - 1e-12));
      EXPECT_LE(ra.upper, (1 + 0.01) * ra.lower * (1 + 1e-12));
    }
  }
}

TEST(StressDistance, ExtremeMagnitudesStayFinite) {
  // Diagrams at 1e-300 and 1e300: squared costs under- and overflow a naive double sum.
  for (double scale : {1e-300, 1e-200, 1e200, 1e300}) {
    Diagram a = random_diagram(50, scale, 3), b = nudged(a, 4);
    Diagram shifted = a;
    for (auto& p : shifted.points) p.birth += 0.25 * (p.birth - p.death);
    for (const Diagram* other : {&b, &shifted}) {
      DistanceResult r = wasserstein(a, *other, 1);
      EXPECT_TRUE(std::isfinite(r.value)) << "scale " << scale << ": W2 = " << r.value;
      EXPECT_GE(r.value, 0.0);
      const long double bound = twin_cost(a, *other);
      EXPECT_LE(static_cast<long double>(r.value), bound * (1 + 1e-9L) + 1e-320L) << "scale " << scale;
      if (other == &shifted) {  // a real difference: W2 must not underflow to 0 either
        EXPECT_GT(r.value, 0.0) << "scale " << scale;
        EXPECT_GE(static_cast<long double>(r.value), bound * 1e-3L) << "scale " << scale;
      }
      if (!stress::finishes_within(10, [&] { (void)bottleneck(a, *other, 1); })) {
        ADD_FAILURE() << "bottleneck distance does not finish (10 s) at scale " << scale;
        continue;
      }
      const double bn = bottleneck(a, *other, 1).value;
      EXPECT_TRUE(std::isfinite(bn));
      EXPECT_GE(bn, 0.0);
    }
  }
}

TEST(StressDistance, PointOrderDoesNotChangeTheBits) {
  Diagram a = random_diagram(400, 10.0, 9), b = nudged(random_diagram(380, 10.0, 10), 11);
  const double w = wasserstein(a, b, 1).value;
  std::mt19937 rng(12);
  for (int k = 0; k < 3; ++k) {
    Diagram pa = a, pb = b;
    std::shuffle(pa.points.begin(), pa.points.end(), rng);
    std::shuffle(pb.points.begin(), pb.points.end(), rng);
    EXPECT_EQ(wasserstein(pa, pb, 1).value, w);
    pa.canonicalize();
    Diagram ca = a;
    ca.canonicalize();
    EXPECT_EQ(stress::csv(pa), stress::csv(ca));
  }
}
