// Change maps from an optimal matching (change_map.hpp: the attribution rule).
#include "forcescape/topology/change_map.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>

#include "forcescape/common/cancel.hpp"

namespace forcescape::topology {

namespace {

// Calls put(frame, cell, share) for every located share of the matching's pairs, and
// returns the unlocated part. a_pts/b_pts: the dim's points in order (the matching's
// indices).
template <class Put>
double attribute(const std::vector<const PersistencePoint*>& a_pts,
                 const std::vector<const PersistencePoint*>& b_pts, const WassersteinMatching& m,
                 Put put) {
  double unlocated = 0;
  auto point = [&](int frame, const PersistencePoint& p, double share) {
    const bool hb = p.birth_cell >= 0, hd = p.death_cell >= 0;
    if (hb && hd) {
      put(frame, p.birth_cell, 0.5 * share);
      put(frame, p.death_cell, 0.5 * share);
    } else if (hb) {
      put(frame, p.birth_cell, share);
    } else if (hd) {
      put(frame, p.death_cell, share);
    } else {
      unlocated += share;
    }
  };
  std::size_t k = 0;
  for (const auto& pr : m.pairs) {
    if ((++k & 65535u) == 0) common::poll_cancel();  // ~0.2-1 ms of pairs between polls
    const bool ha = pr.a >= 0, hb = pr.b >= 0;
    if ((ha && pr.a >= static_cast<std::int64_t>(a_pts.size())) ||
        (hb && pr.b >= static_cast<std::int64_t>(b_pts.size())) || (!ha && !hb) || pr.a < -1 ||
        pr.b < -1)
      throw std::invalid_argument(
          "change map: the matching's index " + std::to_string(ha ? pr.a : pr.b) +
          " is not a point of the diagrams' dimension (a matching of other diagrams?)");
    if (!(pr.cost > 0)) continue;
    const double share = ha && hb ? 0.5 * pr.cost : pr.cost;
    if (ha) point(0, *a_pts[pr.a], share);
    if (hb) point(1, *b_pts[pr.b], share);
  }
  return unlocated;
}

std::vector<const PersistencePoint*> of_dim(const Diagram& d, int dim) {
  std::vector<const PersistencePoint*> out;
  for (const auto& p : d.points)
    if (p.dim == dim) out.push_back(&p);
  return out;
}

// The (key, cost) parts summed per key in key order, each positive sum handed to
// emit(key, sum). Stable: equal keys are summed in the matching's order (fixed bits).
template <class Key, class Emit>
void sum_by_key(std::vector<std::pair<Key, double>>& parts, Emit emit) {
  std::stable_sort(parts.begin(), parts.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
  for (std::size_t i = 0; i < parts.size();) {
    double s = 0;
    std::size_t j = i;
    for (; j < parts.size() && parts[j].first == parts[i].first; ++j) s += parts[j].second;
    if (s > 0) emit(parts[i].first, s);
    i = j;
  }
}

}  // namespace

double ImageChangeMap::mass() const {
  double s = unlocated;
  for (const auto& p : pixels) s += p.cost;
  return s;
}

double GraphChangeMap::mass() const {
  double s = unlocated;
  for (const auto& c : contacts) s += c.cost;
  return s;
}

ImageChangeMap image_change_map(const Diagram& a, const Diagram& b, int dim,
                                const WassersteinMatching& m) {
  for (const Diagram* d : {&a, &b})
    if (d->cell_kind != CellKind::grid)
      throw std::invalid_argument("image change map: a diagram without pixel locations (not from an image)");
  if (a.shape != b.shape)
    throw std::invalid_argument("image change map: the two frames have different sizes");
  if (a.shape[2] > 1)
    throw std::invalid_argument("image change map: 3D grids are not supported (2D images only)");
  ImageChangeMap out;
  out.width = a.shape[0];
  out.height = a.shape[1];
  const std::int64_t n = out.width * out.height;
  std::vector<std::pair<std::int64_t, double>> parts;
  parts.reserve(2 * m.pairs.size());
  out.unlocated = attribute(of_dim(a, dim), of_dim(b, dim), m, [&](int, std::int64_t cell, double c) {
    if (cell >= n)
      throw std::invalid_argument("image change map: a cell index " + std::to_string(cell) +
                                  " outside the " + std::to_string(out.width) + "x" +
                                  std::to_string(out.height) + " image");
    parts.emplace_back(cell, c);
  });
  sum_by_key(parts, [&](std::int64_t cell, double s) { out.pixels.push_back({cell % out.width, cell / out.width, s}); });
  out.total = m.total_cost;
  return out;
}

ChangeRaster coarse_raster(const ImageChangeMap& map, std::int64_t block) {
  if (block < 1) throw std::invalid_argument("change raster: the block size must be >= 1 pixel");
  ChangeRaster r;
  r.block = block;
  r.nx = (map.width + block - 1) / block;
  r.ny = (map.height + block - 1) / block;
  r.cost.assign(static_cast<std::size_t>(r.nx * r.ny), 0.0);
  for (const auto& p : map.pixels) r.cost[static_cast<std::size_t>(p.x / block + r.nx * (p.y / block))] += p.cost;
  return r;
}

GraphChangeMap graph_change_map(const Diagram& a, const Diagram& b, int dim,
                                const WassersteinMatching& m) {
  for (const Diagram* d : {&a, &b})
    if (d->cell_kind != CellKind::graph_edge)
      throw std::invalid_argument("graph change map: a diagram without contact locations (not from a graph)");
  GraphChangeMap out;
  std::vector<std::pair<std::pair<int, std::int64_t>, double>> parts;
  parts.reserve(2 * m.pairs.size());
  out.unlocated = attribute(of_dim(a, dim), of_dim(b, dim), m, [&](int f, std::int64_t cell, double c) {
    parts.push_back({{f, cell}, c});
  });
  sum_by_key(parts, [&](const std::pair<int, std::int64_t>& fc, double s) { out.contacts.push_back({fc.first, fc.second, s}); });
  out.total = m.total_cost;
  return out;
}

namespace {
const WeightedEdge& edge_of(const ContactCost& c, const WeightedGraph& ga, const WeightedGraph& gb) {
  const auto& g = c.frame == 0 ? ga : gb;
  if (c.contact < 0 || c.contact >= static_cast<std::int64_t>(g.edges.size()))
    throw std::invalid_argument("change map: contact " + std::to_string(c.contact) + " of frame " +
                                std::to_string(c.frame) + " is not an edge of that frame's graph");
  return g.edges[static_cast<std::size_t>(c.contact)];
}
}  // namespace

std::vector<PairCost> contact_pair_costs(const GraphChangeMap& map, const WeightedGraph& ga,
                                         const WeightedGraph& gb) {
  std::map<std::pair<std::int64_t, std::int64_t>, double> acc;
  for (const auto& c : map.contacts) {
    const auto& e = edge_of(c, ga, gb);
    acc[{std::min(e.u, e.v), std::max(e.u, e.v)}] += c.cost;
  }
  std::vector<PairCost> out;
  out.reserve(acc.size());
  for (const auto& [k, v] : acc) out.push_back({k.first, k.second, v});
  return out;
}

std::vector<std::pair<std::int64_t, double>> particle_costs(const GraphChangeMap& map,
                                                            const WeightedGraph& ga,
                                                            const WeightedGraph& gb) {
  std::map<std::int64_t, double> acc;
  for (const auto& c : map.contacts) {
    const auto& e = edge_of(c, ga, gb);
    acc[e.u] += 0.5 * c.cost;
    acc[e.v] += 0.5 * c.cost;
  }
  return {acc.begin(), acc.end()};
}

}  // namespace forcescape::topology
