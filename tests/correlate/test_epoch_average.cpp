// Event-aligned averages: a planted precursor is recovered, exclusions are reported with
// their reasons, derivatives and size splits behave.
#include "forcescape/correlate/epoch_average.hpp"

#include <gtest/gtest.h>

#include "forcescape/io/error.hpp"
#include "test_util.hpp"

using namespace forcescape::correlate;

TEST(EpochAverage, RecoversAPlantedPrecursorExactly) {
  // Each event is preceded by the same shape p(j) = j^2 on top of noise that differs
  // between events; the average at offset j is p(j) + the mean of that noise.
  const std::size_t n = 10000;
  std::vector<EventSpan> ev;
  for (std::size_t s = 500; s + 200 < n; s += 700) ev.push_back({s, s + 50});
  std::vector<double> x(n, 0.0);
  for (const auto& e : ev)
    for (int j = -100; j <= 20; ++j) x[e.start + j] = j * j;
  const auto a = epoch_average(x, ev, {100, 20});
  EXPECT_EQ(a.events_used, ev.size());
  EXPECT_TRUE(a.excluded.empty());
  ASSERT_EQ(a.mean.size(), 121u);
  EXPECT_EQ(a.first_offset, -100);
  for (int j = -100; j <= 20; ++j) {
    EXPECT_DOUBLE_EQ(a.mean[j + 100], j * j);
    EXPECT_DOUBLE_EQ(a.std[j + 100], 0.0);
  }
}

TEST(EpochAverage, MeanStdSemMatchDirectComputation) {
  const auto x = fc_test::ar1(3000, 0.9, 5);
  const std::vector<EventSpan> ev{{400, 420}, {900, 950}, {1500, 1510}, {2200, 2260}};
  const auto a = epoch_average(x, ev, {30, 10});
  for (std::size_t j = 0; j < a.mean.size(); ++j) {
    double m = 0, q = 0;
    for (const auto& e : ev) m += x[e.start - 30 + j];
    m /= 4;
    for (const auto& e : ev) q += (x[e.start - 30 + j] - m) * (x[e.start - 30 + j] - m);
    EXPECT_NEAR(a.mean[j], m, 1e-13);
    EXPECT_NEAR(a.std[j], std::sqrt(q / 3), 1e-13);
    EXPECT_NEAR(a.sem[j], std::sqrt(q / 3) / 2, 1e-13);
  }
}

TEST(EpochAverage, ExclusionsAreReportedWithReasons) {
  std::vector<double> x(1000, 1.0);
  x[705] = std::nan("");
  const std::vector<EventSpan> ev{
      {20, 40},    // window [-50, 30] runs off the start
      {300, 330},  // fine
      {360, 380},  // pre-window [310, 360) overlaps the previous slip [300, 330)
      {720, 740},  // window holds the NaN at 705
      {980, 990},  // runs off the end
  };
  const auto a = epoch_average(x, ev, {50, 30});
  ASSERT_EQ(a.used, (std::vector<std::size_t>{1}));
  ASSERT_EQ(a.excluded.size(), 4u);
  EXPECT_EQ(a.excluded[0].reason, ExclusionReason::off_start);
  EXPECT_EQ(a.excluded[1].reason, ExclusionReason::into_previous);
  EXPECT_EQ(a.excluded[1].event, 2u);
  EXPECT_EQ(a.excluded[2].reason, ExclusionReason::missing_values);
  EXPECT_EQ(a.excluded[3].reason, ExclusionReason::off_end);
  EXPECT_TRUE(std::isnan(a.std[0]));  // one event: no spread
  // With the previous-event rule off, event 2 counts.
  EpochOptions o{50, 30};
  o.exclude_into_previous = false;
  EXPECT_EQ(epoch_average(x, ev, o).used, (std::vector<std::size_t>{1, 2}));
  // The next-event rule: event 1's post-window [300, 330] does not reach 360; with B = 70 it does.
  o.exclude_into_next = true;
  o.after = 70;
  const auto b = epoch_average(x, ev, o);
  EXPECT_EQ(b.excluded[1].reason, ExclusionReason::into_next);
}

TEST(EpochAverage, SelectionStillSeesEveryEventForTheOverlapRule) {
  std::vector<double> x(1000, 0.0);
  const std::vector<EventSpan> ev{{300, 330}, {360, 380}, {700, 720}};
  const std::vector<std::size_t> sel{1, 2};
  const auto a = epoch_average(x, ev, {50, 10}, sel);
  EXPECT_EQ(a.used, (std::vector<std::size_t>{2}));
  ASSERT_EQ(a.excluded.size(), 1u);
  EXPECT_EQ(a.excluded[0].reason, ExclusionReason::into_previous);
}

TEST(EpochAverage, DerivativeIsCentralDifference) {
  std::vector<double> x;
  for (int i = 0; i < 10; ++i) x.push_back(3.0 * i * 0.5 + 1.0);  // slope 3 per unit time, dt 0.5
  for (double d : derivative(x, 0.5)) EXPECT_NEAR(d, 3.0, 1e-14);
  const std::vector<double> q{0, 1, 4, 9, 16};
  EXPECT_EQ(derivative(q, 1.0), (std::vector<double>{1, 2, 4, 6, 7}));
}

TEST(EpochAverage, SplitsBySize) {
  const std::vector<double> sizes{0.1, 0.5, 0.9, 0.3, 0.7, 1.0};
  EXPECT_EQ(bin_by_edges(sizes, std::vector<double>{0.0, 0.5, 1.0}),
            (std::vector<int>{0, 1, 1, 0, 1, 1}));
  EXPECT_EQ(bin_by_edges(std::vector<double>{-1.0, 2.0}, std::vector<double>{0.0, 1.0}),
            (std::vector<int>{-1, -1}));
  const auto e = quantile_edges(sizes, 3);
  ASSERT_EQ(e.size(), 4u);
  const auto g = bin_by_edges(sizes, e);
  std::vector<int> count(3, 0);
  for (int k : g) ++count[static_cast<std::size_t>(k)];
  EXPECT_EQ(count, (std::vector<int>{2, 2, 2}));
  EXPECT_THROW(bin_by_edges(sizes, std::vector<double>{1.0, 0.0}), forcescape::io::InputError);
}
