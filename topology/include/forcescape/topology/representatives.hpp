// Representative cycles: for chosen points of a diagram, the cells that carry the class.
//
//   images (2D grids)  dim 0: the pixels of the cluster born at the birth pixel, just
//                      before it merges (the pixels earlier than the death pixel in the
//                      filtration order, ties by linear index, connected to the birth
//                      pixel; for an essential class, every pixel at or above the floor
//                      connected to it);
//                      dim 1: the boundary (mod 2) of the hole that the class's death
//                      fills, as edges of the cubical complex: a 1-cycle present from the
//                      birth pixel on, not a boundary before the death pixel, the boundary
//                      of the hole's cells at it.
//   graphs (flag)      dim 0: the contacts and particles of the component born at the
//                      birth contact, just before the death contact;
//                      dim 1: a loop (an even-degree set of contacts) whose latest contact
//                      is the birth contact and that bounds triangles of the complex at the
//                      death level and not before (the reduced boundary column of the
//                      death triangle); an essential loop: the birth contact closed by the
//                      tree path of the earlier contacts.
//
// Built from the input and the diagram's birth/death cells, after the engine ran: the
// engine is not touched and pays nothing when no representative is asked for
// (docs/representatives.md says how this compares to reading them off the engine's own
// reduction, and where a different but equally valid representative may come out).
//
// Throws std::invalid_argument (one line) for a request that cannot be served: a point
// index out of range, a dimension with no representatives here (3D dim 1, graph dim 2),
// a diagram that does not belong to the input (cell kind, shape, a cell out of range or
// not where the input says the class is born or dies).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "forcescape/topology/cubical_persistence.hpp"
#include "forcescape/topology/diagram.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "forcescape/topology/weighted_graph.hpp"

namespace forcescape::topology {

// An edge of the 2D cubical complex: axis 0 joins (x, y) to (x + 1, y), axis 1 joins
// (x, y) to (x, y + 1). Coordinates: with Connectivity::top_cells the pixel corners
// (pixel (x, y) is the square [x, x+1] x [y, y+1], so x <= width, y <= height); with
// Connectivity::vertices the pixels themselves (pixel centres).
struct GridEdge {
  std::int64_t x = 0, y = 0;
  int axis = 0;
  friend bool operator==(const GridEdge&, const GridEdge&) = default;
};

// A square of the 3D cubical complex, normal to `axis` (0 x, 1 y, 2 z), with lower corner
// (x, y, z); coordinates as for GridEdge (voxel corners or voxel centres).
struct GridFace {
  std::int64_t x = 0, y = 0, z = 0;
  int axis = 0;
  friend bool operator==(const GridFace&, const GridFace&) = default;
};

struct ImageRepresentative {
  std::size_t point = 0;              // index into Diagram::points
  int dim = 0;
  std::vector<std::int64_t> pixels;   // dim 0: the cluster (top dim: the hole/void), linear index, ascending
  std::vector<GridEdge> edges;        // 2D dim 1: the cycle, by (y, x, axis); empty otherwise
  std::vector<GridFace> faces;        // 3D dim 2: the void's boundary, by (z, y, x, axis)
};

struct GraphRepresentative {
  std::size_t point = 0;               // index into Diagram::points
  int dim = 0;
  std::vector<std::size_t> contacts;   // indices into WeightedGraph::edges, ascending
  std::vector<std::int64_t> particles; // vertex ids of those contacts, ascending
};

// The indices of the k most persistent points of dimension dim (lifespan desc, then the
// diagram's order, which is canonical after Diagram::canonicalize), at most k.
std::vector<std::size_t> most_persistent(const Diagram& d, int dim, std::size_t k);

// `d` must be the diagram of `grid` with `opt` (its connectivity and floor). 2D grids:
// dims 0 and 1; 3D grids: dims 0 (the cluster, 26- or 6-connected; pixels = voxels,
// linear index x + nx * (y + ny * z)) and 2 (the void's boundary squares; `pixels` = the void).
std::vector<ImageRepresentative> image_representatives(GridView<std::uint8_t> grid, const Diagram& d,
                                                       const CubicalOptions& opt,
                                                       const std::vector<std::size_t>& points);
std::vector<ImageRepresentative> image_representatives(GridView<std::uint16_t> grid, const Diagram& d,
                                                       const CubicalOptions& opt,
                                                       const std::vector<std::size_t>& points);
std::vector<ImageRepresentative> image_representatives(GridView<float> grid, const Diagram& d,
                                                       const CubicalOptions& opt,
                                                       const std::vector<std::size_t>& points);
std::vector<ImageRepresentative> image_representatives(GridView<double> grid, const Diagram& d,
                                                       const CubicalOptions& opt,
                                                       const std::vector<std::size_t>& points);

// `d` must be the diagram of `g` with `opt` (its floor). Dims 0 and 1.
std::vector<GraphRepresentative> graph_representatives(const WeightedGraph& g, const Diagram& d,
                                                       const FlagOptions& opt,
                                                       const std::vector<std::size_t>& points);

}  // namespace forcescape::topology
