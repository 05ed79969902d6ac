// The photoelastic-like renderer: any size, deterministic, bright near loaded contacts
// and dark between disks; the bundled frame is reproducible from its seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "forcescape/imaging/image_io.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "forcescape/synthetic/photoelastic.hpp"

namespace fs = forcescape::synthetic;

TEST(Photoelastic, SizesDeterminismAndContrast) {
  fs::PackingOptions po;
  po.n_particles = 300;
  const auto p = fs::disk_packing_2d(po);
  for (auto [w, h] : {std::pair<std::int64_t, std::int64_t>{512, 512}, {333, 171}, {1, 1}}) {
    fs::PhotoelasticOptions ro;
    ro.width = w;
    ro.height = h;
    const auto f = fs::render_photoelastic(p, ro);
    ASSERT_EQ(f.width, w);
    ASSERT_EQ(f.height, h);
    ASSERT_EQ(static_cast<std::int64_t>(f.pixels.size()), w * h);
    EXPECT_EQ(f.pixels, fs::render_photoelastic(p, ro).pixels);
  }
  fs::PhotoelasticOptions ro;
  const auto f = fs::render_photoelastic(p, ro);
  const auto [lo, hi] = std::minmax_element(f.pixels.begin(), f.pixels.end());
  EXPECT_LT(*lo, 15);   // gaps between disks are dark
  EXPECT_GT(*hi, 180);  // loaded contacts are bright
  ro.seed = 2;          // a different noise realisation
  EXPECT_NE(f.pixels, fs::render_photoelastic(p, ro).pixels);
}

TEST(Photoelastic, DarkWhereUnloaded) {
  fs::PackingOptions po;
  po.n_particles = 200;
  auto p = fs::disk_packing_2d(po);
  fs::PhotoelasticOptions ro;
  ro.noise = 0;
  ro.blur_radius = 0;
  // mean grey level inside disk k (same mapping as the renderer: fitted, centred, y up)
  auto disk_mean = [&](const fs::Frame& f, std::size_t k) {
    const double scale = std::min(static_cast<double>(f.width) / p.box[0],
                                  static_cast<double>(f.height) / p.box[1]);
    const double ox = (static_cast<double>(f.width) - scale * p.box[0]) / 2;
    const double oy = (static_cast<double>(f.height) - scale * p.box[1]) / 2;
    const auto& q = p.particles[k];
    const double cx = ox + q.x * scale, cy = oy + (p.box[1] - q.y) * scale, r = 0.8 * q.radius * scale;
    double sum = 0;
    int n = 0;
    for (std::int64_t y = 0; y < f.height; ++y)
      for (std::int64_t x = 0; x < f.width; ++x) {
        const double px = static_cast<double>(x) + 0.5, py = static_cast<double>(y) + 0.5;
        if ((px - cx) * (px - cx) + (py - cy) * (py - cy) < r * r) {
          sum += f.pixels[static_cast<std::size_t>(x + f.width * y)];
          ++n;
        }
      }
    return sum / n;
  };
  std::size_t k = 0;  // a well-loaded particle
  double best = 0;
  for (std::size_t i = 0; i < p.particles.size(); ++i) {
    double load = 0;
    for (const auto& c : p.contacts)
      if (c.i == static_cast<std::int64_t>(i) || c.j == static_cast<std::int64_t>(i)) load += c.force;
    if (load > best) best = load, k = i;
  }
  const double loaded = disk_mean(fs::render_photoelastic(p, ro), k);
  for (auto& c : p.contacts)
    if (c.i == static_cast<std::int64_t>(k) || c.j == static_cast<std::int64_t>(k)) c.force *= 1e-3;
  const double unloaded = disk_mean(fs::render_photoelastic(p, ro), k);
  EXPECT_GT(loaded, unloaded + 20);
  EXPECT_NEAR(unloaded, ro.body, 6);  // an unloaded disk shows its body grey
}

TEST(Photoelastic, RejectsBadInput) {
  fs::PackingOptions po;
  po.n_particles = 20;
  EXPECT_THROW(fs::render_photoelastic(fs::sphere_packing_3d(po)), std::invalid_argument);
  fs::PhotoelasticOptions ro;
  ro.width = 0;
  EXPECT_THROW(fs::render_photoelastic(fs::disk_packing_2d(po), ro), std::invalid_argument);
}

TEST(Photoelastic, BundledFrameIsReproducible) {
  // datasets_synthetic/frames/README.md: --size 256 --particles 120 --seed 7
  fs::PackingOptions po;
  po.n_particles = 120;
  po.seed = 7;
  fs::PhotoelasticOptions ro;
  ro.width = ro.height = 256;
  ro.seed = 7;
  const auto f = fs::render_photoelastic(fs::disk_packing_2d(po), ro);
  const auto img = forcescape::imaging::read_grey_image(FORCESCAPE_BUNDLED_FRAME);
  ASSERT_EQ(img.width, 256);
  ASSERT_EQ(img.height, 256);
  ASSERT_EQ(img.bits, 8);
  EXPECT_EQ(img.u8, f.pixels);
}
