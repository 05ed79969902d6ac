// Surrogates keep what they promise (spectrum, values, determinism) and the surrogate
// test separates a real relation from two independent autocorrelated series.
#include "forcescape/correlate/surrogates.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "forcescape/correlate/fft.hpp"
#include "test_util.hpp"

using namespace forcescape::correlate;

TEST(Surrogates, PhaseRandomisedKeepsAmplitudeSpectrumAndMean) {
  for (std::size_t n : {1000u, 1024u, 999u}) {
    const auto y = fc_test::ar1(n, 0.9, n);
    const auto s = phase_randomised_surrogate(y, 42);
    ASSERT_EQ(s.size(), n);
    const auto Y = dft(std::vector<Complex>(y.begin(), y.end()));
    const auto S = dft(std::vector<Complex>(s.begin(), s.end()));
    double scale = 0;
    for (const auto& v : Y) scale = std::max(scale, std::abs(v));
    for (std::size_t k = 0; k < n; ++k) EXPECT_NEAR(std::abs(S[k]), std::abs(Y[k]), 1e-11 * scale) << k;
    EXPECT_NEAR(S[0].real(), Y[0].real(), 1e-11 * scale);
    // ... but it is a different series.
    double diff = 0;
    for (std::size_t i = 0; i < n; ++i) diff = std::max(diff, std::abs(s[i] - y[i]));
    EXPECT_GT(diff, 0.1);
  }
}

TEST(Surrogates, DeterministicForASeed) {
  const auto y = fc_test::ar1(500, 0.9, 1);
  EXPECT_EQ(phase_randomised_surrogate(y, 7), phase_randomised_surrogate(y, 7));
  EXPECT_NE(phase_randomised_surrogate(y, 7), phase_randomised_surrogate(y, 8));
  EXPECT_EQ(block_shuffled_surrogate(y, 25, 3), block_shuffled_surrogate(y, 25, 3));
}

TEST(Surrogates, BlockShuffleIsAPermutationOfBlocks) {
  std::vector<double> y(103);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = static_cast<double>(i);
  const auto s = block_shuffled_surrogate(y, 10, 5);
  auto sorted = s;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, y);
  // Inside a block consecutive values stay consecutive.
  std::size_t jumps = 0;
  for (std::size_t i = 1; i < s.size(); ++i) jumps += s[i] != s[i - 1] + 1;
  EXPECT_LE(jumps, 10u);
  EXPECT_NE(s, y);
}

TEST(Surrogates, RelatedPairIsSignificant) {
  const std::size_t n = 2000;
  const auto x = fc_test::ar1(n, 0.98, 11);
  std::vector<double> related(n);
  fc_test::Normal e(13);
  for (std::size_t t = 5; t < n; ++t) related[t] = x[t - 5] + 2.0 * e();
  LagCorrelationOptions lags;
  lags.max_lag = 50;
  for (auto kind : {SurrogateKind::phase, SurrogateKind::block}) {
    SurrogateOptions o;
    o.kind = kind;
    o.count = 99;
    o.block = 100;
    const auto rel = surrogate_test(x, related, lags, o);
    EXPECT_DOUBLE_EQ(rel.p_value, 0.01);
    EXPECT_GT(rel.observed, rel.band);
  }
}

// Calibration: over many independent pairs with long memory, the white-noise band
// (even Bonferroni-corrected over lags) calls most of them related; the surrogate test
// rejects at about its nominal 5 % rate.
TEST(Surrogates, CalibratedOnIndependentAutocorrelatedPairs) {
  const std::size_t n = 1000, pairs = 40;
  LagCorrelationOptions lags;
  lags.max_lag = 20;
  std::size_t band_rejects = 0, phase_rejects = 0, block_rejects = 0;
  for (std::size_t i = 0; i < pairs; ++i) {
    const auto x = fc_test::ar1(n, 0.97, 1000 + 2 * i), z = fc_test::ar1(n, 0.97, 1001 + 2 * i);
    const auto c = lag_correlation(x, z, lags);
    band_rejects += std::abs(correlation_peak(c).r) > white_noise_band_all_lags(n, 20);
    SurrogateOptions o;
    o.count = 99;
    o.seed = 7 * i + 1;
    phase_rejects += surrogate_test(x, z, lags, o).p_value <= 0.05;
    o.kind = SurrogateKind::block;
    o.block = 100;
    block_rejects += surrogate_test(x, z, lags, o).p_value <= 0.05;
  }
  RecordProperty("white_noise_band_rejects", std::to_string(band_rejects));
  RecordProperty("phase_rejects", std::to_string(phase_rejects));
  RecordProperty("block_rejects", std::to_string(block_rejects));
  EXPECT_GE(band_rejects, pairs / 2);
  EXPECT_LE(phase_rejects, 6u);  // nominal 2 of 40; 6 or more has probability ~1 %
  EXPECT_LE(block_rejects, 6u);
}
