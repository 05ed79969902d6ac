// Lag correlation of near-constant and badly scaled series: a clear InputError or a
// finite r in [-1, 1], never a silent NaN; and a large offset must not cost digits
// beyond what the data carry. Both the direct sum and the FFT path are exercised.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "forcescape/correlate/lag_correlation.hpp"
#include "forcescape/io/error.hpp"

using namespace forcescape::correlate;

namespace {

// r for every lag, or nullopt when the library refused with InputError.
std::optional<std::vector<double>> corr(const std::vector<double>& x, const std::vector<double>& y,
                                        CorrelationMethod m, std::ptrdiff_t K = 5) {
  LagCorrelationOptions o;
  o.max_lag = K;
  o.method = m;
  try {
    return lag_correlation(x, y, o).r;
  } catch (const forcescape::io::InputError&) {
    return std::nullopt;
  }
}

void expect_clear(const std::vector<double>& x, const std::vector<double>& y, const char* what) {
  for (auto m : {CorrelationMethod::direct, CorrelationMethod::fft}) {
    auto r = corr(x, y, m);
    if (!r) continue;  // refused: fine
    for (double v : *r) {
      EXPECT_FALSE(std::isnan(v)) << what << ": silent NaN (" << (m == CorrelationMethod::fft ? "fft" : "direct") << ")";
      EXPECT_GE(v, -1.0) << what;
      EXPECT_LE(v, 1.0) << what;
    }
  }
}

std::vector<double> noise(std::size_t n, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<double> v(n);
  for (auto& x : v) x = g(rng);
  return v;
}

}  // namespace

TEST(StressCorrelate, ExactlyConstantIsRefused) {
  std::vector<double> c(200, 3.25), x = noise(200, 1);
  for (auto m : {CorrelationMethod::direct, CorrelationMethod::fft}) {
    EXPECT_FALSE(corr(c, x, m).has_value());
    EXPECT_FALSE(corr(x, c, m).has_value());
  }
}

TEST(StressCorrelate, NearConstantSeries) {
  const std::size_t n = 500;
  auto z = noise(n, 2);
  // Differences in the last bits only.
  std::vector<double> ulp(n), big(n), tiny(n), huge(n), onespike(n, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    ulp[i] = i % 3 == 0 ? std::nextafter(1.0, 2.0) : 1.0;
    big[i] = 1e15 + (z[i] > 0 ? 0.125 : 0.0);
    tiny[i] = 1e-300 * z[i];   // squares underflow
    huge[i] = 1e300 * z[i];    // squares overflow
  }
  onespike[n / 2] = std::nextafter(1.0, 2.0);
  auto y = noise(n, 3);
  expect_clear(ulp, y, "last-bit series");
  expect_clear(big, y, "1e15 + 0.125 steps");
  expect_clear(tiny, y, "1e-300 scale");
  expect_clear(huge, y, "1e300 scale");
  expect_clear(onespike, y, "one ulp spike");
  expect_clear(ulp, ulp, "last-bit series with itself");
}

TEST(StressCorrelate, ScaleInvarianceAtExtremeMagnitudes) {
  // r is scale-free: multiplying a series by 1e-300 or 1e300 must not change it.
  const std::size_t n = 400;
  auto x = noise(n, 4), y = noise(n, 5);
  for (std::size_t i = 3; i < n; ++i) y[i] += 0.8 * x[i - 3];
  auto ref = corr(x, y, CorrelationMethod::direct);
  ASSERT_TRUE(ref.has_value());
  for (double s : {1e-300, 1e-150, 1e150, 1e300}) {
    std::vector<double> xs(x);
    for (auto& v : xs) v *= s;
    for (auto m : {CorrelationMethod::direct, CorrelationMethod::fft}) {
      auto r = corr(xs, y, m);
      ASSERT_TRUE(r.has_value()) << "scale " << s << " refused";
      for (std::size_t k = 0; k < ref->size(); ++k)
        EXPECT_NEAR((*r)[k], (*ref)[k], 1e-12) << "scale " << s << " lag index " << k;
    }
  }
}

TEST(StressCorrelate, LargeOffsetKeepsTheSignal) {
  // x = 1e8 + signal: the mean removal must leave the signal's correlation intact.
  const std::size_t n = 1000;
  auto s = noise(n, 6), y = noise(n, 7);
  for (std::size_t i = 2; i < n; ++i) y[i] += s[i - 2];
  std::vector<double> xo(s);
  for (auto& v : xo) v += 1e8;
  auto ref = corr(s, y, CorrelationMethod::direct);
  for (auto m : {CorrelationMethod::direct, CorrelationMethod::fft}) {
    auto r = corr(xo, y, m);
    ASSERT_TRUE(r.has_value());
    for (std::size_t k = 0; k < ref->size(); ++k) EXPECT_NEAR((*r)[k], (*ref)[k], 1e-7);
  }
}
