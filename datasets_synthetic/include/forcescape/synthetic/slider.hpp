// A slider stick-slip experiment with known ground truth (the thesis' Ch. 3 setup: a
// slider pulled over a photoelastic granular layer through a spring).
//
// Model, per sample at `rate` samples/s: a driver moves at constant speed; the spring
// force F = k (X_driver - x_slider) grows while the slider sticks. A slip starts when F
// reaches a static threshold drawn per event (F_static * (1 + spread * U(-1/2, 1/2)));
// during a slip of `slip_samples` the slider moves with a half-sine velocity profile
// and F falls by a drop fraction drawn per event in [drop_min, drop_max]. Velocity gets
// additive sensor noise; force gets a small relative noise.
//
// The planted lead: "network activity" (rearrangements in the granular layer) is a
// Gaussian bump of width activity_width samples centred exactly `lead` samples before
// every slip start, with an amplitude proportional to the coming force drop, over a
// small baseline. Frames rendered from this record (slider_frame) flicker in proportion
// to the activity and brighten with the spring force, so W2 between consecutive frames
// leads slips by `lead` samples and TP follows the spring force.
//
// Deterministic from the seed on every platform (a portable SplitMix64 stream).
#pragma once
#include <cstdint>
#include <vector>

#include "forcescape/synthetic/packing.hpp"
#include "forcescape/synthetic/photoelastic.hpp"

namespace forcescape::synthetic {

struct SliderOptions {
  std::int64_t samples = 600;    // number of samples (= camera frames)
  double rate = 30;              // samples per second
  double stiffness = 1;          // k, force per unit of displacement
  double drive_speed = 0.25;     // driver speed (force units per second when k = 1)
  double static_force = 1;       // mean force at which a slip starts
  double static_spread = 0.2;    // relative spread of the slip threshold
  double drop_min = 0.25, drop_max = 0.5;  // relative force drop of a slip
  std::int64_t slip_samples = 6; // duration of a slip
  std::int64_t lead = 8;         // samples by which activity leads slip starts
  double activity_width = 2.5;   // std of the activity bump, samples
  double activity_baseline = 0.05;
  double force_noise = 0.003;    // relative
  double velocity_noise = 0.02;  // relative to the mean peak slip velocity
  std::uint64_t seed = 1;
};

struct SliderRecord {
  double rate = 30;
  std::vector<double> time;      // seconds, sample k at k / rate
  std::vector<double> force;     // spring force
  std::vector<double> velocity;  // slider velocity (with sensor noise)
  std::vector<double> position;  // slider position (noise-free)
  std::vector<double> activity;  // planted network activity, >= baseline
  std::vector<std::int64_t> slip_starts, slip_ends;  // ground truth, sample indices
};

// Throws std::invalid_argument on non-positive sizes, rates or forces, or drop
// fractions outside (0, 1).
SliderRecord slider_stick_slip(const SliderOptions& opt = {});

// One camera frame of the slider experiment: the packing's contact forces, perturbed
// per frame by a log-normal factor exp(flicker * activity[t] * N(0,1)) (rearrangements),
// rendered with a fringe scale proportional to force[t] / mean force (brighter under
// load). The noise of frame t depends only on (seed, t), so frames can be rendered in
// any order or in parallel.
struct SliderFrameOptions {
  PhotoelasticOptions render{};  // width, height, blur, noise; fringe_scale = at mean force
  double flicker = 1.5;
  std::uint64_t seed = 1;
};
Frame slider_frame(const Packing& packing, const SliderRecord& rec, std::int64_t t,
                   const SliderFrameOptions& opt = {});

}  // namespace forcescape::synthetic
