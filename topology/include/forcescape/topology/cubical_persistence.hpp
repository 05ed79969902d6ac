// Superlevel cubical persistence of 2D and 3D grids.
//
// Pixels as top cells (default; GUDHI's top_dimensional_cells): lower cells take the
// max of their cofaces, so bright regions touching at a corner are connected
// (8-connectivity in 2D, 26 in 3D). Pixels as vertices: higher cells take the min of
// their vertices (4-connectivity in 2D, 6 in 3D).
//
// Algorithms: one sort of the values (counting sort for 8/16-bit input), union-find
// for dim 0, Alexander duality (union-find of the complement with the dual
// connectivity, run in reverse order) for the top dimension, and a reduction with
// clearing and compression for dim 1 of 3D grids.
#pragma once
#include <cstdint>

#include "forcescape/topology/diagram.hpp"
#include "forcescape/topology/dim_set.hpp"

namespace forcescape::topology {

enum class Connectivity : std::uint8_t {
  top_cells,  // pixels are top-dimensional cells: 8-connected (2D), 26-connected (3D)
  vertices,   // pixels are vertices: 4-connected (2D), 6-connected (3D)
};

struct CubicalOptions {
  DimSet dims{0, 1};
  Connectivity connectivity = Connectivity::top_cells;
  double floor = 0;  // values below the floor never enter; classes alive at it are essential
  // Worker threads for one grid. 2D: the frame is cut into min(threads, rows) strips
  // merged exactly at the cuts (0 = every core from 2^16 pixels up, one thread below; an
  // explicit count always cuts, so small grids exercise the merge). 3D: 0 = one per pass
  // (dim 0, the dual pass, the dim-1 reduction side by side) from 2^16 cells up.
  // Results are identical for any value; a pass's exception reaches the caller.
  unsigned threads = 0;
  // Testing aid: the reference engines instead of the fast paths (2D: the plain
  // union-find over all sorted cells instead of the raster scan on strips; 3D top cells:
  // union-find + cubical_h1_3d instead of cubical_3d_top's two sweeps). Identical diagrams.
  bool reference_algorithm = false;
};

// A read-only view of a grid, x fastest: value(x,y,z) = data[x + nx*(y + ny*z)].
// 2D grids have nz = 1.
template <class T>
struct GridView {
  const T* data = nullptr;
  std::int64_t nx = 0, ny = 0, nz = 1;
  std::int64_t size() const { return nx * ny * nz; }
};

// Throws std::invalid_argument on non-finite values or a negative extent. An empty
// grid gives an empty diagram.
Diagram cubical_persistence(GridView<std::uint8_t> grid, const CubicalOptions& opt = {});
Diagram cubical_persistence(GridView<std::uint16_t> grid, const CubicalOptions& opt = {});
Diagram cubical_persistence(GridView<float> grid, const CubicalOptions& opt = {});
Diagram cubical_persistence(GridView<double> grid, const CubicalOptions& opt = {});

}  // namespace forcescape::topology
