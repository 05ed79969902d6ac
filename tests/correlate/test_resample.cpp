// Resampling and alignment: exactness on lines, no extrapolation, reported overlap, and
// the real 50 Hz force record with its irregular stamps.
#include "forcescape/correlate/resample.hpp"

#include <gtest/gtest.h>

#include "forcescape/correlate/series_table.hpp"
#include "forcescape/io/error.hpp"
#include "test_util.hpp"

using namespace forcescape::correlate;

TEST(Resample, LinearIsExactOnALineAndNeverExtrapolates) {
  std::vector<double> t, v, target;
  for (int i = 0; i <= 20; ++i) {
    t.push_back(1.0 + 0.5 * i);  // 1 .. 11
    v.push_back(3.0 - 2.0 * t.back());
  }
  for (int i = 0; i <= 30; ++i) target.push_back(0.25 + 0.4 * i);  // 0.25 .. 12.25
  const auto r = resample(t, v, target);
  EXPECT_EQ(r.overlap.dropped_before, 2u);  // 0.25, 0.65
  EXPECT_EQ(r.overlap.dropped_after, 4u);   // 11.05, 11.45, 11.85, 12.25
  EXPECT_DOUBLE_EQ(r.overlap.begin, 1.05);
  EXPECT_DOUBLE_EQ(r.overlap.end, 0.25 + 0.4 * 26);
  ASSERT_EQ(r.t.size(), 25u);
  for (std::size_t i = 0; i < r.t.size(); ++i) EXPECT_NEAR(r.v[i], 3.0 - 2.0 * r.t[i], 1e-13);
}

TEST(Resample, NearestAndPrevious) {
  const std::vector<double> t{0, 1, 2}, v{10, 20, 30}, target{0.4, 0.6, 1.0, 1.9};
  const auto n = resample(t, v, target, Interpolation::nearest);
  EXPECT_EQ(n.v, (std::vector<double>{10, 20, 20, 30}));
  const auto p = resample(t, v, target, Interpolation::previous);
  EXPECT_EQ(p.v, (std::vector<double>{10, 10, 20, 20}));
}

TEST(Resample, BadTimesAreErrors) {
  const std::vector<double> v{1, 2, 3};
  EXPECT_THROW(resample(std::vector<double>{0, 1, 1}, v, std::vector<double>{0.5}), forcescape::io::InputError);
  EXPECT_THROW(resample(std::vector<double>{0, 1, 2}, v, std::vector<double>{5, 6}), forcescape::io::InputError);
}

TEST(Align, CameraOntoGaugeWithOffsetReportsOverlap) {
  // Gauge at 100 Hz from t = 0 to 10; camera at 30 fps whose clock is 2.5 s behind.
  std::vector<double> gt, gv, ct, cv;
  for (int i = 0; i <= 1000; ++i) {
    gt.push_back(0.01 * i);
    gv.push_back(std::sin(gt.back()));
  }
  for (int i = 0; i < 300; ++i) {
    ct.push_back(i / 30.0);  // camera clock
    cv.push_back(static_cast<double>(i));
  }
  AlignOptions o;
  o.b_offset = 2.5;  // camera time + 2.5 = gauge time
  const auto a = align(gt, gv, ct, cv, o);
  EXPECT_DOUBLE_EQ(a.overlap.begin, 2.5);
  EXPECT_DOUBLE_EQ(a.overlap.end, 10.0);  // the gauge ends first
  EXPECT_EQ(a.overlap.dropped_before, 250u);
  for (std::size_t i = 0; i < a.t.size(); ++i) {
    EXPECT_DOUBLE_EQ(a.a[i], std::sin(a.t[i]));
    EXPECT_NEAR(a.b[i], (a.t[i] - 2.5) * 30.0, 1e-9);  // the frame index, linear in time
  }
  o.rate = 20;
  const auto u = align(gt, gv, ct, cv, o);
  EXPECT_DOUBLE_EQ(u.t.front(), 2.5);
  EXPECT_LE(u.t.back(), 10.0);
  EXPECT_NEAR(u.t[1] - u.t[0], 0.05, 1e-12);
}

TEST(Align, AGridPastABillionPointsIsRefusedNotCast) {
  // Times in nanoseconds read as seconds: 1e300 s at 120 Hz is no grid (and no size_t).
  const std::vector<double> t{0, 1e300}, v{1, 2};
  AlignOptions o;
  o.rate = 120;
  try {
    align(t, v, t, v, o);
    FAIL() << "no error";
  } catch (const forcescape::io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 10^9"), std::string::npos) << e.what();
  }
}

TEST(Align, RealForceRecordOntoUniformGrid) {
  const std::string file =
      fc_test::shared_data("photoelastic/force_timeseries_adaptive_force_chains/random1_1.csv");
  if (file.empty()) FORCESCAPE_MISSING_DATA() << FORCESCAPE_SHARED_DATA << "/photoelastic/force_timeseries_adaptive_force_chains/random1_1.csv";
  const auto tab = read_series_table(file);
  const auto t = tab.column("Time"), f = tab.column("Force"), d = tab.column("Displacement");
  AlignOptions o;
  o.rate = 50;
  const auto a = align(t, f, t, d, o);
  EXPECT_DOUBLE_EQ(a.overlap.begin, 0.0);
  EXPECT_NEAR(a.overlap.end, 167.54, 1e-9);
  EXPECT_EQ(a.t.size(), 8378u);  // 0 .. 167.54 at 0.02 s; the record's stamps are irregular
  // Wherever a grid time is one of the record's stamps the value is the record's.
  std::size_t exact = 0;
  for (std::size_t i = 0, j = 0; i < a.t.size(); ++i) {
    while (j + 1 < t.size() && t[j] < a.t[i] - 1e-9) ++j;
    if (std::abs(t[j] - a.t[i]) < 1e-12) {
      EXPECT_NEAR(a.a[i], f[j], 1e-12);
      ++exact;
    }
  }
  EXPECT_GT(exact, 8000u);
}
