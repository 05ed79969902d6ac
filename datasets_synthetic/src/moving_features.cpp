// Frames of moving, fading peaks and rings with closed-form diagrams
// (moving_features.hpp: the laws).
#include "forcescape/synthetic/moving_features.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace forcescape::synthetic {

PeakAt peak_at(const MovingPeak& p, std::int64_t t) {
  PeakAt a;
  if (t < p.appear) return a;
  const std::int64_t s = t - p.appear;
  a.present = true;
  a.x = p.x0 + p.vx * s;
  a.y = p.y0 + p.vy * s;
  a.height = p.h0 + p.rate * static_cast<double>(s);
  return a;
}

RingAt ring_at(const MovingRing& r, std::int64_t t) {
  return {r.x0 + r.vx * t, r.y0 + r.vy * t, r.v0 + r.v_rate * static_cast<double>(t),
          r.hole0 + r.hole_rate * static_cast<double>(t)};
}

namespace {
std::uint8_t to8(double v) { return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }
}  // namespace

Frame moving_features_frame(const MovingFeatures& s, std::int64_t t) {
  if (s.width <= 0 || s.height <= 0 || !(s.slope > 0))
    throw std::invalid_argument("moving features: width, height and slope must be positive");
  auto inside = [&](std::int64_t x, std::int64_t y) { return x >= 0 && y >= 0 && x < s.width && y < s.height; };
  std::vector<double> v(static_cast<std::size_t>(s.width * s.height), s.background);
  for (const auto& p : s.peaks) {
    const auto a = peak_at(p, t);
    if (!a.present) continue;
    if (!inside(a.x, a.y))
      throw std::invalid_argument("moving features: peak centre (" + std::to_string(a.x) + ", " +
                                  std::to_string(a.y) + ") outside the frame at frame " + std::to_string(t));
    const auto r = static_cast<std::int64_t>(std::ceil(std::max(0.0, a.height - s.background) / s.slope));
    for (std::int64_t y = std::max<std::int64_t>(0, a.y - r); y <= std::min(s.height - 1, a.y + r); ++y)
      for (std::int64_t x = std::max<std::int64_t>(0, a.x - r); x <= std::min(s.width - 1, a.x + r); ++x) {
        const double d = static_cast<double>(std::max(std::abs(x - a.x), std::abs(y - a.y)));
        auto& o = v[static_cast<std::size_t>(x + s.width * y)];
        o = std::max(o, a.height - s.slope * d);
      }
  }
  for (const auto& r : s.rings) {
    const auto a = ring_at(r, t);
    if (!inside(a.cx, a.cy))
      throw std::invalid_argument("moving features: ring centre outside the frame at frame " + std::to_string(t));
    for (std::int64_t y = std::max<std::int64_t>(0, a.cy - r.outer); y <= std::min(s.height - 1, a.cy + r.outer); ++y)
      for (std::int64_t x = std::max<std::int64_t>(0, a.cx - r.outer); x <= std::min(s.width - 1, a.cx + r.outer);
           ++x) {
        const auto d = std::max(std::abs(x - a.cx), std::abs(y - a.cy));
        v[static_cast<std::size_t>(x + s.width * y)] = d <= r.inner ? a.hole : a.v;
      }
  }
  Frame f;
  f.width = s.width;
  f.height = s.height;
  f.pixels.resize(v.size());
  std::transform(v.begin(), v.end(), f.pixels.begin(), to8);
  return f;
}

}  // namespace forcescape::synthetic
