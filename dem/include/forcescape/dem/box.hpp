// Box: the simulation box of one frame, as LAMMPS/LIGGGHTS write it in
// "ITEM: BOX BOUNDS". Orthogonal only; periodic directions ("pp") use the minimum image
// convention for branch vectors. Triclinic boxes are rejected by the reader.
#pragma once
#include <array>
#include <cmath>

#include "forcescape/dem/vec3.hpp"

namespace forcescape::dem {

struct Box {
  Vec3 lo{0, 0, 0};
  Vec3 hi{0, 0, 0};
  std::array<bool, 3> periodic{false, false, false};

  double length(int k) const { return hi[k] - lo[k]; }
  // Product of the edge lengths of the first `dimension` axes (area in 2D).
  double volume(int dimension) const {
    double v = 1;
    for (int k = 0; k < dimension; ++k) v *= length(k);
    return v;
  }
  // The shortest periodic image of a difference vector d = a - b.
  Vec3 minimum_image(Vec3 d) const {
    for (int k = 0; k < 3; ++k) {
      if (!periodic[k]) continue;
      const double L = length(k);
      if (L > 0) d[k] -= L * std::round(d[k] / L);
    }
    return d;
  }
};

}  // namespace forcescape::dem
