// Slip detection on a synthetic stick-slip record with planted onsets, and on the real
// sheared DEM wall record (../shared/data).
#include "forcescape/correlate/slip_events.hpp"

#include <gtest/gtest.h>

#include "forcescape/correlate/series_table.hpp"
#include "forcescape/io/error.hpp"
#include "test_util.hpp"

using namespace forcescape::correlate;

namespace {

// Stick: the wall creeps at 0.02 with noise 0.005; slips: an abrupt onset (a jump of 0.2)
// then a half-sine velocity pulse of height 1, `len` samples from the planted onsets.
struct Synthetic {
  std::vector<double> v, x;
  std::vector<std::size_t> onsets, lengths;
};

Synthetic stick_slip(std::uint64_t seed) {
  Synthetic s;
  fc_test::Normal z(seed);
  const std::size_t n = 20000;
  s.v.assign(n, 0.0);
  std::size_t t = 700;
  while (t + 400 < n) {
    const std::size_t len = 40 + static_cast<std::size_t>(80 * z.uniform());
    s.onsets.push_back(t);
    s.lengths.push_back(len);
    t += len + 600 + static_cast<std::size_t>(900 * z.uniform());
  }
  for (std::size_t i = 0; i < n; ++i) s.v[i] = 0.02 + 0.005 * z();
  for (std::size_t e = 0; e < s.onsets.size(); ++e)
    for (std::size_t k = 0; k < s.lengths[e]; ++k)
      s.v[s.onsets[e] + k] += 0.2 + 0.8 * std::sin(3.141592653589793 * (static_cast<double>(k) + 0.5) /
                                       static_cast<double>(s.lengths[e]));
  s.x.assign(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) s.x[i] = s.x[i - 1] + 0.01 * s.v[i];  // dt = 0.01
  return s;
}

}  // namespace

TEST(SlipEvents, FindsEveryPlantedOnset) {
  const Synthetic s = stick_slip(3);
  ASSERT_GT(s.onsets.size(), 10u);
  const auto d = detect_slip_events(s.v, {}, {}, 100.0, s.x);
  ASSERT_EQ(d.events.size(), s.onsets.size());
  // Stick statistics: mean 0.02, std 0.005 (so v_s ~ 0.025).
  EXPECT_NEAR(d.stick_mean, 0.02, 5e-4);
  EXPECT_NEAR(d.stick_std, 0.005, 5e-4);
  EXPECT_DOUBLE_EQ(d.start_threshold, d.stick_mean + d.stick_std);
  for (std::size_t e = 0; e < s.onsets.size(); ++e) {
    const auto& ev = d.events[e];
    // The onset sample is far above v_s; the samples just before it exceed v_s by noise
    // with probability ~16 % each and then join the run, so the start may be a little early.
    EXPECT_LE(ev.start, s.onsets[e]) << "event " << e;
    EXPECT_GE(ev.start + 3, s.onsets[e]) << "event " << e;
    EXPECT_NEAR(static_cast<double>(ev.end), static_cast<double>(s.onsets[e] + s.lengths[e]), 3.0);
    EXPECT_NEAR(ev.duration, 0.01 * static_cast<double>(ev.end - ev.start), 1e-12);
    EXPECT_NEAR(ev.size, s.x[ev.end] - s.x[ev.start], 1e-15);
    // Travel of the pulse: 0.01 len (0.22 + 0.8 * 2 / pi), give or take the edge samples.
    const double len = static_cast<double>(s.lengths[e]);
    EXPECT_NEAR(ev.size, 0.01 * len * (0.22 + 1.6 / 3.141592653589793), 0.01);
    EXPECT_FALSE(ev.truncated);
  }
}

TEST(SlipEvents, SizeFromVelocityIntegralWithoutPosition) {
  const Synthetic s = stick_slip(4);
  const auto d = detect_slip_events(s.v, {}, {}, 100.0);
  const auto p = detect_slip_events(s.v, {}, {}, 100.0, s.x);
  ASSERT_EQ(d.events.size(), p.events.size());
  for (std::size_t e = 0; e < d.events.size(); ++e) EXPECT_NEAR(d.events[e].size, p.events[e].size, 0.01);
}

TEST(SlipEvents, NoiseCrossingsBelowTheCoarseThresholdAreNotEvents) {
  fc_test::Normal z(9);
  std::vector<double> v(5000);
  for (auto& x : v) x = 0.02 + 0.005 * z();
  SlipEventOptions o;
  o.coarse_threshold = 0.5;
  EXPECT_TRUE(detect_slip_events(v, o).events.empty());
}

TEST(SlipEvents, TruncatedAtTheEndAndErrors) {
  std::vector<double> v(100, 0.0);
  fc_test::Normal z(1);
  for (auto& x : v) x = 0.01 * z();
  for (std::size_t i = 90; i < 100; ++i) v[i] = 1.0;
  const auto d = detect_slip_events(v, {});
  ASSERT_EQ(d.events.size(), 1u);
  EXPECT_TRUE(d.events[0].truncated);
  EXPECT_EQ(d.events[0].end, 99u);
  v[5] = std::nan("");
  EXPECT_THROW(detect_slip_events(v, {}), forcescape::io::InputError);
}

// B_shear: LAMMPS sheared layer; the wall file brackets one slip in which the spring
// force drops 269 -> 140 between steps 1399100 and 1410500 (dataset README).
TEST(SlipEvents, RealShearedWallRecord) {
  const std::string file = fc_test::shared_data("dem/B_shear/B_shear_wall.txt");
  if (file.empty()) FORCESCAPE_MISSING_DATA() << FORCESCAPE_SHARED_DATA << "/dem/B_shear/B_shear_wall.txt";
  const auto tab = read_series_table(file);
  ASSERT_EQ(tab.rows(), 501u);
  const auto step = tab.column("step"), time = tab.column("time"), v = tab.column("vx_wall"),
             x = tab.column("x_wall"), f = tab.column("F_spring");
  const auto d = detect_slip_events(v, {}, time, 0, x);
  ASSERT_GE(d.events.size(), 1u);
  // The main event: the largest one.
  std::size_t big = 0;
  for (std::size_t e = 0; e < d.events.size(); ++e)
    if (d.events[e].size > d.events[big].size) big = e;
  const auto& ev = d.events[big];
  EXPECT_LE(step[ev.start], 1399100.0);  // starts before the force drop ...
  EXPECT_GE(step[ev.end], 1410000.0);    // ... and ends after it
  EXPECT_GT(f[ev.start] - f[ev.end], 100.0);
  EXPECT_NEAR(ev.size, x[ev.end] - x[ev.start], 1e-12);
  EXPECT_GT(ev.size, 0.7);
  // Golden values, cross-checked independently with awk on the raw file (mean of
  // vx_wall, stick samples <= it, mean + sd(n-1), first run above that reaching the mean):
  // 358 stick samples, v_s = 0.062168813485036493, event on data rows 131..304.
  EXPECT_EQ(d.stick_samples, 358u);
  EXPECT_NEAR(d.start_threshold, 0.062168813485036493, 1e-15);
  EXPECT_EQ(ev.start, 131u);  // step 1393100: the wall speeds up well before the force drop
  EXPECT_EQ(ev.end, 304u);    // step 1410400
  RecordProperty("b_shear_start_step", std::to_string(step[ev.start]));
  RecordProperty("b_shear_end_step", std::to_string(step[ev.end]));
}

// Issue 16.4: the data's README counts 11 slips in the LAMMPS shear run where the raw two
// thresholds found 40. On the B_shear wall record at the drive speed V = 0.05 of the
// README (v_c = V), the raw detector finds the slip and the spring's rebound after it
// (a bump to 0.085 that unloads 3 of the 150 the slip unloaded); the default finds the
// one slip, and K * excess travel is the spring-force drop (F = K (x_drive - x_wall),
// K = 200), which is what makes it the physicist's measure of a slip.
TEST(SlipEvents, RealShearedWallRecordCountsTheSlipNotTheRebound) {
  const std::string file = fc_test::shared_data("dem/B_shear/B_shear_wall.txt");
  if (file.empty()) FORCESCAPE_MISSING_DATA() << FORCESCAPE_SHARED_DATA << "/dem/B_shear/B_shear_wall.txt";
  const auto tab = read_series_table(file);
  const auto step = tab.column("step"), time = tab.column("time"), v = tab.column("vx_wall"),
             x = tab.column("x_wall"), f = tab.column("F_spring");
  SlipEventOptions o;
  o.coarse_threshold = 0.05;  // the drive speed V of the README
  SlipEventOptions raw = o;
  raw.raw = true;
  const auto r = detect_slip_events(v, raw, time, 0, x);
  const auto d = detect_slip_events(v, o, time, 0, x);
  ASSERT_EQ(r.events.size(), 2u);
  ASSERT_EQ(d.events.size(), 1u);
  EXPECT_EQ(d.candidates, 2u);
  EXPECT_EQ(d.too_small, 1u);
  const auto& slip = d.events[0];
  EXPECT_EQ(slip.start, r.events[0].start);
  EXPECT_LE(step[slip.start], 1399100.0);
  EXPECT_GE(step[slip.end], 1410500.0 - 200.0);
  const double drop = f[slip.start] - f[slip.end];
  EXPECT_NEAR(200.0 * slip.excess, drop, 1e-6 * drop);  // K * excess = the force drop
  EXPECT_GT(drop, 140.0);
  const auto& rebound = r.events[1];
  const double rebound_drop = f[rebound.start] - f[rebound.end];
  EXPECT_NEAR(200.0 * rebound.excess, rebound_drop, 1e-6 * 150.0);
  EXPECT_LT(rebound_drop, 0.05 * drop);
  // With the default v_c (the record's mean, 0.10: this short window holds the slip) the
  // slip is found alone, with the golden rows of RealShearedWallRecord.
  const auto m = detect_slip_events(v, {}, time, 0, x);
  ASSERT_EQ(m.events.size(), 1u);
  EXPECT_EQ(m.events[0].start, 131u);
  EXPECT_EQ(m.events[0].end, 304u);
  RecordProperty("b_shear_slip_force_drop", std::to_string(drop));
  RecordProperty("b_shear_rebound_force_drop", std::to_string(rebound_drop));
}

// The three rules on a planted record: stick at 0.02, a slip interrupted by a pause
// (one slip), a bump at the drive speed (no unloading), a micro-slip (2 % of the big
// ones) and two big slips. Raw: 6 candidates; default: 3 slips, the first spanning both
// halves.
TEST(SlipEvents, MergesPausesDropsBumpsAndMicroSlips) {
  const double rate = 100.0;
  std::vector<double> v(6000, 0.02);
  auto pulse = [&](std::size_t at, std::size_t len, double height) {
    for (std::size_t k = 0; k < len; ++k)
      v[at + k] += height * std::sin(3.141592653589793 * (static_cast<double>(k) + 0.5) / static_cast<double>(len));
  };
  pulse(500, 100, 1.0);   // slip, first half
  pulse(603, 100, 1.0);   // its second half after a 3-sample pause
  pulse(1500, 60, 0.05);  // a bump near the drive speed: travel ~ v_c * duration
  pulse(2500, 40, 0.12);  // a micro-slip: unloads ~2 % of a big slip
  pulse(3500, 120, 1.0);
  pulse(4800, 90, 1.0);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] += 0.002 * std::sin(0.7 * static_cast<double>(i));
  SlipEventOptions coarse;
  coarse.coarse_threshold = 0.06;  // the "drive speed" of this record
  SlipEventOptions raw = coarse;
  raw.raw = true;
  const auto r = detect_slip_events(v, raw, {}, rate);
  const auto d = detect_slip_events(v, coarse, {}, rate);
  ASSERT_EQ(r.events.size(), 6u);  // the pause splits the first slip in two
  ASSERT_EQ(d.events.size(), 3u);
  EXPECT_EQ(d.merged, 1u);
  EXPECT_EQ(d.not_unloading, 1u);
  EXPECT_EQ(d.too_small, 1u);
  EXPECT_LT(r.events[2].excess, 0);  // the bump: slower than the drive on average
  EXPECT_EQ(d.events[0].start, r.events[0].start);
  EXPECT_EQ(d.events[0].end, r.events[1].end);
  EXPECT_NEAR(d.events[0].size, r.events[0].size + r.events[1].size, 0.01);
  EXPECT_GE(d.events[1].start, 3490u);
  EXPECT_GE(d.events[2].start, 4790u);
  for (const auto& e : d.events) EXPECT_GT(e.excess, 0.5);
  // Every unloading event (fraction 0) keeps the micro-slip; no merging keeps the halves.
  SlipEventOptions all = coarse;
  all.min_size_fraction = 0;
  EXPECT_EQ(detect_slip_events(v, all, {}, rate).events.size(), 4u);
  SlipEventOptions apart = coarse;
  apart.merge_fraction = 0;
  EXPECT_EQ(detect_slip_events(v, apart, {}, rate).events.size(), 4u);
}
