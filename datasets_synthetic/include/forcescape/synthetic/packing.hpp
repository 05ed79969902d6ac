// Synthetic granular packings with known contacts and forces: inputs for tests,
// benchmarks and the demo.
//
// Recipe (deterministic for a seed): lattice sites (hexagonal in 2D, FCC in 3D) with a
// fraction of vacancies, positions jittered, bidisperse radii (the thesis' photoelastic
// disks and DEM runs are bidisperse) scaled to a target packing fraction above jamming,
// then a few sweeps of steepest descent on a harmonic overlap energy inside a walled box.
// Contacts are the pairs whose surface gap is below a tolerance; their graph is
// planar-like with many triangles in 2D and has triangles and tetrahedra in 3D.
#pragma once
#include <cstdint>
#include <vector>

#include "forcescape/topology/weighted_graph.hpp"

namespace forcescape::synthetic {

struct Particle {
  double x = 0, y = 0, z = 0;  // z = 0 in 2D
  double radius = 0;
};

struct Contact {
  std::int64_t i = 0, j = 0;  // particle indices, i < j
  double gap = 0;             // surface gap: distance - (r_i + r_j); negative = overlap
  double force = 0;           // normal force magnitude, > 0
};

struct Packing {
  int dim = 2;
  double box[3] = {0, 0, 0};  // particles live in [0, box[k]]
  std::vector<Particle> particles;
  std::vector<Contact> contacts;  // sorted by (i, j)
};

enum class ForceModel : std::uint8_t {
  overlap,      // f = (tolerance - gap) / mean diameter: linear spring, shifted so a contact
                // at the tolerance still carries a small positive force
  exponential,  // i.i.d. exponential, mean 1 (the measured P(f) ~ exp(-f/<f>)), modulated
                // by a gravity-like depth factor so strong chains gather near the bottom
};

struct PackingOptions {
  std::int64_t n_particles = 2500;
  double size_ratio = 1.4;        // large / small radius
  double small_fraction = 0.5;    // fraction of small particles
  double packing_fraction = 0.0;  // 0: 0.86 in 2D, 0.66 in 3D (above random jamming)
  double vacancy = 0.04;          // fraction of lattice sites left empty
  double jitter = 0.08;           // position noise, in lattice spacings
  int relax_sweeps = 12;          // steepest-descent sweeps on the overlap energy
  double tolerance = 0.02;        // contact if gap < tolerance * mean diameter
  ForceModel force_model = ForceModel::overlap;
  int force_levels = 0;           // > 0: forces quantised to this many levels (heavy ties)
  double aspect = 1.0;            // 2D: the box's width / height (a camera frame: 1.5)
  std::uint64_t seed = 1;
};

// 2D bidisperse disks (hexagonal start). Throws std::invalid_argument on bad options.
Packing disk_packing_2d(const PackingOptions& opt);
// 3D bidisperse spheres (FCC start).
Packing sphere_packing_3d(const PackingOptions& opt);

// The contact network: one edge per contact, ids = particle indices, weight = force.
topology::WeightedGraph contact_graph(const Packing& p);

}  // namespace forcescape::synthetic
