// The GUDHI oracle: superlevel persistence diagrams computed with GUDHI 3.7.1's own
// constructions, for differential tests and benchmarks of the forcescape engine.
//
// GUDHI computes sublevel persistence, so every input value v enters as -v (the
// sublevel set of -f is the superlevel set of f) and every pair (b, d) maps back to
// (-b, -d). The engine's truncation at a floor is then applied to the full diagram:
// a filtration truncated at the floor is a prefix of GUDHI's, so points born below the
// floor are absent, points dying below it (or never) become essential with death =
// floor, and zero-lifespan points are dropped.
//
// Constructions
// - pixels as top cells: Bitmap_cubical_complex from top-dimensional cells (first
//   coordinate fastest, as the engine's GridView);
// - pixels as vertices (4-/6-connectivity; GUDHI 3.7.1 has no vertex-valued cubical
//   complex): a Simplex_tree on the Kuhn (Freudenthal) triangulation of the grid of
//   pixel centres. Every simplex takes the value of the smallest grid cell containing it
//   (the bounding box of its vertices): edges the min of their 2 pixels, the two
//   triangles and the diagonal of a 2x2 block the min of its 4, the 6 tetrahedra and the
//   inner faces of a 2x2x2 block the min of its 8. Each cell's value is then carried by a
//   subdivision of that cell, so every superlevel set has the cubical homotopy type.
// - the same construction on the grid of pixel corners with T-construction values
//   (-max over the pixels whose square contains the cell) gives an independent
//   top-cells oracle, used to validate the Bitmap usage.
// - graphs: Simplex_tree, vertices at -(max incident weight), edges at -weight,
//   expansion(max dim + 1) (cliques take the max of -weight = -min weight), Z/2.
#pragma once
#include <gudhi/Bitmap_cubical_complex.h>
#include <gudhi/Persistent_cohomology.h>
#include <gudhi/Simplex_tree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <ostream>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "forcescape/topology/diagram.hpp"
#include "forcescape/topology/dim_set.hpp"
#include "forcescape/topology/weighted_graph.hpp"

namespace forcescape::oracle {

// One diagram point without locations: what must agree exactly between engines.
struct Point {
  int dim = 0;
  double birth = 0, death = 0;
  bool essential = false;
  friend auto operator<=>(const Point&, const Point&) = default;
};
using Points = std::vector<Point>;  // sorted

inline std::ostream& operator<<(std::ostream& os, const Point& p) {
  return os << "(" << p.dim << ", " << p.birth << ", " << p.death << (p.essential ? ", ess)" : ")");
}

inline Points sorted(Points p) {
  std::sort(p.begin(), p.end());
  return p;
}

inline Points from_diagram(const topology::Diagram& d) {
  Points out;
  out.reserve(d.points.size());
  for (const auto& p : d.points) out.push_back({p.dim, p.birth, p.death, p.essential});
  return sorted(std::move(out));
}

inline Points restrict_dims(const Points& p, topology::DimSet dims) {
  Points out;
  for (const Point& q : p)
    if (dims.has(q.dim)) out.push_back(q);
  return out;
}

// Human-readable difference of two sorted point multisets (empty when equal).
inline std::string diff(const Points& engine, const Points& gudhi, std::size_t max_lines = 12) {
  std::ostringstream os;
  Points only_e, only_g;
  std::set_difference(engine.begin(), engine.end(), gudhi.begin(), gudhi.end(),
                      std::back_inserter(only_e));
  std::set_difference(gudhi.begin(), gudhi.end(), engine.begin(), engine.end(),
                      std::back_inserter(only_g));
  if (only_e.empty() && only_g.empty()) return {};
  os.precision(17);
  os << engine.size() << " engine points vs " << gudhi.size() << " GUDHI points\n";
  std::size_t n = 0;
  for (const Point& p : only_e)
    if (n++ < max_lines) os << "  only in engine: " << p << "\n";
  n = 0;
  for (const Point& p : only_g)
    if (n++ < max_lines) os << "  only in GUDHI:  " << p << "\n";
  return os.str();
}

// (dim, sublevel birth, sublevel death) as GUDHI reports them -> truncated superlevel.
template <class Cohomology>
Points superlevel_points(Cohomology& pcoh, int max_dim, topology::DimSet dims, double floor) {
  Points out;
  for (int dim = 0; dim <= max_dim; ++dim) {
    if (!dims.has(dim)) continue;
    for (const auto& [b, d] : pcoh.intervals_in_dimension(dim)) {
      const double birth = -b;
      double death = std::isinf(d) ? -std::numeric_limits<double>::infinity() : -d;
      if (birth < floor) continue;
      bool essential = false;
      if (death < floor) {
        death = floor;
        essential = true;
      }
      if (birth == death) continue;
      out.push_back({dim, birth, death, essential});
    }
  }
  return sorted(std::move(out));
}

using Bitmap = Gudhi::cubical_complex::Bitmap_cubical_complex<
    Gudhi::cubical_complex::Bitmap_cubical_complex_base<double>>;
using SimplexTree = Gudhi::Simplex_tree<>;
using Field = Gudhi::persistent_cohomology::Field_Zp;

// shape = {nx, ny} or {nx, ny, nz}, x fastest. Values must be finite.
inline Points cubical_top_cells(const std::vector<double>& f, const std::vector<unsigned>& shape,
                                topology::DimSet dims, double floor) {
  std::vector<double> neg(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) neg[i] = -f[i];
  Bitmap b(shape, neg);
  Gudhi::persistent_cohomology::Persistent_cohomology<Bitmap, Field> pcoh(b, true);
  pcoh.init_coefficients(2);
  pcoh.compute_persistent_cohomology(0);
  return superlevel_points(pcoh, static_cast<int>(shape.size()), dims, floor);
}

// Inserts the Kuhn triangulation of a vertex grid of the given shape (up to 3 axes) into
// st; value(lo, hi) gives the filtration value of the grid cell spanned by the
// integer box [lo, hi] (hi - lo in {0,1} per axis). Simplices are inserted by
// increasing dimension so every face already carries its own (smaller) value.
template <class CellValue>
void insert_kuhn_triangulation(SimplexTree& st, const std::array<std::int64_t, 3>& n,
                               CellValue value) {
  using Idx = std::array<std::int64_t, 3>;
  auto id = [&](const Idx& p) { return static_cast<int>(p[0] + n[0] * (p[1] + n[1] * p[2])); };
  std::vector<int> active;
  for (int k = 0; k < 3; ++k)
    if (n[k] > 1) active.push_back(k);
  for (std::int64_t z = 0; z < n[2]; ++z)
    for (std::int64_t y = 0; y < n[1]; ++y)
      for (std::int64_t x = 0; x < n[0]; ++x) {
        Idx p{x, y, z};
        st.insert_simplex({id(p)}, value(p, p));
      }
  const int dmax = static_cast<int>(active.size());
  // Each cube's simplices: chains lo = v0 < v1 < ... < vD along a permutation of axes.
  std::vector<int> perm(active);
  std::vector<Idx> chain(static_cast<std::size_t>(dmax) + 1);
  for (int k = 1; k <= dmax; ++k) {
    for (std::int64_t z = 0; z + (n[2] > 1 ? 1 : 0) < n[2]; ++z)
      for (std::int64_t y = 0; y + (n[1] > 1 ? 1 : 0) < n[1]; ++y)
        for (std::int64_t x = 0; x + (n[0] > 1 ? 1 : 0) < n[0]; ++x) {
          std::sort(perm.begin(), perm.end());
          do {
            chain[0] = {x, y, z};
            for (int s = 0; s < dmax; ++s) {
              chain[s + 1] = chain[s];
              ++chain[s + 1][static_cast<std::size_t>(perm[s])];
            }
            // every (k+1)-subset of the chain is a k-simplex of the triangulation
            std::vector<char> pick(static_cast<std::size_t>(dmax) + 1, 0);
            std::fill(pick.begin(), pick.begin() + k + 1, 1);
            do {
              std::vector<int> simplex;
              Idx lo{n[0], n[1], n[2]}, hi{-1, -1, -1};
              for (std::size_t s = 0; s < pick.size(); ++s) {
                if (!pick[s]) continue;
                simplex.push_back(id(chain[s]));
                for (std::size_t a = 0; a < 3; ++a) {
                  lo[a] = std::min(lo[a], chain[s][a]);
                  hi[a] = std::max(hi[a], chain[s][a]);
                }
              }
              st.insert_simplex_and_subfaces(simplex, value(lo, hi));
            } while (std::prev_permutation(pick.begin(), pick.end()));
          } while (std::next_permutation(perm.begin(), perm.end()));
        }
  }
}

template <class ST>
Points simplex_tree_points(ST& st, topology::DimSet dims, double floor) {
  Gudhi::persistent_cohomology::Persistent_cohomology<ST, Field> pcoh(st, true);
  pcoh.init_coefficients(2);
  pcoh.compute_persistent_cohomology(0);
  return superlevel_points(pcoh, std::max(st.dimension(), 0), dims, floor);
}

inline std::array<std::int64_t, 3> shape3(const std::vector<unsigned>& shape) {
  return {shape[0], shape.size() > 1 ? shape[1] : 1, shape.size() > 2 ? shape[2] : 1};
}

// Pixels as vertices (4-connected in 2D, 6-connected in 3D).
inline Points cubical_vertices(const std::vector<double>& f, const std::vector<unsigned>& shape,
                               topology::DimSet dims, double floor) {
  const auto n = shape3(shape);
  SimplexTree st;
  insert_kuhn_triangulation(st, n, [&](const auto& lo, const auto& hi) {
    double m = std::numeric_limits<double>::infinity();
    for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
        for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
          m = std::min(m, f[static_cast<std::size_t>(x + n[0] * (y + n[1] * z))]);
    return -m;
  });
  return simplex_tree_points(st, dims, floor);
}

// Pixels as top cells through a Simplex_tree (validates cubical_top_cells).
inline Points cubical_top_cells_simplicial(const std::vector<double>& f,
                                           const std::vector<unsigned>& shape,
                                           topology::DimSet dims, double floor) {
  const auto n = shape3(shape);
  std::array<std::int64_t, 3> corners{n[0] + 1, n[1] + 1, shape.size() > 2 ? n[2] + 1 : 1};
  SimplexTree st;
  insert_kuhn_triangulation(st, corners, [&](const auto& lo, const auto& hi) {
    double m = -std::numeric_limits<double>::infinity();
    std::int64_t from[3], to[3];
    for (int a = 0; a < 3; ++a) {
      if (corners[a] == 1) {
        from[a] = to[a] = 0;
        continue;
      }
      from[a] = std::max<std::int64_t>(hi[a] - 1, 0);
      to[a] = std::min<std::int64_t>(lo[a], n[a] - 1);
    }
    for (std::int64_t z = from[2]; z <= to[2]; ++z)
      for (std::int64_t y = from[1]; y <= to[1]; ++y)
        for (std::int64_t x = from[0]; x <= to[0]; ++x)
          m = std::max(m, f[static_cast<std::size_t>(x + n[0] * (y + n[1] * z))]);
    return -m;
  });
  return simplex_tree_points(st, dims, floor);
}

// Builds the flag complex of g as GUDHI users do (insert vertices and edges, expand).
inline void build_flag_simplex_tree(SimplexTree& st, const topology::WeightedGraph& g,
                                    int max_dim) {
  std::map<std::int64_t, int> ids;
  std::vector<double> vmax;
  auto id = [&](std::int64_t v) {
    auto [it, fresh] = ids.emplace(v, static_cast<int>(vmax.size()));
    if (fresh) vmax.push_back(-std::numeric_limits<double>::infinity());
    return it->second;
  };
  std::vector<std::array<int, 2>> e(g.edges.size());
  for (std::size_t i = 0; i < g.edges.size(); ++i) {
    e[i] = {id(g.edges[i].u), id(g.edges[i].v)};
    for (int v : e[i]) vmax[static_cast<std::size_t>(v)] = std::max(vmax[static_cast<std::size_t>(v)], g.edges[i].weight);
  }
  for (std::size_t v = 0; v < vmax.size(); ++v) st.insert_simplex({static_cast<int>(v)}, -vmax[v]);
  for (std::size_t i = 0; i < g.edges.size(); ++i)
    st.insert_simplex({e[i][0], e[i][1]}, -g.edges[i].weight);
  st.expansion(max_dim + 1);
}

inline Points flag(const topology::WeightedGraph& g, topology::DimSet dims, double floor) {
  SimplexTree st;
  build_flag_simplex_tree(st, g, std::max(dims.max_dim(), 0));
  return simplex_tree_points(st, dims, floor);
}

}  // namespace forcescape::oracle
