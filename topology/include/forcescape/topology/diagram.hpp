// Diagram: a superlevel persistence diagram as a multiset of points (dim, birth, death),
// with birth >= death, plus where each point is born and dies.
//
// Conventions (docs/architecture.md): the filtration runs from +inf down to a floor; a class alive
// at the floor is essential and gets death = floor; zero-lifespan points are dropped.
// Locations: for grids, the linear index (x fastest) of the pixel/voxel whose value is
// the birth (resp. death); for graphs, the index into WeightedGraph::edges of the edge
// whose weight is the birth (resp. death) -- in a flag complex every simplex takes its
// value from an edge. -1 when there is none (an essential point has no death cell).
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace forcescape::topology {

struct PersistencePoint {
  double birth = 0;
  double death = 0;
  std::int64_t birth_cell = -1;
  std::int64_t death_cell = -1;
  std::int32_t dim = 0;
  bool essential = false;

  double lifespan() const { return birth - death; }
  friend bool operator==(const PersistencePoint&, const PersistencePoint&) = default;
};

enum class CellKind : std::uint8_t { none, grid, graph_edge };

struct Diagram {
  std::vector<PersistencePoint> points;
  CellKind cell_kind = CellKind::none;
  std::array<std::int64_t, 3> shape{0, 0, 0};  // grids: nx (fastest), ny, nz
  double floor = 0;

  std::size_t size() const { return points.size(); }
  std::size_t count(int dim) const;
  // Points of one dimension, in canonical order.
  std::vector<PersistencePoint> of_dim(int dim) const;
  // Canonical order: dim asc, birth desc, death desc, birth_cell asc, death_cell asc.
  // Makes output bytes independent of how the computation was scheduled.
  void canonicalize();
};

// Canonical comparison used by Diagram::canonicalize (exposed for tests).
bool canonical_less(const PersistencePoint& a, const PersistencePoint& b);

}  // namespace forcescape::topology
