// The classical (non-topological) measures of a DEM frame: the thesis' Ch. 2, 4, 5 as
// listed in docs/dem.md. Static measures need one frame; dynamic ones a frame and the next
// frame of the series (frame t to t + dt).
//
// Conventions: all contacts count (wall contacts included) unless stated; force
// magnitudes are those of the ContactNetwork. Virial (Love-Weber) stress
//   sigma_ab = (1/V) sum_c f_a l_b,  f = force on id1, l = x_id1 - x_id2 (minimum image),
// compressive positive, V = box volume (area in 2D); pressure = trace / dimension.
// The kinetic part (1/V) sum m v_a v_b is reported apart (thermo pressures include it).
#pragma once
#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "forcescape/dem/contact_network.hpp"

namespace forcescape::dem {

struct MeasureOptions {
  double mu = 0;                 // Coulomb friction coefficient; 0: sliding is not defined
  double sliding_tolerance = 1e-3;  // sliding: |Ft| >= mu |Fn| (1 - tol)
  int rattler_contacts = 2;      // a rattler has fewer contacts than this
  double density = 1;            // mass = density * volume when the dump has no mass
  bool mass_2d_as_sphere = true; // 2D: LAMMPS gives disks a sphere's mass (4/3 pi r^3)
  Vec3 gravity{0, 0, 0};         // for the gravitational potential energy (-m g.x)
  double kn = 0;                 // elastic energy from overlaps (0: not computed)
  bool hertz = false;            // elastic energy with the Hertzian law
};

struct StaticMeasures {
  std::size_t n_particles = 0, n_contacts = 0, n_wall_contacts = 0;
  double mean_fn = kNaN, mean_ft = kNaN, mean_ft_over_fn = kNaN, median_ft_over_fn = kNaN;
  std::size_t n_tensile = 0;
  double sliding_fraction = kNaN;  // NaN when mu = 0 or no contacts
  double mobile_ratio = kNaN;      // sliding / non-sliding contacts
  double coordination = kNaN;      // 2 M / N, every particle counted
  double z_grains = kNaN;          // (2 M_gg + M_gw) / N_grains when walls are marked
  std::size_t n_rattlers = 0;
  double c_star = kNaN;            // C / (1 - f_r)
  double ke_trans = 0, ke_rot = 0, pe_grav = 0, pe_elastic = kNaN;
  std::array<double, 6> stress{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};  // xx yy zz xy xz yz
  double pressure = kNaN;          // contact (virial) part
  double pressure_kinetic = kNaN;
  double volume_fraction = kNaN;
  double speed_mean = kNaN, speed_std = kNaN;
};

StaticMeasures static_measures(const ContactNetwork& net, const MeasureOptions& opt = {});

// Number of particles with fewer than k contacts.
std::size_t count_rattlers(const ContactNetwork& net, int k);

struct DynamicMeasures {
  double broken_ratio = kNaN;    // contacts of t missing at t + dt, over contacts of t
  double mean_fn_broken = kNaN;  // their mean |Fn| at t
  // Differential force network |f(t+dt) - f(t)| (normal force vectors; a contact present
  // in one frame only counts with 0 in the other): the largest threshold at which the
  // contacts above it connect the two opposite faces.
  double percolation_lr = kNaN;  // x faces
  double percolation_tb = kNaN;  // y faces (z faces in 3D are not reported)
};

// Faces: particles whose surface is within `face_band` (default: the largest diameter)
// of the packing's extent along the axis (min / max of x -+ r over the particles).
// In a periodic direction contacts crossing the boundary are left out (they would join
// the two faces trivially).
DynamicMeasures dynamic_measures(const ContactNetwork& t, const ContactNetwork& next,
                                 double face_band = 0);

// Regional variants: slabs of equal width along an axis of the box; a particle belongs
// to the slab of its centre, a contact to the slab of its midpoint (id1 side image).
struct SlabMeasures {
  std::vector<std::size_t> n_particles, n_contacts;
  std::vector<double> mean_fn, coordination;
  std::vector<std::vector<std::uint32_t>> contacts;  // contact indices per slab
};
SlabMeasures slab_measures(const ContactNetwork& net, int axis, int n_slabs);

}  // namespace forcescape::dem
