// Change maps: where the topology changed between two frames.
//
// Input: the two frames' diagrams with their birth/death cells (Diagram::birth_cell,
// death_cell: grids, the linear pixel index x + width * y; graphs, the contact (edge)
// index into that frame's WeightedGraph::edges) and an optimal matching between their
// points of one dimension (wasserstein_matching, same diagrams, same dim, same q).
//
// Attribution rule. A pair's cost c (d_inf(a,b)^q, or (lifespan/2)^q for a point paired
// with the diagonal) is split
//   * between the pair's points: c/2 to a and c/2 to b for a matched pair, all of c to
//     the point for a pair with the diagonal;
//   * within a point: half of its share to its birth cell, half to its death cell. A
//     point with one cell only (an essential point has no death cell) gives its whole
//     share to that cell; a point with none gives it to `unlocated`.
// Why: the L-inf cost is a change of the birth level, of the death level or of both, and
// which of the two attains the max flips under noise when they are close, so the cost is
// not given to the argmax coordinate; a point's distance to the diagonal involves both
// levels equally. Splitting a matched pair evenly between its points makes the map
// symmetric (map(A, B) = map(B, A)). Halves and quarters are exact in binary, so each
// pair's parts add up to its cost exactly, and the map's mass (sum of all entries plus
// `unlocated`) is the matching's total cost = W_q^q up to the rounding of the sum.
//
// Throws std::invalid_argument (one line) when a map cannot be made: diagrams without
// the right locations (cell_kind), grids of different shapes or 3D grids, a matching
// index out of range, a cell outside the grid, a block size < 1.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "forcescape/topology/diagram.hpp"
#include "forcescape/topology/wasserstein.hpp"
#include "forcescape/topology/weighted_graph.hpp"

namespace forcescape::topology {

// Images (2D grids, both frames of the same width x height).
struct PixelCost {
  std::int64_t x = 0, y = 0;  // the pixel: linear index x + width * y
  double cost = 0;
};
struct ImageChangeMap {
  std::int64_t width = 0, height = 0;
  std::vector<PixelCost> pixels;  // sparse: pixels with cost > 0, by linear index
  double unlocated = 0;           // shares of points with no cell (none for cubical diagrams)
  double total = 0;               // the matching's total cost (= W_q^q)
  double mass() const;            // sum of pixels' costs + unlocated
};
ImageChangeMap image_change_map(const Diagram& a, const Diagram& b, int dim,
                                const WassersteinMatching& m);

// The sparse map summed over blocks of block x block pixels (the last row/column of
// blocks may be narrower): cost[bx + nx * by], nx = ceil(width / block), ny likewise.
// unlocated is not in the raster.
struct ChangeRaster {
  std::int64_t block = 1, nx = 0, ny = 0;
  std::vector<double> cost;
};
ChangeRaster coarse_raster(const ImageChangeMap& map, std::int64_t block);

// Graphs. Contact indices are per frame (frame 0 = A's edges, 1 = B's edges).
struct ContactCost {
  int frame = 0;
  std::int64_t contact = 0;
  double cost = 0;
};
struct GraphChangeMap {
  std::vector<ContactCost> contacts;  // cost > 0, by (frame, contact)
  double unlocated = 0;
  double total = 0;
  double mass() const;
};
GraphChangeMap graph_change_map(const Diagram& a, const Diagram& b, int dim,
                                const WassersteinMatching& m);

// Across frames, by particle pair: a contact's cost under its (min id, max id), A's and
// B's entries of the same pair summed; sorted by the pair. Needs the frames' graphs
// (the edge lists the diagrams' cells index).
struct PairCost {
  std::int64_t u = 0, v = 0;  // u < v
  double cost = 0;
};
std::vector<PairCost> contact_pair_costs(const GraphChangeMap& map, const WeightedGraph& ga,
                                         const WeightedGraph& gb);
// Per particle: each contact's cost split evenly between its two particles; sorted by
// id. Sums to the map's contact mass.
std::vector<std::pair<std::int64_t, double>> particle_costs(const GraphChangeMap& map,
                                                            const WeightedGraph& ga,
                                                            const WeightedGraph& gb);

}  // namespace forcescape::topology
