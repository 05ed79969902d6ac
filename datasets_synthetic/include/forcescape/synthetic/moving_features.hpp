// Frame sequences whose persistence diagrams are known in closed form at every frame:
// features that move and fade by stated laws (the ground truth of the tracked-generator
// tests, topology/tracks.hpp).
//
// Peaks (dim 0). Peak i at frame t >= appear sits at the pixel
//   (x0 + vx (t - appear), y0 + vy (t - appear))   (integers: exact positions)
// with height h(t) = h0 + rate (t - appear); the frame is the background level b raised
// by square pyramids: value(p) = max(b, max_i h_i(t) - slope * |p - c_i|_inf). A peak
// whose pyramid stands alone (the caller places them apart) is, in the superlevel
// cubical diagram, the point (h(t), b) born at its apex pixel, present while h(t) > b;
// the highest of all is the essential class (dies at the floor).
//
// Rings (dim 1). A square ring of half-sizes inner < outer around (x0 + vx t, y0 + vy t):
// ring pixels (inner < |p - c|_inf <= outer) at level v(t) = v0 + v_rate t, the inside
// (|p - c|_inf <= inner) at level hole(t) = hole0 + hole_rate t. While hole(t) < v(t)
// it is the dim-1 point (v(t), hole(t)), born on a ring pixel, dying inside.
//
// Values are rounded to 8 bits and clipped to 0..255: give integer laws to keep them
// exact. Throws std::invalid_argument on a non-positive size or slope, or a feature
// centre outside the frame.
#pragma once
#include <cstdint>
#include <vector>

#include "forcescape/synthetic/photoelastic.hpp"

namespace forcescape::synthetic {

struct MovingPeak {
  std::int64_t x0 = 0, y0 = 0, vx = 0, vy = 0;
  double h0 = 0, rate = 0;
  std::int64_t appear = 0;  // no peak before this frame
};

struct MovingRing {
  std::int64_t x0 = 0, y0 = 0, vx = 0, vy = 0;
  std::int64_t inner = 2, outer = 4;
  double v0 = 0, v_rate = 0, hole0 = 0, hole_rate = 0;
};

struct MovingFeatures {
  std::int64_t width = 320, height = 240;
  double background = 20, slope = 10;
  std::vector<MovingPeak> peaks;
  std::vector<MovingRing> rings;
};

// The closed-form laws, for the tests.
struct PeakAt {
  bool present = false;
  std::int64_t x = 0, y = 0;
  double height = 0;
};
PeakAt peak_at(const MovingPeak& p, std::int64_t t);
struct RingAt {
  std::int64_t cx = 0, cy = 0;
  double v = 0, hole = 0;
};
RingAt ring_at(const MovingRing& r, std::int64_t t);

Frame moving_features_frame(const MovingFeatures& s, std::int64_t t);

}  // namespace forcescape::synthetic
