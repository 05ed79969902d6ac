// PeGS2 (photoelastic grain solver v2) force solutions as contact networks:
// particle_positions.txt (frame, id, x_px, y_px, r_px, edge) and Adjacency_list.txt
// (frame, id1, id2, tangential_N, normal_N; id2 = -1 is a wall). PeGS2 solves every disk
// on its own, so each particle-particle contact is listed twice, once from each side,
// with two different force estimates: they are merged (mean normal, mean |tangential|).
// Wall contacts get j = -1 and wall = true; they are never graph edges.
#pragma once
#include <string>
#include <vector>

#include "forcescape/dem/contact_network.hpp"

namespace forcescape::dem {

// One network per frame number present in either file, in increasing frame order
// (ContactNetwork::timestep = the PeGS2 frame). Throws io::InputError "<file>:<line>: ..."
// on malformed rows or a contact naming a particle absent from its frame.
std::vector<ContactNetwork> read_pegs2(const std::string& positions, const std::string& adjacency);

}  // namespace forcescape::dem
