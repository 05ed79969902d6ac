// ContactNetwork: one frame of a granular packing as the rest of forcescape sees it:
// particles and the contacts between them, with forces split into normal and
// tangential parts. Built by the importers (LAMMPS/LIGGGHTS dumps, CSV, PeGS2) and by
// contact detection from geometry.
//
// Conventions: every contact is stored once, with id1 < id2 (pairs listed twice are
// merged; when a row is swapped its vectors are negated, because dump vectors act on the
// first-listed particle). Vectors are the force ON particle id1. branch = x_id1 - x_id2
// (minimum image in periodic directions). fn_signed > 0 is repulsive. Contacts are sorted
// by (id1, id2), so frames can be matched by a merge; particles are sorted by id. A
// contact with an external wall (PeGS2 id -1) has j = -1 and no branch vector.
#pragma once
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "forcescape/dem/box.hpp"
#include "forcescape/dem/vec3.hpp"

namespace forcescape::dem {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Particle {
  std::int64_t id = 0;
  int type = 1;
  Vec3 x;
  Vec3 v;      // zero when the dump has no velocities
  Vec3 omega;  // zero when absent
  double radius = kNaN;  // NaN when absent
  double mass = kNaN;    // NaN when absent (measures then use a density)
  bool wall = false;
};

struct Contact {
  std::int64_t id1 = 0, id2 = 0;  // particle ids, id1 < id2 (id2 = -1: external wall)
  std::int32_t i = -1, j = -1;    // indices into ContactNetwork::particles (-1: none)
  Vec3 fn;                        // normal force vector on id1
  Vec3 ft;                        // tangential force vector on id1
  double fn_signed = 0;           // F.n with n from id2 to id1: > 0 repulsive
  double fn_mag = 0;              // |Fn| (|fn column| when the dump gives it)
  double ft_mag = 0;              // |Ft|
  double overlap = kNaN;          // from the dump's delta column, else from geometry
  double area = kNaN;
  Vec3 branch;                    // x_id1 - x_id2, minimum image
  bool wall = false;              // one side is a wall particle or an external wall

  double total_mag() const { return std::sqrt(fn_mag * fn_mag + ft_mag * ft_mag); }
};

// Canonical pair order (id1, id2), the order of ContactNetwork::contacts.
inline bool pair_less(const Contact& a, const Contact& b) {
  return a.id1 != b.id1 ? a.id1 < b.id1 : a.id2 < b.id2;
}

struct ContactNetwork {
  std::int64_t timestep = 0;
  int dimension = 3;  // 2 when all z are equal (LAMMPS 2D writes z = 0)
  Box box;
  std::vector<Particle> particles;
  std::vector<Contact> contacts;
  // Extra contact columns kept by name (for graph weights by a named column):
  // extra_values[c * extra_names.size() + k].
  std::vector<std::string> extra_names;
  std::vector<double> extra_values;
  std::size_t duplicate_rows = 0;  // rows merged because the pair was listed twice

  double extra(std::size_t contact, std::size_t k) const {
    return extra_values[contact * extra_names.size() + k];
  }
};

// How walls are recognised: by particle type or by particle id.
struct WallSpec {
  std::vector<int> types;
  std::vector<std::int64_t> ids;
  bool empty() const { return types.empty() && ids.empty(); }
  bool is_wall(const Particle& p) const;
};

}  // namespace forcescape::dem
