// Photoelastic-like rendering of a 2D packing (model in photoelastic.hpp).
#include "forcescape/synthetic/photoelastic.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "rng.hpp"

namespace forcescape::synthetic {
namespace {

struct ContactPoint {
  double x, y;  // in box units
  double load;  // f / <f>
};

// Separable box blur of radius r with clamped borders, in place.
void box_blur(std::vector<float>& img, std::int64_t w, std::int64_t h, int r) {
  std::vector<float> line;
  auto pass = [&](std::int64_t n, std::int64_t lines, std::int64_t stride, std::int64_t step) {
    line.resize(static_cast<std::size_t>(n));
    for (std::int64_t l = 0; l < lines; ++l) {
      float* base = img.data() + l * step;
      for (std::int64_t i = 0; i < n; ++i) line[static_cast<std::size_t>(i)] = base[i * stride];
      double acc = 0;
      for (std::int64_t k = -r; k <= r; ++k)
        acc += line[static_cast<std::size_t>(std::clamp<std::int64_t>(k, 0, n - 1))];
      for (std::int64_t i = 0; i < n; ++i) {
        base[i * stride] = static_cast<float>(acc / (2 * r + 1));
        acc += line[static_cast<std::size_t>(std::clamp<std::int64_t>(i + r + 1, 0, n - 1))];
        acc -= line[static_cast<std::size_t>(std::clamp<std::int64_t>(i - r, 0, n - 1))];
      }
    }
  };
  pass(w, h, 1, w);  // rows
  pass(h, w, w, 1);  // columns
}

}  // namespace

Frame render_photoelastic(const Packing& p, const PhotoelasticOptions& o) {
  if (p.dim != 2) throw std::invalid_argument("render_photoelastic: needs a 2D packing");
  if (o.width < 1 || o.height < 1)
    throw std::invalid_argument("render_photoelastic: width and height must be >= 1");
  const std::int64_t w = o.width, h = o.height;
  const double scale = std::min(static_cast<double>(w) / p.box[0],
                                static_cast<double>(h) / p.box[1]);  // pixels per box unit
  const double ox = (static_cast<double>(w) - scale * p.box[0]) / 2;
  const double oy = (static_cast<double>(h) - scale * p.box[1]) / 2;

  double mean_force = 0;
  for (const Contact& c : p.contacts) mean_force += c.force;
  mean_force = p.contacts.empty() ? 1.0 : mean_force / static_cast<double>(p.contacts.size());
  std::vector<std::vector<ContactPoint>> at(p.particles.size());
  for (const Contact& c : p.contacts) {
    const Particle &a = p.particles[static_cast<std::size_t>(c.i)],
                   &b = p.particles[static_cast<std::size_t>(c.j)];
    const double dx = b.x - a.x, dy = b.y - a.y, d = std::max(std::hypot(dx, dy), 1e-12);
    // The contact point splits the gap between the two surfaces evenly.
    const double t = (a.radius + (d - a.radius - b.radius) / 2) / d;
    ContactPoint cp{a.x + t * dx, a.y + t * dy, c.force / mean_force};
    at[static_cast<std::size_t>(c.i)].push_back(cp);
    at[static_cast<std::size_t>(c.j)].push_back(cp);
  }

  std::vector<float> img(static_cast<std::size_t>(w * h), static_cast<float>(o.background));
  const double phase = std::numbers::pi * o.fringe_scale / 2;
  for (std::size_t i = 0; i < p.particles.size(); ++i) {
    const Particle& q = p.particles[i];
    const double cx = ox + q.x * scale, cy = oy + (p.box[1] - q.y) * scale, r = q.radius * scale;
    const auto x0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(cx - r)));
    const auto x1 = std::min<std::int64_t>(w - 1, static_cast<std::int64_t>(std::ceil(cx + r)));
    const auto y0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(cy - r)));
    const auto y1 = std::min<std::int64_t>(h - 1, static_cast<std::int64_t>(std::ceil(cy + r)));
    for (std::int64_t y = y0; y <= y1; ++y)
      for (std::int64_t x = x0; x <= x1; ++x) {
        const double px = static_cast<double>(x) + 0.5, py = static_cast<double>(y) + 0.5;
        if ((px - cx) * (px - cx) + (py - cy) * (py - cy) > r * r) continue;
        double sigma = 0;
        for (const ContactPoint& c : at[i]) {
          const double dist = std::hypot(px - (ox + c.x * scale), py - (oy + (p.box[1] - c.y) * scale));
          sigma += c.load * o.contact_spread / (dist / r + o.contact_spread);
        }
        const double s = std::sin(phase * sigma);
        img[static_cast<std::size_t>(x + w * y)] = static_cast<float>(o.body + (255 - o.body) * s * s);
      }
  }
  if (o.blur_radius > 0) {
    box_blur(img, w, h, o.blur_radius);
    box_blur(img, w, h, o.blur_radius);
  }
  Rng rng(o.seed);
  Frame f;
  f.width = w;
  f.height = h;
  f.pixels.resize(img.size());
  for (std::size_t k = 0; k < img.size(); ++k) {
    const double v = img[k] + (o.noise > 0 ? o.noise * rng.normal() : 0.0);
    f.pixels[k] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
  }
  return f;
}

}  // namespace forcescape::synthetic
