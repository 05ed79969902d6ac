#include "forcescape/topology/weighted_graph.hpp"

#include <algorithm>
#include <cmath>

namespace forcescape::topology {

std::optional<GraphDefect> find_defect(const WeightedGraph& g) {
  struct Key {
    std::int64_t a, b;
    std::size_t idx;
  };
  std::vector<Key> keys;
  keys.reserve(g.edges.size());
  for (std::size_t i = 0; i < g.edges.size(); ++i) {
    const auto& e = g.edges[i];
    if (!std::isfinite(e.weight)) return GraphDefect{i, "non-finite weight"};
    if (e.weight < 0) return GraphDefect{i, "negative weight"};
    if (e.u < 0 || e.v < 0) return GraphDefect{i, "negative vertex id"};
    if (e.u == e.v) return GraphDefect{i, "self-loop on vertex " + std::to_string(e.u)};
    keys.push_back({std::min(e.u, e.v), std::max(e.u, e.v), i});
  }
  std::sort(keys.begin(), keys.end(), [](const Key& x, const Key& y) {
    return x.a != y.a ? x.a < y.a : x.b != y.b ? x.b < y.b : x.idx < y.idx;
  });
  for (std::size_t i = 1; i < keys.size(); ++i)
    if (keys[i].a == keys[i - 1].a && keys[i].b == keys[i - 1].b)
      return GraphDefect{keys[i].idx, "duplicate edge " + std::to_string(keys[i].a) + "-" +
                                          std::to_string(keys[i].b)};
  return std::nullopt;
}

}  // namespace forcescape::topology
