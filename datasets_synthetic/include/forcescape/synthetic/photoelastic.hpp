// A photoelastic-like frame renderer: what a polariscope camera sees of a 2D disk
// packing, with known forces behind every bright fringe.
//
// Stress-optic proxy: inside disk i the local stress is
//   sigma(q) = sum over contacts c of i of (f_c / <f>) * s / (|q - x_c| / r_i + s),
// a Flamant-like 1/r decay away from the contact point x_c (s = contact_spread), and the
// transmitted intensity through crossed polarisers is I = I_body + (255 - I_body)
// * sin^2(pi * fringe_scale * sigma / 2): brightness rises near loaded contacts, with
// fringes at high load (the G^2 of the thesis grows with it). Then a box blur (the
// optics) and additive Gaussian noise (the sensor), rounded to 8 bits.
#pragma once
#include <cstdint>
#include <vector>

#include "forcescape/synthetic/packing.hpp"

namespace forcescape::synthetic {

struct PhotoelasticOptions {
  std::int64_t width = 512, height = 512;  // the packing box is fitted and centred
  double fringe_scale = 0.4;     // fringe phase per unit of relative stress
  double contact_spread = 0.15;  // decay length of the stress, in disk radii
  double body = 22;              // grey level of an unloaded disk
  double background = 4;         // grey level between disks
  int blur_radius = 1;           // box blur radius in pixels, applied twice (0: none)
  double noise = 2.5;            // std of the additive Gaussian sensor noise, grey levels
  std::uint64_t seed = 1;
};

struct Frame {
  std::int64_t width = 0, height = 0;  // row-major, x fastest: pixels[x + width * y]
  std::vector<std::uint8_t> pixels;
};

// Renders a 2D packing (Packing::dim == 2; throws std::invalid_argument otherwise or on
// a non-positive size). Image row 0 is the top of the box (largest y).
Frame render_photoelastic(const Packing& p, const PhotoelasticOptions& opt = {});

}  // namespace forcescape::synthetic
