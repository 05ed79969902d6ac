// A straightforward reference for flag_persistence, for the tests only: the engine's
// first algorithm (edges sorted by comparison, every triangle and tetrahedron listed and
// sorted by its edge ranks, boundary columns reduced one by one with clearing of the
// rows of negative simplices), kept to check that the fast engine gives the very same
// diagram, birth/death cells and canonical order included, which GUDHI cannot check.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <iterator>
#include <numeric>
#include <unordered_map>
#include <vector>

#include "forcescape/topology/flag_persistence.hpp"

namespace forcescape::flagref {
using namespace forcescape::topology;
namespace detail {

using Rank = std::uint32_t;
constexpr Rank kNone = 0xFFFFFFFFu;

struct Complex {
  std::vector<std::size_t> edge_index;  // rank -> index into g.edges
  std::vector<double> w;                // rank -> weight
  std::vector<std::array<std::uint32_t, 2>> ends;  // rank -> dense vertices (a < b)
  std::size_t n_vertices = 0;
  // CSR adjacency: neighbours of a (dense, ascending) with the rank of the edge.
  std::vector<std::size_t> adj_start;
  std::vector<std::uint32_t> adj_v;
  std::vector<Rank> adj_e;
};

inline Complex build(const WeightedGraph& g, double floor, bool with_adjacency) {
  Complex c;
  std::vector<std::int64_t> ids;
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < g.edges.size(); ++i) {
    if (g.edges[i].weight < floor) continue;
    kept.push_back(i);
    ids.push_back(g.edges[i].u);
    ids.push_back(g.edges[i].v);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  c.n_vertices = ids.size();
  auto dense = [&](std::int64_t id) {
    return static_cast<std::uint32_t>(std::lower_bound(ids.begin(), ids.end(), id) - ids.begin());
  };
  std::vector<std::array<std::uint32_t, 2>> ends(g.edges.size());
  for (std::size_t i : kept) {
    std::uint32_t a = dense(g.edges[i].u), b = dense(g.edges[i].v);
    ends[i] = {std::min(a, b), std::max(a, b)};
  }
  std::sort(kept.begin(), kept.end(), [&](std::size_t x, std::size_t y) {
    if (g.edges[x].weight != g.edges[y].weight) return g.edges[x].weight > g.edges[y].weight;
    return ends[x] < ends[y];  // dense order = id order
  });
  const std::size_t m = kept.size();
  c.edge_index = kept;
  c.w.resize(m);
  c.ends.resize(m);
  for (std::size_t r = 0; r < m; ++r) {
    c.w[r] = g.edges[kept[r]].weight + 0.0;
    c.ends[r] = ends[kept[r]];
  }
  if (!with_adjacency) return c;
  // CSR adjacency, each list ascending: filling in lexicographic edge order puts, for
  // every vertex, its smaller neighbours first (ascending), then its larger ones.
  std::vector<Rank> by_ends(m);
  std::iota(by_ends.begin(), by_ends.end(), Rank{0});
  std::sort(by_ends.begin(), by_ends.end(), [&](Rank x, Rank y) { return c.ends[x] < c.ends[y]; });
  c.adj_start.assign(c.n_vertices + 1, 0);
  for (const auto& e : c.ends) {
    ++c.adj_start[e[0] + 1];
    ++c.adj_start[e[1] + 1];
  }
  for (std::size_t v = 0; v < c.n_vertices; ++v) c.adj_start[v + 1] += c.adj_start[v];
  c.adj_v.resize(2 * m);
  c.adj_e.resize(2 * m);
  std::vector<std::size_t> fill(c.adj_start.begin(), c.adj_start.end() - 1);
  for (Rank r : by_ends) {
    auto [a, b] = c.ends[r];
    c.adj_v[fill[a]] = b;
    c.adj_e[fill[a]++] = r;
    c.adj_v[fill[b]] = a;
    c.adj_e[fill[b]++] = r;
  }
  return c;
}

inline std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

// dim 0 by Kruskal. Marks negative edges; appends dim-0 points.
inline void dim0(const Complex& c, double floor, bool emit, std::vector<bool>& negative,
          std::vector<PersistencePoint>& out) {
  const std::size_t m = c.w.size();
  std::vector<std::uint32_t> parent(c.n_vertices);
  std::iota(parent.begin(), parent.end(), 0u);
  std::vector<Rank> birth(c.n_vertices, kNone);  // rank of the edge a vertex entered with
  negative.assign(m, false);
  for (Rank r = 0; r < m; ++r) {
    auto [a, b] = c.ends[r];
    if (birth[a] == kNone) birth[a] = r;
    if (birth[b] == kNone) birth[b] = r;
    std::uint32_t ra = find_root(parent, a), rb = find_root(parent, b);
    if (ra == rb) continue;
    negative[r] = true;
    // Roots carry their component's birth edge; the younger (later) one dies.
    std::uint32_t young = birth[ra] > birth[rb] || (birth[ra] == birth[rb] && ra > rb) ? ra : rb;
    std::uint32_t old = young == ra ? rb : ra;
    if (emit && c.w[birth[young]] > c.w[r])
      out.push_back({c.w[birth[young]], c.w[r], static_cast<std::int64_t>(c.edge_index[birth[young]]),
                     static_cast<std::int64_t>(c.edge_index[r]), 0, false});
    parent[young] = old;
  }
  if (!emit) return;
  for (std::uint32_t v = 0; v < c.n_vertices; ++v)
    if (parent[v] == v && c.w[birth[v]] > floor)
      out.push_back({c.w[birth[v]], floor, static_cast<std::int64_t>(c.edge_index[birth[v]]), -1, 0,
                     true});
}

// Symmetric difference of two ascending columns.
inline void add_column(std::vector<Rank>& col, const std::vector<Rank>& other, std::vector<Rank>& tmp) {
  tmp.clear();
  std::set_symmetric_difference(col.begin(), col.end(), other.begin(), other.end(),
                                std::back_inserter(tmp));
  col.swap(tmp);
}

// Reduces columns (each: ascending row ranks; rows with keep_row false already removed)
// in order. Returns pivot_of_row: the column that claimed each row, or kNone.
// zero_col[j] is set for columns that reduce to zero.
inline std::vector<Rank> reduce(std::vector<std::vector<Rank>>& cols, std::size_t n_rows,
                         std::vector<bool>& zero_col) {
  std::vector<Rank> pivot_of_row(n_rows, kNone);
  zero_col.assign(cols.size(), false);
  std::vector<Rank> tmp;
  for (std::size_t j = 0; j < cols.size(); ++j) {
    auto& col = cols[j];
    while (!col.empty()) {
      Rank low = col.back();
      Rank k = pivot_of_row[low];
      if (k == kNone) {
        pivot_of_row[low] = static_cast<Rank>(j);
        break;
      }
      add_column(col, cols[k], tmp);
    }
    if (col.empty()) zero_col[j] = true;
  }
  return pivot_of_row;
}

struct Triangle {
  std::array<Rank, 3> e;  // edge ranks, descending (e[0] = last edge = the value)
  std::array<std::uint32_t, 3> v;  // dense vertices ascending
};

inline std::vector<Triangle> triangles(const Complex& c) {
  std::vector<Triangle> tris;
  for (std::uint32_t a = 0; a < c.n_vertices; ++a) {
    for (std::size_t i = c.adj_start[a]; i < c.adj_start[a + 1]; ++i) {
      std::uint32_t b = c.adj_v[i];
      if (b <= a) continue;
      // Common neighbours c > b of a and b, by merging the two sorted lists.
      std::size_t p = i + 1, q = c.adj_start[b];
      const std::size_t pe = c.adj_start[a + 1], qe = c.adj_start[b + 1];
      while (q < qe && c.adj_v[q] <= b) ++q;
      while (p < pe && q < qe) {
        if (c.adj_v[p] < c.adj_v[q]) {
          ++p;
        } else if (c.adj_v[p] > c.adj_v[q]) {
          ++q;
        } else {
          std::array<Rank, 3> e{c.adj_e[i], c.adj_e[p], c.adj_e[q]};
          std::sort(e.begin(), e.end(), std::greater<>());
          tris.push_back({e, {a, b, c.adj_v[p]}});
          ++p;
          ++q;
        }
      }
    }
  }
  std::sort(tris.begin(), tris.end(), [](const Triangle& x, const Triangle& y) { return x.e < y.e; });
  return tris;
}

}  // namespace detail

// Valid graphs only (no defect), dims up to 2, finite floor.
inline Diagram flag_persistence(const WeightedGraph& g, const FlagOptions& opt) {
  using namespace detail;
  Diagram dg;
  dg.cell_kind = CellKind::graph_edge;
  dg.floor = opt.floor;
  if (opt.dims.empty()) return dg;
  const Complex c = build(g, opt.floor, opt.dims.has(1) || opt.dims.has(2));
  const std::size_t m = c.w.size();
  auto& out = dg.points;

  std::vector<bool> negative_edge;
  dim0(c, opt.floor, opt.dims.has(0), negative_edge, out);
  if (!opt.dims.has(1) && !opt.dims.has(2)) {
    dg.canonicalize();
    return dg;
  }

  // dim 1: triangle columns over positive edges.
  const std::vector<Triangle> tris = triangles(c);
  std::vector<std::vector<Rank>> cols(tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t) {
    for (int k = 2; k >= 0; --k)
      if (!negative_edge[tris[t].e[k]]) cols[t].push_back(tris[t].e[k]);
  }
  std::vector<bool> zero_tri;
  const std::vector<Rank> tri_of_edge = reduce(cols, m, zero_tri);
  if (opt.dims.has(1)) {
    for (Rank r = 0; r < m; ++r) {
      if (negative_edge[r]) continue;
      const Rank t = tri_of_edge[r];
      const auto ei = static_cast<std::int64_t>(c.edge_index[r]);
      if (t == kNone) {
        if (c.w[r] > opt.floor) out.push_back({c.w[r], opt.floor, ei, -1, 1, true});
      } else {
        const Rank last = tris[t].e[0];
        if (c.w[r] > c.w[last])
          out.push_back({c.w[r], c.w[last], ei, static_cast<std::int64_t>(c.edge_index[last]), 1, false});
      }
    }
  }

  if (opt.dims.has(2)) {
    // Triangle lookup by vertex triple; tetrahedra from common neighbours of a triangle.
    struct Hash {
      std::size_t operator()(const std::array<std::uint32_t, 3>& v) const {
        std::uint64_t h = v[0];
        h = h * 0x9E3779B97F4A7C15ull ^ v[1];
        h = h * 0x9E3779B97F4A7C15ull ^ v[2];
        return static_cast<std::size_t>(h ^ (h >> 29));
      }
    };
    std::unordered_map<std::array<std::uint32_t, 3>, Rank, Hash> tri_rank;
    tri_rank.reserve(tris.size() * 2);
    for (std::size_t t = 0; t < tris.size(); ++t) tri_rank[tris[t].v] = static_cast<Rank>(t);
    auto edge_rank = [&](std::uint32_t a, std::uint32_t b) {
      auto first = c.adj_v.begin() + static_cast<std::ptrdiff_t>(c.adj_start[a]);
      auto last = c.adj_v.begin() + static_cast<std::ptrdiff_t>(c.adj_start[a + 1]);
      auto it = std::lower_bound(first, last, b);
      return c.adj_e[static_cast<std::size_t>(it - c.adj_v.begin())];
    };
    struct Tet {
      std::array<Rank, 6> e;  // descending edge ranks
      std::array<Rank, 4> faces;
    };
    std::vector<Tet> tets;
    for (const Triangle& t : tris) {
      auto [a, b, d] = t.v;
      // Fourth vertices x > d adjacent to a, b and d.
      for (std::size_t i = c.adj_start[d]; i < c.adj_start[d + 1]; ++i) {
        std::uint32_t x = c.adj_v[i];
        if (x <= d) continue;
        auto ia = tri_rank.find({a, b, x});
        if (ia == tri_rank.end()) continue;
        auto ib = tri_rank.find({a, d, x});
        if (ib == tri_rank.end()) continue;
        auto ic = tri_rank.find({b, d, x});
        if (ic == tri_rank.end()) continue;
        Tet tet;
        tet.e = {edge_rank(a, b), edge_rank(a, d), edge_rank(a, x),
                 edge_rank(b, d), edge_rank(b, x), edge_rank(d, x)};
        std::sort(tet.e.begin(), tet.e.end(), std::greater<>());
        tet.faces = {tri_rank[{a, b, d}], ia->second, ib->second, ic->second};
        std::sort(tet.faces.begin(), tet.faces.end());
        tets.push_back(tet);
      }
    }
    std::sort(tets.begin(), tets.end(), [](const Tet& x, const Tet& y) { return x.e < y.e; });
    std::vector<std::vector<Rank>> tcols(tets.size());
    for (std::size_t k = 0; k < tets.size(); ++k)
      for (Rank f : tets[k].faces)
        if (zero_tri[f]) tcols[k].push_back(f);  // only positive triangles carry pivots
    std::vector<bool> zero_tet;
    const std::vector<Rank> tet_of_tri = reduce(tcols, tris.size(), zero_tet);
    for (Rank t = 0; t < tris.size(); ++t) {
      if (!zero_tri[t]) continue;
      const Rank last_e = tris[t].e[0];
      const double b = c.w[last_e];
      const auto bi = static_cast<std::int64_t>(c.edge_index[last_e]);
      const Rank k = tet_of_tri[t];
      if (k == kNone) {
        if (b > opt.floor) out.push_back({b, opt.floor, bi, -1, 2, true});
      } else {
        const Rank d_e = tets[k].e[0];
        if (b > c.w[d_e])
          out.push_back({b, c.w[d_e], bi, static_cast<std::int64_t>(c.edge_index[d_e]), 2, false});
      }
    }
  }
  dg.canonicalize();
  return dg;
}

}  // namespace forcescape::flagref
