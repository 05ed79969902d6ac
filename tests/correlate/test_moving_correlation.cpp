// Moving-window correlation: window placement, missing windows, a planted sign change.
#include "forcescape/correlate/moving_correlation.hpp"

#include <gtest/gtest.h>

#include "forcescape/io/error.hpp"
#include "test_util.hpp"

using namespace forcescape::correlate;

TEST(MovingCorrelation, WindowsThatDoNotFitAreMissingNotPadded) {
  const auto x = fc_test::ar1(100, 0.5, 1), y = fc_test::ar1(100, 0.5, 2);
  const auto w = moving_correlation(x, y, {11, 5, 0, 0});
  ASSERT_EQ(w.size(), 20u);  // centres 0, 5, ..., 95
  for (const auto& c : w) {
    const bool fits = c.center >= 5 && c.center + 5 < 100;
    EXPECT_EQ(c.status == WindowStatus::off_series, !fits) << c.center;
    EXPECT_EQ(c.end - c.begin, 11);
    if (fits) {
      const auto b = static_cast<std::size_t>(c.begin);
      EXPECT_DOUBLE_EQ(c.r, pearson(std::span(x).subspan(b, 11), std::span(y).subspan(b, 11)));
    } else {
      EXPECT_TRUE(std::isnan(c.r));
    }
  }
}

TEST(MovingCorrelation, EvenWindowAndLag) {
  const auto x = fc_test::ar1(60, 0.5, 3), y = fc_test::ar1(60, 0.5, 4);
  const auto w = moving_correlation(x, y, {10, 1, 0, 3});
  const auto& c = w[20];
  EXPECT_EQ(c.begin, 15);
  EXPECT_EQ(c.end, 25);
  EXPECT_DOUBLE_EQ(c.r, pearson(std::span(x).subspan(15, 10), std::span(y).subspan(12, 10)));
  EXPECT_EQ(w[7].status, WindowStatus::off_series);  // y would start at index -1
  EXPECT_EQ(w[8].status, WindowStatus::ok);
}

TEST(MovingCorrelation, FindsAPlantedChangeOfSign) {
  const std::size_t n = 4000;
  const auto x = fc_test::ar1(n, 0.6, 5);
  fc_test::Normal e(6);
  std::vector<double> y(n);
  for (std::size_t t = 0; t < n; ++t) y[t] = (t < n / 2 ? 1.0 : -1.0) * x[t] + 0.3 * e();
  const auto w = moving_correlation(x, y, {201, 100, 0, 0});
  for (const auto& c : w) {
    if (c.status != WindowStatus::ok) continue;
    if (c.end <= static_cast<std::ptrdiff_t>(n / 2)) {
      EXPECT_GT(c.r, 0.9);
    }
    if (c.begin >= static_cast<std::ptrdiff_t>(n / 2)) {
      EXPECT_LT(c.r, -0.9);
    }
  }
}

TEST(MovingCorrelation, GapsAndConstantStretchesAreReported) {
  auto x = fc_test::ar1(100, 0.5, 7);
  const auto y = fc_test::ar1(100, 0.5, 8);
  x[30] = std::nan("");
  for (std::size_t i = 60; i < 80; ++i) x[i] = 1.0;
  const auto w = moving_correlation(x, y, {9, 1, 0, 0});
  EXPECT_EQ(w[30].status, WindowStatus::missing_values);
  EXPECT_EQ(w[70].status, WindowStatus::constant);
  EXPECT_EQ(w[50].status, WindowStatus::ok);
}

TEST(MovingCorrelation, BadArgumentsAreErrors) {
  const auto x = fc_test::ar1(10, 0.5, 1);
  EXPECT_THROW(moving_correlation(x, x, {1, 1, 0, 0}), forcescape::io::InputError);
  EXPECT_THROW(moving_correlation(x, x, {3, 0, 0, 0}), forcescape::io::InputError);
  EXPECT_THROW(moving_correlation(x, std::span(x).first(9), {3, 1, 0, 0}), forcescape::io::InputError);
}
