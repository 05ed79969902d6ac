// Representative cycles from the input and the diagram's cells (representatives.hpp,
// docs/representatives.md). Grids: breadth-first searches at the stated levels (the
// cluster; the hole filled at death, through Alexander duality); graphs: breadth-first
// search (dim 0), the boundary reduction of the flag complex's triangles up to the
// latest death asked for, uncompressed so that the reduced column is the cycle (dim 1).
#include "forcescape/topology/representatives.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <iterator>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "forcescape/common/cancel.hpp"

namespace forcescape::topology {
namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("representatives: " + what); }

std::string point_name(std::size_t i, const PersistencePoint& p) {
  return "point " + std::to_string(i) + " (dim " + std::to_string(p.dim) + ")";
}

// ---------------------------------------------------------------------------- grids

template <class T>
class GridReps {
 public:
  GridReps(GridView<T> g, const Diagram& d, const CubicalOptions& opt)
      : g_(g), d_(d), nx_(g.nx), ny_(g.ny), nz_(g.nz), n_(g.size()), floor_(opt.floor),
        top_(opt.connectivity == Connectivity::top_cells), mark_(static_cast<std::size_t>(n_), 0) {}

  ImageRepresentative make(std::size_t i) {
    const PersistencePoint& p = d_.points[i];
    if (p.birth_cell < 0 || p.birth_cell >= n_ || (!p.essential && (p.death_cell < 0 || p.death_cell >= n_)))
      bad(point_name(i, p) + ": its cells are not cells of this " + std::to_string(nx_) + "x" +
          std::to_string(ny_) + (nz_ > 1 ? "x" + std::to_string(nz_) : std::string()) + " grid");
    if (static_cast<double>(g_.data[p.birth_cell]) != p.birth ||
        (!p.essential && static_cast<double>(g_.data[p.death_cell]) != p.death))
      bad(point_name(i, p) + ": the values at its cells are not its birth and death: the diagram is not this grid's");
    ImageRepresentative r;
    r.point = i;
    r.dim = p.dim;
    if (p.dim == 0)
      cluster(i, p, r);
    else if ((p.dim == 1 && nz_ == 1) || (p.dim == 2 && nz_ > 1))
      hole(i, p, r);
    else if (nz_ > 1 && p.dim == 1)
      bad(point_name(i, p) + ": representatives of 3D grids are for dims 0 and 2 (not 1) so far");
    else
      bad(point_name(i, p) + ": a 2D grid has no such dimension");
    return r;
  }

 private:
  // Filtration order: value desc, then linear index asc.
  bool earlier(std::int64_t p, std::int64_t q) const {
    const T a = g_.data[p], b = g_.data[q];
    return a > b || (!(a < b) && p < q);
  }
  bool on_border(std::int64_t p) const {
    const std::int64_t x = p % nx_, y = (p / nx_) % ny_, z = p / (nx_ * ny_);
    return x == 0 || y == 0 || x == nx_ - 1 || y == ny_ - 1 || (nz_ > 1 && (z == 0 || z == nz_ - 1));
  }
  // The 8 (4) neighbours in 2D, the 26 (6) in 3D: `eight` = every cell sharing a corner,
  // else those sharing a side.
  template <class F>
  void for_neighbours(std::int64_t p, bool eight, F&& f) const {
    const std::int64_t x = p % nx_, y = (p / nx_) % ny_, z = p / (nx_ * ny_);
    const int zr = nz_ > 1 ? 1 : 0;
    for (int dz = -zr; dz <= zr; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int moved = (dx != 0) + (dy != 0) + (dz != 0);
          if (moved == 0 || (!eight && moved > 1)) continue;
          const std::int64_t qx = x + dx, qy = y + dy, qz = z + dz;
          if (qx < 0 || qy < 0 || qz < 0 || qx >= nx_ || qy >= ny_ || qz >= nz_) continue;
          f(qx + nx_ * (qy + ny_ * qz));
        }
  }
  // The component of `start` in {p : in(p)}; marks stay set (clear_marks).
  template <class In>
  std::vector<std::int64_t> bfs(std::int64_t start, bool eight, In&& in) {
    std::vector<std::int64_t> out{start};
    mark_[static_cast<std::size_t>(start)] = 1;
    for (std::size_t k = 0; k < out.size(); ++k) {
      if ((k & 0xffff) == 0xffff) common::poll_cancel();
      for_neighbours(out[k], eight, [&](std::int64_t q) {
        if (!mark_[static_cast<std::size_t>(q)] && in(q)) {
          mark_[static_cast<std::size_t>(q)] = 1;
          out.push_back(q);
        }
      });
    }
    return out;
  }
  void clear_marks(const std::vector<std::int64_t>& v) {
    for (std::int64_t p : v) mark_[static_cast<std::size_t>(p)] = 0;
  }

  void cluster(std::size_t i, const PersistencePoint& p, ImageRepresentative& r) {
    const std::int64_t b = p.birth_cell, dc = p.death_cell;
    if (!p.essential && !earlier(b, dc)) bad(point_name(i, p) + ": the birth pixel does not come before the death pixel");
    auto c = bfs(b, top_, [&](std::int64_t q) {
      return static_cast<double>(g_.data[q]) >= floor_ && (p.essential || earlier(q, dc));
    });
    clear_marks(c);
    for (std::int64_t q : c)
      if (earlier(q, b)) bad(point_name(i, p) + ": the cluster of its birth pixel is older than it: the diagram is not this grid's");
    std::sort(c.begin(), c.end());
    r.pixels = std::move(c);
  }

  void hole(std::size_t i, const PersistencePoint& p, ImageRepresentative& r) {
    const std::int64_t b = p.birth_cell;
    const bool dual8 = !top_;
    auto later_than_b = [&](std::int64_t q) { return earlier(b, q); };
    std::vector<std::int64_t> h;
    if (!p.essential) {
      const std::int64_t dc = p.death_cell;
      if (!earlier(b, dc)) bad(point_name(i, p) + ": the birth pixel does not come before the death pixel");
      h = bfs(dc, dual8, later_than_b);
      bool adjacent = false, border = false, deepest = true;
      for (std::int64_t q : h) {
        border = border || on_border(q);
        deepest = deepest && !earlier(dc, q);
      }
      for_neighbours(b, dual8, [&](std::int64_t q) { adjacent = adjacent || mark_[static_cast<std::size_t>(q)]; });
      clear_marks(h);
      if (border || !deepest || !adjacent)
        bad(point_name(i, p) + ": no hole closed at its birth pixel is filled at its death pixel: the diagram is not this grid's");
    } else {
      h = essential_hole(i, p, later_than_b);
    }
    if (nz_ > 1) {
      void_faces(h, r);
      std::sort(h.begin(), h.end());
      r.pixels = std::move(h);
      return;
    }
    // the 2-cells whose boundaries add up to the cycle: the hole's pixels (pixels as top
    // cells), or the squares with a corner in the hole (pixels as vertices)
    std::vector<std::int64_t> cells;
    if (top_) {
      cells = h;
    } else {
      for (std::int64_t q : h) {
        const std::int64_t x = q % nx_, y = q / nx_;
        for (std::int64_t sy = y - 1; sy <= y; ++sy)
          for (std::int64_t sx = x - 1; sx <= x; ++sx) cells.push_back(sx + nx_ * sy);
      }
      std::sort(cells.begin(), cells.end());
      cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    }
    const std::int64_t w = top_ ? nx_ + 1 : nx_;
    std::vector<std::int64_t> keys;
    keys.reserve(cells.size() * 4);
    auto key = [w](std::int64_t x, std::int64_t y, int axis) { return ((y * w + x) << 1) | axis; };
    for (std::int64_t c : cells) {
      const std::int64_t x = c % nx_, y = c / nx_;
      keys.push_back(key(x, y, 0));
      keys.push_back(key(x, y + 1, 0));
      keys.push_back(key(x, y, 1));
      keys.push_back(key(x + 1, y, 1));
    }
    std::sort(keys.begin(), keys.end());
    for (std::size_t k = 0; k < keys.size();) {
      std::size_t e = k;
      while (e < keys.size() && keys[e] == keys[k]) ++e;
      if ((e - k) % 2 == 1) {
        const std::int64_t c = keys[k] >> 1;
        r.edges.push_back(GridEdge{c % w, c / w, static_cast<int>(keys[k] & 1)});
      }
      k = e;
    }
    std::sort(h.begin(), h.end());
    r.pixels = std::move(h);
  }

  // 3D: the boundary of the void as squares: of its voxels (voxels as top cells), or of
  // the cubes with a corner in it (voxels as vertices).
  void void_faces(const std::vector<std::int64_t>& h, ImageRepresentative& r) {
    std::vector<std::int64_t> cubes;
    auto xyz = [&](std::int64_t q) { return std::array<std::int64_t, 3>{q % nx_, (q / nx_) % ny_, q / (nx_ * ny_)}; };
    for (std::int64_t q : h) {
      const auto [x, y, z] = xyz(q);
      if (top_) {
        cubes.push_back(q);
        continue;
      }
      for (std::int64_t cz = z - 1; cz <= z; ++cz)
        for (std::int64_t cy = y - 1; cy <= y; ++cy)
          for (std::int64_t cx = x - 1; cx <= x; ++cx) cubes.push_back(cx + nx_ * (cy + ny_ * cz));
    }
    std::sort(cubes.begin(), cubes.end());
    cubes.erase(std::unique(cubes.begin(), cubes.end()), cubes.end());
    const std::int64_t w = top_ ? nx_ + 1 : nx_, hh = top_ ? ny_ + 1 : ny_;
    auto key = [&](std::int64_t x, std::int64_t y, std::int64_t z, int axis) { return ((z * hh + y) * w + x) * 3 + axis; };
    std::vector<std::int64_t> keys;
    keys.reserve(cubes.size() * 6);
    for (std::int64_t c : cubes) {
      const auto [x, y, z] = xyz(c);
      keys.insert(keys.end(), {key(x, y, z, 0), key(x + 1, y, z, 0), key(x, y, z, 1), key(x, y + 1, z, 1),
                               key(x, y, z, 2), key(x, y, z + 1, 2)});
    }
    std::sort(keys.begin(), keys.end());
    for (std::size_t k = 0; k < keys.size();) {
      std::size_t e = k;
      while (e < keys.size() && keys[e] == keys[k]) ++e;
      if ((e - k) % 2 == 1) {
        const std::int64_t c = keys[k] / 3;
        r.faces.push_back(GridFace{c % w, (c / w) % hh, c / (w * hh), static_cast<int>(keys[k] % 3)});
      }
      k = e;
    }
  }

  // An essential hole has no death pixel: the holes split off at the birth pixel are the
  // dual components next to it, but the oldest (the exterior, next to any component that
  // touches the border and to a birth pixel on it; else the one whose deepest
  // pixel comes last); the essential ones among them reach below the floor. The k-th
  // essential point with this birth pixel takes the k-th of those, by deepest pixel.
  template <class In>
  std::vector<std::int64_t> essential_hole(std::size_t i, const PersistencePoint& p, In&& in) {
    const std::int64_t b = p.birth_cell;
    const bool dual8 = !top_;
    struct Comp {
      std::vector<std::int64_t> px;
      std::int64_t deepest;
      bool border;
    };
    std::vector<Comp> comps;
    std::vector<std::int64_t> all;
    for_neighbours(b, dual8, [&](std::int64_t q) {
      if (mark_[static_cast<std::size_t>(q)] || !in(q)) return;
      Comp c{bfs(q, dual8, in), q, false};
      for (std::int64_t x : c.px) {
        c.border = c.border || on_border(x);
        if (earlier(c.deepest, x)) c.deepest = x;
      }
      all.insert(all.end(), c.px.begin(), c.px.end());
      comps.push_back(std::move(c));
    });
    clear_marks(all);
    const bool exterior = on_border(b) || std::any_of(comps.begin(), comps.end(), [](const Comp& c) { return c.border; });
    std::size_t oldest = comps.size();
    if (!exterior)
      for (std::size_t k = 0; k < comps.size(); ++k)
        if (oldest == comps.size() || earlier(comps[oldest].deepest, comps[k].deepest)) oldest = k;
    std::vector<Comp*> ess;
    for (std::size_t k = 0; k < comps.size(); ++k)
      if (!comps[k].border && k != oldest && static_cast<double>(g_.data[comps[k].deepest]) < floor_)
        ess.push_back(&comps[k]);
    std::sort(ess.begin(), ess.end(), [&](const Comp* a, const Comp* c) { return earlier(c->deepest, a->deepest); });
    std::size_t rank = 0;
    for (std::size_t j = 0; j < i; ++j) {
      const auto& o = d_.points[j];
      rank += (o.dim == p.dim && o.essential && o.birth_cell == b);
    }
    if (rank >= ess.size())
      bad(point_name(i, p) + ": no hole closed at its birth pixel outlives the floor: the diagram is not this grid's");
    return std::move(ess[rank]->px);
  }

  GridView<T> g_;
  const Diagram& d_;
  std::int64_t nx_, ny_, nz_, n_;
  double floor_;
  bool top_;
  std::vector<std::uint8_t> mark_;
};

template <class T>
std::vector<ImageRepresentative> image_reps(GridView<T> grid, const Diagram& d, const CubicalOptions& opt,
                                            const std::vector<std::size_t>& points) {
  if (d.cell_kind != CellKind::grid || d.shape[0] != grid.nx || d.shape[1] != grid.ny ||
      std::max<std::int64_t>(d.shape[2], 1) != std::max<std::int64_t>(grid.nz, 1))
    bad("the diagram is not the diagram of this " + std::to_string(grid.nx) + "x" + std::to_string(grid.ny) +
        (grid.nz > 1 ? "x" + std::to_string(grid.nz) : std::string()) + " grid");
  for (std::size_t i : points)
    if (i >= d.points.size())
      bad("point " + std::to_string(i) + " is not in the diagram (" + std::to_string(d.points.size()) + " points)");
  std::vector<ImageRepresentative> out;
  if (points.empty()) return out;
  GridReps<T> reps(grid, d, opt);
  out.reserve(points.size());
  for (std::size_t i : points) {
    common::poll_cancel();
    out.push_back(reps.make(i));
  }
  return out;
}

}  // namespace

std::vector<std::size_t> most_persistent(const Diagram& d, int dim, std::size_t k) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < d.points.size(); ++i)
    if (d.points[i].dim == dim) idx.push_back(i);
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
    return d.points[a].lifespan() > d.points[b].lifespan();
  });
  if (idx.size() > k) idx.resize(k);
  return idx;
}

std::vector<ImageRepresentative> image_representatives(GridView<std::uint8_t> grid, const Diagram& d,
                                                       const CubicalOptions& opt,
                                                       const std::vector<std::size_t>& points) {
  return image_reps(grid, d, opt, points);
}
std::vector<ImageRepresentative> image_representatives(GridView<std::uint16_t> grid, const Diagram& d,
                                                       const CubicalOptions& opt,
                                                       const std::vector<std::size_t>& points) {
  return image_reps(grid, d, opt, points);
}
std::vector<ImageRepresentative> image_representatives(GridView<float> grid, const Diagram& d,
                                                       const CubicalOptions& opt,
                                                       const std::vector<std::size_t>& points) {
  return image_reps(grid, d, opt, points);
}
std::vector<ImageRepresentative> image_representatives(GridView<double> grid, const Diagram& d,
                                                       const CubicalOptions& opt,
                                                       const std::vector<std::size_t>& points) {
  return image_reps(grid, d, opt, points);
}

// ---------------------------------------------------------------------------- graphs

namespace {

// The graph as the engine filters it: the entered edges in the engine's order, each
// edge's rank, the compact vertices and their adjacency by neighbour.
struct GraphFiltration {
  struct Nbr {
    std::size_t v, e;
  };
  const WeightedGraph& g;
  std::vector<std::size_t> order;  // entered edges: weight desc, then (min id, max id)
  std::vector<std::int64_t> rank;  // per edge; -1: lighter than the floor, never enters
  std::vector<std::int64_t> ids;   // vertices of entered edges, ascending id
  std::vector<std::vector<Nbr>> adj;

  std::size_t vid(std::int64_t id) const {
    return static_cast<std::size_t>(std::lower_bound(ids.begin(), ids.end(), id) - ids.begin());
  }
};

// the filtration order of the engine: weight desc, then (min id, max id); edges
// lighter than the floor never enter (rank -1)
void order_edges(const FlagOptions& opt, GraphFiltration& f) {
  const WeightedGraph& g = f.g;
  const std::size_t m = g.edges.size();
  for (std::size_t e = 0; e < m; ++e)
    if (g.edges[e].weight >= opt.floor) f.order.push_back(e);
  auto lo = [&](std::size_t e) { return std::min(g.edges[e].u, g.edges[e].v); };
  auto hi = [&](std::size_t e) { return std::max(g.edges[e].u, g.edges[e].v); };
  std::sort(f.order.begin(), f.order.end(), [&](std::size_t a, std::size_t b) {
    if (g.edges[a].weight != g.edges[b].weight) return g.edges[a].weight > g.edges[b].weight;
    if (lo(a) != lo(b)) return lo(a) < lo(b);
    return hi(a) < hi(b);
  });
  f.rank.assign(m, -1);
  for (std::size_t r = 0; r < f.order.size(); ++r) f.rank[f.order[r]] = static_cast<std::int64_t>(r);
}

// compact vertices (ascending id) and adjacency by neighbour, entered edges only
void build_adjacency(GraphFiltration& f) {
  const WeightedGraph& g = f.g;
  for (std::size_t e : f.order) {
    f.ids.push_back(g.edges[e].u);
    f.ids.push_back(g.edges[e].v);
  }
  std::sort(f.ids.begin(), f.ids.end());
  f.ids.erase(std::unique(f.ids.begin(), f.ids.end()), f.ids.end());
  f.adj.resize(f.ids.size());
  for (std::size_t e : f.order) {
    const std::size_t a = f.vid(g.edges[e].u), b = f.vid(g.edges[e].v);
    f.adj[a].push_back({b, e});
    f.adj[b].push_back({a, e});
  }
  using Nbr = GraphFiltration::Nbr;
  for (auto& l : f.adj) std::sort(l.begin(), l.end(), [](const Nbr& x, const Nbr& y) { return x.v < y.v; });
}

void check_point_cells(const GraphFiltration& f, std::size_t i, const PersistencePoint& p) {
  const std::size_t m = f.g.edges.size();
  auto ok = [&](std::int64_t c, double value) {
    return c >= 0 && static_cast<std::size_t>(c) < m && f.rank[static_cast<std::size_t>(c)] >= 0 &&
           f.g.edges[static_cast<std::size_t>(c)].weight == value;
  };
  if (!ok(p.birth_cell, p.birth) || (!p.essential && !ok(p.death_cell, p.death)))
    bad(point_name(i, p) + ": its cells are not contacts of this graph with its birth and death weights");
  if (!p.essential && f.rank[static_cast<std::size_t>(p.birth_cell)] >= f.rank[static_cast<std::size_t>(p.death_cell)])
    bad(point_name(i, p) + ": its birth contact does not come before its death contact");
}

// The contacts sorted and unique, and their particles.
void finish_representative(const WeightedGraph& g, GraphRepresentative& r) {
  std::sort(r.contacts.begin(), r.contacts.end());
  r.contacts.erase(std::unique(r.contacts.begin(), r.contacts.end()), r.contacts.end());
  for (std::size_t e : r.contacts) {
    r.particles.push_back(g.edges[e].u);
    r.particles.push_back(g.edges[e].v);
  }
  std::sort(r.particles.begin(), r.particles.end());
  r.particles.erase(std::unique(r.particles.begin(), r.particles.end()), r.particles.end());
}

// dim 0: the component of the birth contact among the contacts before the death contact
// (rank < limit). `visited` is all 0 before and after.
void component_representative(const GraphFiltration& f, std::size_t i, const PersistencePoint& p, std::int64_t limit,
                              std::vector<std::uint8_t>& visited, GraphRepresentative& r) {
  const std::size_t bc = static_cast<std::size_t>(p.birth_cell);
  std::vector<std::size_t> seen{f.vid(f.g.edges[bc].u)};
  visited[seen[0]] = 1;
  for (std::size_t q = 0; q < seen.size(); ++q)
    for (const auto& nb : f.adj[seen[q]]) {
      if (f.rank[nb.e] >= limit) continue;
      r.contacts.push_back(nb.e);
      if (!visited[nb.v]) {
        visited[nb.v] = 1;
        seen.push_back(nb.v);
      }
    }
  for (std::size_t v : seen) visited[v] = 0;
  finish_representative(f.g, r);
  for (std::size_t e : r.contacts)
    if (f.rank[e] < f.rank[bc])
      bad(point_name(i, p) + ": the component of its birth contact is older than it: the diagram is not this graph's");
  if (!std::binary_search(r.contacts.begin(), r.contacts.end(), bc))
    bad(point_name(i, p) + ": its birth contact is not in its component: the diagram is not this graph's");
}

// essential dim 1: the birth contact closed by a shortest path of earlier contacts
// (breadth first). `visited` is all 0 before and after.
void essential_loop_representative(const GraphFiltration& f, std::size_t i, const PersistencePoint& p,
                                   std::vector<std::uint8_t>& visited, std::vector<std::size_t>& parent_edge,
                                   GraphRepresentative& r) {
  const std::size_t bc = static_cast<std::size_t>(p.birth_cell);
  const std::size_t a = f.vid(f.g.edges[bc].u), z = f.vid(f.g.edges[bc].v);
  std::vector<std::size_t> seen{a};
  visited[a] = 1;
  for (std::size_t q = 0; q < seen.size() && !visited[z]; ++q)
    for (const auto& nb : f.adj[seen[q]]) {
      if (f.rank[nb.e] >= f.rank[bc] || visited[nb.v]) continue;
      visited[nb.v] = 1;
      parent_edge[nb.v] = nb.e;
      seen.push_back(nb.v);
    }
  const bool closed = visited[z];
  for (std::size_t v : seen) visited[v] = 0;
  if (!closed) bad(point_name(i, p) + ": its birth contact closes no loop: the diagram is not this graph's");
  r.contacts.push_back(bc);
  for (std::size_t v = z; v != a;) {
    const std::size_t e = parent_edge[v];
    r.contacts.push_back(e);
    const std::size_t x = f.vid(f.g.edges[e].u), y = f.vid(f.g.edges[e].v);
    v = (x == v) ? y : x;
  }
  finish_representative(f.g, r);
}

// The finite dim-1 points asked for: per birth-edge rank, the indices k into points.
using LoopRequests = std::unordered_map<std::int64_t, std::vector<std::size_t>>;

// Triangles in the engine's order (last edge rank, apex), reduced left to right up to
// the last death block asked for; columns are edge ranks, descending, uncompressed. A
// column whose low is a requested birth is that loop's representative (its death must
// be this triangle's block).
void reduce_triangles(const GraphFiltration& f, const Diagram& d, const std::vector<std::size_t>& points,
                      LoopRequests& want, std::int64_t last_block, std::vector<GraphRepresentative>& out) {
  const WeightedGraph& g = f.g;
  std::unordered_map<std::int64_t, std::vector<std::int64_t>> by_low;
  std::size_t found = 0, total = 0;
  for (const auto& [b, ks] : want) total += ks.size();
  std::vector<std::int64_t> col, tmp;
  for (std::int64_t r = 0; r <= last_block && found < total; ++r) {
    if ((r & 1023) == 0) common::poll_cancel();
    const std::size_t e = f.order[static_cast<std::size_t>(r)];
    const auto& la = f.adj[f.vid(g.edges[e].u)];
    const auto& lb = f.adj[f.vid(g.edges[e].v)];
    std::size_t x = 0, y = 0;
    while (x < la.size() && y < lb.size()) {
      if (la[x].v < lb[y].v) {
        ++x;
      } else if (lb[y].v < la[x].v) {
        ++y;
      } else {
        const std::int64_t ra = f.rank[la[x].e], rb = f.rank[lb[y].e];
        if (ra < r && rb < r) {
          col = {r, std::max(ra, rb), std::min(ra, rb)};
          while (!col.empty()) {
            auto it = by_low.find(col.front());
            if (it == by_low.end()) break;
            tmp.clear();
            std::set_symmetric_difference(col.begin(), col.end(), it->second.begin(), it->second.end(),
                                          std::back_inserter(tmp), std::greater<>());
            col.swap(tmp);
          }
          if (!col.empty()) {
            const std::int64_t low = col.front();
            auto w = want.find(low);
            if (w != want.end()) {
              for (std::size_t k : w->second) {
                const PersistencePoint& p = d.points[points[k]];
                if (f.rank[static_cast<std::size_t>(p.death_cell)] != r)
                  bad(point_name(points[k], p) +
                      ": its loop is not killed at its death contact: the diagram is not this graph's");
                for (std::int64_t c : col) out[k].contacts.push_back(f.order[static_cast<std::size_t>(c)]);
                finish_representative(g, out[k]);
                ++found;
              }
              want.erase(w);
            }
            by_low.emplace(low, col);
          }
        }
        ++x;
        ++y;
      }
    }
  }
  if (found < total) {
    std::size_t k = points.size();
    for (const auto& [b, ks] : want) k = std::min(k, *std::min_element(ks.begin(), ks.end()));
    bad(point_name(points[k], d.points[points[k]]) +
        ": its loop is not killed at its death contact: the diagram is not this graph's");
  }
}

}  // namespace

// The request checked, the graph in the engine's filtration order; dim 0 and essential
// dim 1 points each by a search, the finite dim 1 points by one triangle reduction.
std::vector<GraphRepresentative> graph_representatives(const WeightedGraph& g, const Diagram& d,
                                                       const FlagOptions& opt,
                                                       const std::vector<std::size_t>& points) {
  std::vector<GraphRepresentative> out;
  for (std::size_t i : points)
    if (i >= d.points.size())
      bad("point " + std::to_string(i) + " is not in the diagram (" + std::to_string(d.points.size()) + " points)");
  if (points.empty()) return out;
  if (d.cell_kind != CellKind::graph_edge) bad("the diagram is not the diagram of a graph");
  if (auto defect = find_defect(g)) bad("edge " + std::to_string(defect->edge) + ": " + defect->what);
  GraphFiltration f{g, {}, {}, {}, {}};
  order_edges(opt, f);
  build_adjacency(f);

  out.resize(points.size());
  LoopRequests want;
  std::int64_t last_block = -1;
  std::vector<std::uint8_t> visited(f.ids.size(), 0);
  std::vector<std::size_t> parent_edge(f.ids.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    const std::size_t i = points[k];
    const PersistencePoint& p = d.points[i];
    check_point_cells(f, i, p);
    GraphRepresentative& r = out[k];
    r.point = i;
    r.dim = p.dim;
    const std::int64_t limit = p.essential ? static_cast<std::int64_t>(f.order.size())
                                           : f.rank[static_cast<std::size_t>(p.death_cell)];
    if (p.dim == 0) {
      component_representative(f, i, p, limit, visited, r);
    } else if (p.dim == 1 && p.essential) {
      essential_loop_representative(f, i, p, visited, parent_edge, r);
    } else if (p.dim == 1) {
      want[f.rank[static_cast<std::size_t>(p.birth_cell)]].push_back(k);
      last_block = std::max(last_block, limit);
    } else {
      bad(point_name(i, p) + ": representatives of graphs are for dims 0 and 1");
    }
  }
  if (want.empty()) return out;
  reduce_triangles(f, d, points, want, last_block, out);
  return out;
}

}  // namespace forcescape::topology
