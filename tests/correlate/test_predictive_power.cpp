// ROC AUC: brute-force Mann-Whitney and DeLong on random data with ties, extreme
// cases, and slip prediction from a measure with a planted precursor.
#include "forcescape/correlate/predictive_power.hpp"

#include <gtest/gtest.h>

#include "forcescape/io/error.hpp"
#include "test_util.hpp"

using namespace forcescape::correlate;

TEST(RocAuc, EqualsBruteForceWithTiesAndDeLongVariance) {
  fc_test::Normal z(21);
  std::vector<double> s;
  std::vector<std::uint8_t> y;
  for (int i = 0; i < 400; ++i) {
    const bool pos = z.uniform() < 0.3;
    y.push_back(pos);
    s.push_back(std::round(4 * (z() + (pos ? 0.8 : 0.0))) / 4);  // coarse: many ties
  }
  std::vector<double> P, N;
  for (std::size_t i = 0; i < s.size(); ++i) (y[i] ? P : N).push_back(s[i]);
  auto psi = [](double a, double b) { return a > b ? 1.0 : (a == b ? 0.5 : 0.0); };
  double auc = 0;
  std::vector<double> v10(P.size(), 0), v01(N.size(), 0);
  for (std::size_t i = 0; i < P.size(); ++i)
    for (std::size_t j = 0; j < N.size(); ++j) {
      const double p = psi(P[i], N[j]);
      auc += p;
      v10[i] += p / static_cast<double>(N.size());
      v01[j] += p / static_cast<double>(P.size());
    }
  auc /= static_cast<double>(P.size() * N.size());
  auto var = [](const std::vector<double>& v) {
    double m = 0, q = 0;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    for (double x : v) q += (x - m) * (x - m);
    return q / static_cast<double>(v.size() - 1);
  };
  const double se = std::sqrt(var(v10) / static_cast<double>(P.size()) + var(v01) / static_cast<double>(N.size()));
  const auto r = roc_auc(s, y);
  EXPECT_NEAR(r.auc, auc, 1e-14);
  EXPECT_NEAR(r.std_error, se, 1e-14);
  EXPECT_NEAR(r.ci_low, auc - 1.959963984540054 * se, 1e-12);
  EXPECT_GT(r.auc, 0.6);
  EXPECT_EQ(r.positives, P.size());
}

TEST(RocAuc, PerfectReversedAndUndefined) {
  const std::vector<double> s{1, 2, 3, 4, 5, 6};
  const std::vector<std::uint8_t> up{0, 0, 0, 1, 1, 1}, down{1, 1, 1, 0, 0, 0}, none(6, 0);
  EXPECT_DOUBLE_EQ(roc_auc(s, up).auc, 1.0);
  EXPECT_DOUBLE_EQ(roc_auc(s, down).auc, 0.0);
  EXPECT_THROW(roc_auc(s, none), forcescape::io::InputError);
}

TEST(SlipPrediction, PlantedPrecursorPredictsAndNoiseDoesNot) {
  const std::size_t n = 30000;
  std::vector<EventSpan> ev;
  for (std::size_t s = 1000; s + 500 < n; s += 1000 + (s * 7919) % 400) ev.push_back({s, s + 60});
  fc_test::Normal z(5);
  std::vector<double> precursor(n), noise(n);
  for (std::size_t t = 0; t < n; ++t) {
    precursor[t] = z();
    noise[t] = z();
  }
  for (const auto& e : ev)
    for (std::size_t k = 1; k <= 50; ++k) precursor[e.start - k] += 2.0;  // rises 50 samples ahead
  PredictionOptions o;
  o.horizon = 50;
  o.bootstrap = 200;
  const auto p = slip_predictive_power(precursor, ev, o);
  EXPECT_GT(p.roc.auc, 0.85);
  EXPECT_LT(p.roc.ci_low, p.roc.auc);
  EXPECT_GT(p.roc.ci_low, 0.8);
  EXPECT_LT(p.boot_low, p.roc.auc);
  EXPECT_GT(p.boot_high, p.roc.auc);
  const auto q = slip_predictive_power(noise, ev, o);
  EXPECT_NEAR(q.roc.auc, 0.5, 0.05);
  EXPECT_LT(q.boot_low, 0.5);
  EXPECT_GT(q.boot_high, 0.5);
  // Positives: the 50 samples before each start; samples inside slips are not scored.
  EXPECT_EQ(p.roc.positives, 50 * ev.size());
  EXPECT_EQ(p.samples, n - 50 - 60 * ev.size());
  // Same seed, same interval.
  const auto p2 = slip_predictive_power(precursor, ev, o);
  EXPECT_EQ(p.boot_low, p2.boot_low);
}
