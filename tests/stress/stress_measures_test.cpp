// Total persistence of a 10^7-point diagram against an exact integer sum. Lifespans are
// integer multiples of 2^-30 (births and deaths too), so every lifespan is exact in
// double and the exact TP is an integer sum; a few huge lifespans among millions of
// small ones make a plain left-to-right double sum lose hundreds of ulps, which the
// compensated sum must not.
#include <gtest/gtest.h>

#include <chrono>

#include "forcescape/topology/measures.hpp"
#include "stress_util.hpp"

using namespace forcescape::topology;

namespace {
__extension__ typedef unsigned __int128 u128;
}

TEST(StressMeasures, TenMillionPointsTotalPersistenceIsCorrectlyRounded) {
  constexpr std::size_t n = 10'000'000;
  Diagram d;
  d.points.resize(n);
  std::mt19937_64 rng(2021);
  std::uniform_int_distribution<std::uint64_t> small(1, 1u << 20), huge(1ull << 40, 1ull << 50),
      death(0, 1ull << 51);
  std::uniform_int_distribution<int> pick(0, 99);
  u128 exact[2] = {0, 0};
  double naive[2] = {0, 0};
  std::size_t count[2] = {0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t k = pick(rng) == 0 ? huge(rng) : small(rng);
    const std::uint64_t m = death(rng);
    auto& p = d.points[i];
    p.dim = i % 10 == 0 ? 0 : 1;
    p.death = std::ldexp(static_cast<double>(m), -30);
    p.birth = std::ldexp(static_cast<double>(m + k), -30);
    ASSERT_EQ(p.birth - p.death, std::ldexp(static_cast<double>(k), -30));
    exact[p.dim] += k;
    naive[p.dim] += p.birth - p.death;
    ++count[p.dim];
  }
  for (int dim = 0; dim < 2; ++dim) {
    const double want = std::ldexp(static_cast<double>(exact[dim]), -30);  // correctly rounded
    const auto t0 = std::chrono::steady_clock::now();
    const double tp = total_persistence(d, dim);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LE(stress::ulps(tp, want), 1.0) << "dim " << dim << ": " << tp << " vs exact " << want;
    // The input is hard: a plain sum is many ulps off (else this test proves nothing).
    EXPECT_GT(stress::ulps(naive[dim], want), 8.0) << "naive sum unexpectedly accurate";
    EXPECT_LT(secs, 5.0);
    EXPECT_EQ(generator_count(d, dim), count[dim]);
    const double mean = mean_lifespan(d, dim);
    EXPECT_LE(stress::ulps(mean, want / static_cast<double>(count[dim])), 2.0);
    const double edges[] = {0.0};
    BandStats b = by_birth_band(d, dim, edges);
    ASSERT_EQ(b.tp.size(), 1u);
    EXPECT_LE(stress::ulps(b.tp[0], want), 1.0);
    EXPECT_EQ(b.count[0], count[dim]);
  }
}

TEST(StressMeasures, CompensatedSumCancellationAndRange) {
  // Big terms that cancel leave the small ones (Neumaier's classic case; a plain sum
  // gives 0). Within its guarantee: error <= 2u|S| + O(n u^2) sum|x_i|.
  for (double big : {1e16, 1e100, 1e300}) {
    CompensatedSum s;
    for (double x : {1.0, big, 1.0, -big}) s.add(x);
    EXPECT_EQ(s.value(), 2.0) << big;
  }
  // Subnormals only: exact.
  CompensatedSum t;
  const double dm = std::numeric_limits<double>::denorm_min();
  for (int i = 0; i < 1000; ++i) t.add(dm);
  EXPECT_EQ(t.value(), 1000 * dm);
  // Long-double reference on random mixed-sign terms of wildly varying magnitude.
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> e(-40, 40);
  std::uniform_real_distribution<double> m(-1, 1);
  CompensatedSum u;
  std::vector<long double> terms;
  for (int i = 0; i < 100000; ++i) {
    const double x = std::ldexp(m(rng), e(rng));
    u.add(x);
    terms.push_back(x);
  }
  // Exact reference: long double sums of the terms sorted by magnitude, twice compensated.
  std::sort(terms.begin(), terms.end(), [](long double a, long double b) { return std::fabs(a) < std::fabs(b); });
  long double ref = 0, c = 0;
  for (auto x : terms) {
    long double y = x - c, t2 = ref + y;
    c = (t2 - ref) - y;
    ref = t2;
  }
  EXPECT_LE(std::fabs(static_cast<long double>(u.value()) - ref), std::fabs(ref) * 1e-15L);
}
