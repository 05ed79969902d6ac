// Edge-list CSV (docs/architecture.md, "File formats"): header "u,v,weight"; u, v non-negative integer ids,
// weight finite >= 0; self-loops and duplicate edges are errors.
#pragma once
#include <string>

#include "forcescape/topology/weighted_graph.hpp"

namespace forcescape::io {

// Throws InputError "<file>:<line>: <what>" on the first bad row or an empty file.
topology::WeightedGraph read_edge_list_csv(const std::string& path);

}  // namespace forcescape::io
