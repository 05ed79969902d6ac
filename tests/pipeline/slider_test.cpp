// The synthetic slider: deterministic from its seed, with the planted lead where it was
// planted, and frames whose brightness follows the spring force.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "forcescape/correlate/lag_correlation.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "forcescape/synthetic/slider.hpp"

using namespace forcescape::synthetic;

TEST(Slider, DeterministicFromTheSeed) {
  SliderOptions o;
  o.seed = 11;
  auto a = slider_stick_slip(o), b = slider_stick_slip(o);
  EXPECT_EQ(a.force, b.force);
  EXPECT_EQ(a.velocity, b.velocity);
  EXPECT_EQ(a.slip_starts, b.slip_starts);
  o.seed = 12;
  EXPECT_NE(slider_stick_slip(o).force, a.force);
}

TEST(Slider, StickSlipShapeAndPlantedLead) {
  for (std::int64_t lead : {0, 5, 12}) {
    SliderOptions o;
    o.samples = 2000;
    o.lead = lead;
    o.seed = 5;
    auto r = slider_stick_slip(o);
    ASSERT_GE(r.slip_starts.size(), 10u);
    for (std::size_t e = 0; e < r.slip_starts.size(); ++e) {
      const auto s = static_cast<std::size_t>(r.slip_starts[e]);
      if (s == 0 || r.slip_ends[e] + 1 >= o.samples) continue;
      // The force drops over the slip and the slider moves forward.
      EXPECT_LT(r.force[static_cast<std::size_t>(r.slip_ends[e])], r.force[s - 1]);
      EXPECT_GT(r.position[static_cast<std::size_t>(r.slip_ends[e])], r.position[s - 1]);
      // The activity peaks `lead` samples before the start.
      const auto c = static_cast<std::int64_t>(s) - lead;
      if (c - 3 < 0) continue;
      const auto lo = static_cast<std::size_t>(c - 3), hi = static_cast<std::size_t>(c + 3);
      const auto peak = std::max_element(r.activity.begin() + static_cast<std::ptrdiff_t>(lo),
                                         r.activity.begin() + static_cast<std::ptrdiff_t>(hi + 1)) -
                        r.activity.begin();
      EXPECT_EQ(peak, c);
    }
    // r(velocity, activity) peaks at a positive lag: activity leads velocity by the
    // lead plus about half a slip (the velocity peak is mid-slip).
    forcescape::correlate::LagCorrelationOptions lo;
    lo.max_lag = 30;
    auto c = forcescape::correlate::lag_correlation(r.velocity, r.activity, lo);
    auto pk = forcescape::correlate::correlation_peak(c);
    EXPECT_GE(pk.lag, lead);
    EXPECT_LE(pk.lag, lead + o.slip_samples);
    EXPECT_GT(pk.r, 0.3);
  }
}

TEST(Slider, FramesBrightenWithTheSpringForce) {
  SliderOptions o;
  o.samples = 300;
  auto r = slider_stick_slip(o);
  PackingOptions po;
  po.n_particles = 80;
  auto p = disk_packing_2d(po);
  SliderFrameOptions fo;
  fo.render.width = fo.render.height = 64;
  fo.flicker = 0;  // brightness from the force alone
  std::vector<double> mean;
  for (std::int64_t t = 0; t < o.samples; t += 5) {
    auto f = slider_frame(p, r, t, fo);
    mean.push_back(std::accumulate(f.pixels.begin(), f.pixels.end(), 0.0) / static_cast<double>(f.pixels.size()));
  }
  std::vector<double> force;
  for (std::int64_t t = 0; t < o.samples; t += 5) force.push_back(r.force[static_cast<std::size_t>(t)]);
  forcescape::correlate::LagCorrelationOptions lo;
  auto c = forcescape::correlate::lag_correlation(mean, force, lo);
  EXPECT_GT(c.at(0), 0.9);
  // The same frame twice: the same bytes (noise depends on (seed, t) only).
  EXPECT_EQ(slider_frame(p, r, 17, fo).pixels, slider_frame(p, r, 17, fo).pixels);
  EXPECT_THROW(slider_frame(p, r, o.samples, fo), std::invalid_argument);
}
