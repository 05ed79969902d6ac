// Lag correlation: the convention (sign of the lag), direct vs FFT, errors, NaN gaps.
#include "forcescape/correlate/lag_correlation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "forcescape/io/error.hpp"
#include "test_util.hpp"

using namespace forcescape::correlate;
using forcescape::io::InputError;

namespace {

// The definition, written out with no shortcut (docs/correlate.md; the thesis' Eq. 3.1-3.2).
double reference_r(const std::vector<double>& x, const std::vector<double>& y, std::ptrdiff_t k) {
  const auto n = static_cast<std::ptrdiff_t>(x.size());
  long double mx = 0, my = 0;
  for (std::ptrdiff_t t = 0; t < n; ++t) {
    mx += x[t];
    my += y[t];
  }
  mx /= n;
  my /= n;
  long double c = 0, cx = 0, cy = 0;
  for (std::ptrdiff_t t = 0; t < n; ++t) {
    cx += (x[t] - mx) * (x[t] - mx);
    cy += (y[t] - my) * (y[t] - my);
    if (t - k >= 0 && t - k < n) c += (x[t] - mx) * (y[t - k] - my);
  }
  return static_cast<double>((c / n) / std::sqrt((cx / n) * (cy / n)));
}

LagCorrelation run(const std::vector<double>& x, const std::vector<double>& y, std::ptrdiff_t K,
                   CorrelationMethod m, NanPolicy nan = NanPolicy::refuse) {
  LagCorrelationOptions o;
  o.max_lag = K;
  o.method = m;
  o.nan = nan;
  return lag_correlation(x, y, o);
}

}  // namespace

// Golden values printed by R 4.2: ccf(c(1,3,2,5,4), c(2,1,4,3,6), lag.max = 2, plot = FALSE)
TEST(LagCorrelation, SmallExampleEqualsRsCcf) {
  const std::vector<double> x{1, 3, 2, 5, 4}, y{2, 1, 4, 3, 6};
  const double r[] = {-0.36167777207178597, 0.83843483525732210, 0.32879797461071458,
                      0.29591817714964308, -0.19727878476642877};
  for (auto m : {CorrelationMethod::direct, CorrelationMethod::fft}) {
    const auto c = run(x, y, 2, m);
    ASSERT_EQ(c.r.size(), 5u);
    for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR(c.r[i], r[i], 1e-15) << "lag " << c.lag(i);
  }
}

TEST(LagCorrelation, MatchesDefinitionAtEveryLag) {
  const auto x = fc_test::ar1(300, 0.7, 1), y = fc_test::ar1(300, 0.4, 2, -1.0);
  const auto c = run(x, y, 299, CorrelationMethod::direct);
  for (std::ptrdiff_t k = -299; k <= 299; ++k) EXPECT_NEAR(c.at(k), reference_r(x, y, k), 1e-13) << k;
}

TEST(LagCorrelation, DirectAndFftAgreeTo1e12) {
  for (std::size_t n : {2u, 3u, 17u, 1000u, 4096u, 50001u}) {
    const auto x = fc_test::ar1(n, 0.9, 10 + n), y = fc_test::ar1(n, 0.5, 20 + n, 100.0);
    for (std::ptrdiff_t K : {std::ptrdiff_t{0}, std::ptrdiff_t{1}, std::ptrdiff_t{50},
                             static_cast<std::ptrdiff_t>(n) - 1}) {
      if (n > 5000 && K > 500) continue;  // keep the direct sum quick
      const auto d = run(x, y, K, CorrelationMethod::direct);
      const auto f = run(x, y, K, CorrelationMethod::fft);
      ASSERT_EQ(d.r.size(), f.r.size());
      double err = 0;
      for (std::size_t i = 0; i < d.r.size(); ++i) err = std::max(err, std::abs(d.r[i] - f.r[i]));
      EXPECT_LT(err, 1e-12) << "n = " << n << ", K = " << K;
    }
  }
}

// y_t = x_{t-d}: x leads y, so r(k) = cor(x_t, y_{t-k}) peaks at k = -d; and the other
// way round at +d ("positive k: y leads x").
TEST(LagCorrelation, PlantedDelayFoundWithTheRightSign) {
  const std::size_t n = 5000;
  const std::ptrdiff_t d = 37;
  const auto base = fc_test::ar1(n + 100, 0.8, 5);
  fc_test::Normal noise(6);
  std::vector<double> lead(n), lag(n);
  for (std::size_t t = 0; t < n; ++t) {
    lead[t] = base[t + 100];
    lag[t] = base[t + 100 - static_cast<std::size_t>(d)] + 0.3 * noise();
  }
  for (auto m : {CorrelationMethod::direct, CorrelationMethod::fft}) {
    const auto xy = run(lead, lag, 100, m);
    EXPECT_EQ(correlation_peak(xy).lag, -d);
    EXPECT_GT(correlation_peak(xy).r, 0.9);
    const auto yx = run(lag, lead, 100, m);
    EXPECT_EQ(correlation_peak(yx).lag, d);
  }
}

TEST(LagCorrelation, ConstantSeriesIsACleanError) {
  const std::vector<double> x(50, 2.5);
  const auto y = fc_test::ar1(50, 0.3, 3);
  try {
    run(x, y, 5, CorrelationMethod::direct);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("correlation undefined"), std::string::npos) << e.what();
  }
  EXPECT_THROW(run(y, x, 5, CorrelationMethod::fft), InputError);
}

TEST(LagCorrelation, UnequalLengthsAndBadLagsAreErrors) {
  const auto x = fc_test::ar1(50, 0.3, 3), y = fc_test::ar1(49, 0.3, 4);
  EXPECT_THROW(run(x, y, 5, CorrelationMethod::direct), InputError);
  EXPECT_THROW(run(x, x, -1, CorrelationMethod::direct), InputError);
  EXPECT_THROW(run({1.0}, {2.0}, 0, CorrelationMethod::direct), InputError);
}

TEST(LagCorrelation, MaxLagIsClampedToNMinusOne) {
  const auto x = fc_test::ar1(10, 0.3, 3), y = fc_test::ar1(10, 0.3, 4);
  const auto c = run(x, y, 100, CorrelationMethod::automatic);
  EXPECT_EQ(c.max_lag, 9);
  EXPECT_EQ(c.r.size(), 19u);
}

TEST(LagCorrelation, NanRefusedUnlessSkipped) {
  auto x = fc_test::ar1(200, 0.5, 7), y = fc_test::ar1(200, 0.5, 8);
  x[10] = std::nan("");
  y[150] = std::nan("");
  EXPECT_THROW(run(x, y, 5, CorrelationMethod::direct), InputError);
  const auto d = run(x, y, 20, CorrelationMethod::direct, NanPolicy::skip);
  const auto f = run(x, y, 20, CorrelationMethod::fft, NanPolicy::skip);
  for (std::size_t i = 0; i < d.r.size(); ++i) {
    ASSERT_TRUE(std::isfinite(d.r[i]));
    EXPECT_NEAR(d.r[i], f.r[i], 1e-12);
  }
}

TEST(LagCorrelation, AutoCorrelationIsOneAtLagZeroAndSymmetric) {
  const auto x = fc_test::ar1(999, 0.95, 9);
  const auto c = run(x, x, 30, CorrelationMethod::automatic);
  EXPECT_NEAR(c.at(0), 1.0, 1e-15);
  for (std::ptrdiff_t k = 1; k <= 30; ++k) EXPECT_NEAR(c.at(k), c.at(-k), 1e-15);
}

TEST(LagCorrelation, WhiteNoiseBandIsRsPlotBand) {
  // qnorm(0.975) / sqrt(100) in R: 0.19599639845400535
  EXPECT_NEAR(white_noise_band(100), 0.19599639845400535, 1e-15);
  // qnorm(1 - 0.05 / (2 * 21)) / sqrt(100) in R: 0.30380743049242109 (Bonferroni, K = 10)
  EXPECT_NEAR(white_noise_band_all_lags(100, 10), 0.30380743049242109, 1e-14);
}

TEST(LagCorrelation, AutomaticPicksDirectForFewLagsAndFftForMany) {
  EXPECT_EQ(choose_method(1000, 10), CorrelationMethod::direct);
  EXPECT_EQ(choose_method(300000, 5000), CorrelationMethod::fft);
}
