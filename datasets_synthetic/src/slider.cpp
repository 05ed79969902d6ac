// Slider stick-slip generator and its camera frames (model in slider.hpp).
#include "forcescape/synthetic/slider.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "rng.hpp"

namespace forcescape::synthetic {

namespace {

void check_slider_options(const SliderOptions& o) {
  if (o.samples < 1 || !(o.rate > 0) || !(o.stiffness > 0) || !(o.drive_speed > 0) ||
      !(o.static_force > 0) || o.slip_samples < 1)
    throw std::invalid_argument("slider_stick_slip: sizes, rates, speeds and forces must be > 0");
  if (!(o.drop_min > 0) || !(o.drop_max < 1) || o.drop_min > o.drop_max)
    throw std::invalid_argument("slider_stick_slip: need 0 < drop_min <= drop_max < 1");
  if (o.lead < 0 || !(o.activity_width > 0))
    throw std::invalid_argument("slider_stick_slip: lead >= 0 and activity_width > 0 needed");
}

// The noiseless dynamics: time, force, velocity, position and the slips' starts and ends
// into r; returns each slip's force drop.
std::vector<double> simulate_slider(const SliderOptions& o, Rng& rng, SliderRecord& r) {
  const auto n = static_cast<std::size_t>(o.samples);
  const double dt = 1.0 / o.rate;
  // Start part-way up a stick phase so the record does not open with a long ramp.
  double driver = 0.6 * o.static_force / o.stiffness, x = 0;
  double threshold = o.static_force * (1 + o.static_spread * (rng.uniform() - 0.5));
  std::vector<double> drops;
  std::size_t k = 0;
  while (k < n) {
    double f = o.stiffness * (driver - x);
    if (f < threshold) {  // stick
      r.time[k] = static_cast<double>(k) / o.rate;
      r.force[k] = f;
      r.position[k] = x;
      driver += o.drive_speed * dt;
      ++k;
      continue;
    }
    // Slip: travel so that the force falls by drop * f over slip_samples, while the
    // driver keeps moving.
    const double drop = o.drop_min + (o.drop_max - o.drop_min) * rng.uniform();
    const auto m = static_cast<std::size_t>(o.slip_samples);
    const double travel = drop * f / o.stiffness + o.drive_speed * dt * static_cast<double>(m);
    r.slip_starts.push_back(static_cast<std::int64_t>(k));
    drops.push_back(drop * f);
    const double x_start = x;
    for (std::size_t j = 0; j < m && k < n; ++j, ++k) {
      // Half-sine velocity; position is its exact integral at sample ends.
      const double s = static_cast<double>(j + 1) / static_cast<double>(m);
      x = x_start + travel * (1 - std::cos(std::numbers::pi * s)) / 2;
      const double mid = (static_cast<double>(j) + 0.5) / static_cast<double>(m);
      r.velocity[k] = travel * std::numbers::pi / (2 * static_cast<double>(m) * dt) *
                      std::sin(std::numbers::pi * mid);
      driver += o.drive_speed * dt;
      r.time[k] = static_cast<double>(k) / o.rate;
      r.force[k] = o.stiffness * (driver - x);
      r.position[k] = x;
    }
    r.slip_ends.push_back(static_cast<std::int64_t>(std::min(k, n) - 1));
    threshold = o.static_force * (1 + o.static_spread * (rng.uniform() - 0.5));
  }
  return drops;
}

// The planted precursor: activity bumps exactly `lead` samples before each start.
void plant_precursor(const SliderOptions& o, const std::vector<double>& drops, SliderRecord& r) {
  double mean_drop = 0;
  for (double d : drops) mean_drop += d;
  mean_drop = drops.empty() ? 1 : mean_drop / static_cast<double>(drops.size());
  const double w = o.activity_width;
  const auto reach = static_cast<std::int64_t>(std::ceil(4 * w));
  for (std::size_t e = 0; e < r.slip_starts.size(); ++e) {
    const std::int64_t c = r.slip_starts[e] - o.lead;
    const double amp = drops[e] / mean_drop;
    for (std::int64_t t = c - reach; t <= c + reach; ++t) {
      if (t < 0 || t >= o.samples) continue;
      const double u = static_cast<double>(t - c) / w;
      r.activity[static_cast<std::size_t>(t)] += amp * std::exp(-0.5 * u * u);
    }
  }
}

// Sensor noise, drawn after the dynamics so the event sequence does not depend on it.
void add_sensor_noise(const SliderOptions& o, const std::vector<double>& drops, Rng& rng, SliderRecord& r) {
  const auto n = static_cast<std::size_t>(o.samples);
  const double dt = 1.0 / o.rate;
  double peak = 0;
  for (double d : drops) peak += d / o.stiffness;
  peak = drops.empty() ? o.drive_speed
                       : peak / static_cast<double>(drops.size()) * std::numbers::pi /
                             (2 * static_cast<double>(o.slip_samples) * dt);
  for (std::size_t t = 0; t < n; ++t) {
    r.force[t] *= 1 + o.force_noise * rng.normal();
    r.velocity[t] += o.velocity_noise * peak * rng.normal();
  }
}

}  // namespace

SliderRecord slider_stick_slip(const SliderOptions& o) {
  check_slider_options(o);
  const auto n = static_cast<std::size_t>(o.samples);
  Rng rng(o.seed);
  SliderRecord r;
  r.rate = o.rate;
  r.time.resize(n);
  r.force.resize(n);
  r.velocity.assign(n, 0.0);
  r.position.resize(n);
  r.activity.assign(n, o.activity_baseline);
  const std::vector<double> drops = simulate_slider(o, rng, r);
  plant_precursor(o, drops, r);
  add_sensor_noise(o, drops, rng, r);
  return r;
}

Frame slider_frame(const Packing& packing, const SliderRecord& rec, std::int64_t t,
                   const SliderFrameOptions& opt) {
  if (t < 0 || static_cast<std::size_t>(t) >= rec.force.size())
    throw std::invalid_argument("slider_frame: frame index outside the record");
  double mean_force = 0;
  for (double f : rec.force) mean_force += f;
  mean_force /= static_cast<double>(rec.force.size());
  const auto ti = static_cast<std::size_t>(t);

  // Per-frame stream: depends on (seed, t) only.
  Rng rng(opt.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(t) * 0xD1B54A32D192ED03ull);
  Packing p = packing;
  const double a = opt.flicker * rec.activity[ti];
  for (Contact& c : p.contacts) c.force *= std::exp(a * rng.normal());

  PhotoelasticOptions ro = opt.render;
  ro.fringe_scale = opt.render.fringe_scale * std::max(rec.force[ti], 0.0) /
                    (mean_force > 0 ? mean_force : 1.0);
  ro.seed = rng.next();
  return render_photoelastic(p, ro);
}

}  // namespace forcescape::synthetic
