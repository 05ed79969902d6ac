// WeightedGraph: the force network as the engine sees it -- an edge list with
// non-negative finite weights (e.g. normal force magnitudes). Vertex ids are arbitrary
// non-negative integers (particle ids); they need not be dense.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace forcescape::topology {

struct WeightedEdge {
  std::int64_t u = 0;
  std::int64_t v = 0;
  double weight = 0;
};

struct WeightedGraph {
  std::vector<WeightedEdge> edges;
};

// The first problem found, if any: non-finite or negative weight, negative id,
// self-loop, duplicate edge (in either orientation). `edge` is the index into edges.
struct GraphDefect {
  std::size_t edge = 0;
  std::string what;
};
std::optional<GraphDefect> find_defect(const WeightedGraph& g);

}  // namespace forcescape::topology
