// Superlevel persistence of the flag (clique) complex of a weighted graph.
//
// Filtration (docs/architecture.md): vertex = max weight of its edges, edge = its weight,
// triangle / tetrahedron = min weight of its edges; strong contacts enter first.
// dim 0 by union-find over edges (Kruskal order); dim 1 and 2 by reduction of the
// boundary matrix with compression of rows that are negative one dimension down and
// apparent pairs, triangles and tetrahedra listed by their last edge in one pass over
// the sorted edges; on dense graphs dim 1 by cohomology with implicit coboundaries
// (no triangle list). Only what dims asks for is built (dims 0: no adjacency, no
// triangles). Thread-safe; each thread keeps its working buffers for the next call
// (roughly 150-250 bytes per edge; graphs over 2M edges release them).
#pragma once
#include "forcescape/topology/diagram.hpp"
#include "forcescape/topology/dim_set.hpp"
#include "forcescape/topology/weighted_graph.hpp"

namespace forcescape::topology {

// How dim 1 is reduced. automatic: by cohomology when dims asks for no dim 2 and the
// graph is dense (flag_is_dense: edges over vertex pairs, counting the vertices that
// have an edge, >= kFlagDenseFraction), else by the boundary pass. The two give the
// same diagram, cells and order included; the choice is only about speed and memory
// (bench/topology/bench_dense --crossover, docs/benchmarks-topology.md: on G(n, p) the
// two take the same time at p = 0.21-0.24 for n = 200-400 and ~0.29 at n = 150, where
// both take milliseconds; the cohomology path wins above, 5-10x at p = 0.4-0.5, and
// loses up to 50x on sparser random graphs).
enum class FlagAlgorithm { automatic, boundary, cohomology };
inline constexpr double kFlagDenseFraction = 0.23;
inline constexpr bool flag_is_dense(double edges, double vertices) {
  return vertices >= 2 && 2 * edges >= kFlagDenseFraction * vertices * (vertices - 1);
}

struct FlagOptions {
  DimSet dims{0, 1};  // up to 2
  double floor = 0;   // edges lighter than the floor never enter
  FlagAlgorithm algorithm = FlagAlgorithm::automatic;  // cohomology: dims <= 1 only
};

// Throws std::invalid_argument if find_defect(g) reports a defect or dims asks for > 2.
// Birth/death cells are indices into g.edges. Ties are broken by (weight desc, min id,
// max id), so results do not depend on the order of g.edges.
Diagram flag_persistence(const WeightedGraph& g, const FlagOptions& opt = {});

}  // namespace forcescape::topology
