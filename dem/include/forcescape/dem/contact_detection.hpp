// Contacts from geometry, for dumps with positions and radii but no contact list:
// neighbour search with a CGAL kd-tree (periodic-aware: ghost images near periodic
// faces, minimum image for branch vectors), forces from overlaps with the thesis' linear
// or Hertzian model (docs/dem.md, "Force models"; the thesis' Appendix A):
//   x = r_i + r_j - |r_ij|, n = unit vector from j to i, m = m_i m_j / (m_i + m_j),
//   linear  F_n = (k_n x - gamma_n m v_n) n,  v_n = (v_i - v_j) . n
//   Hertz   both terms times sqrt(d_i d_j / (d_i + d_j)) sqrt(x).
// From one snapshot there is no tangential spring history (Cundall-Strack xi), so the
// tangential force is 0: only the normal part is recovered. Callers should say so.
#pragma once
#include "forcescape/dem/contact_network.hpp"

namespace forcescape::dem {

enum class ForceModel { linear, hertz };

struct DetectOptions {
  ForceModel model = ForceModel::linear;
  double kn = 1;        // normal stiffness
  double gamma_n = 0;   // normal damping (uses velocities and masses)
  double density = 1;   // mass = density * 4/3 pi r^3 when the dump has no mass
  double skin = 0;      // also keep pairs with surface gap < skin (force 0)
};

// Replaces net.contacts by the detected contacts (sorted by (id1, id2)). Throws
// std::invalid_argument if a particle has no finite radius.
void detect_contacts(ContactNetwork& net, const DetectOptions& opt = {});

}  // namespace forcescape::dem
