// Property tests of the engine (no oracle needed), seeded and repeated:
// - beta0 essential count = connected components of the superlevel set at the floor;
// - Betti numbers at thresholds (betti_at) against direct counts: components, and the
//   Euler characteristic sum (-1)^d beta_d(theta) = sum (-1)^k #(k-cells >= theta);
// - invariance: vertex relabelling, edge order and orientation (same points, cells
//   mapped to vertex pairs), input type (uint8/uint16/float/double give the same
//   points, cells included), transposition and flips of images, repeated runs.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <tuple>

#include "forcescape/synthetic/packing.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "forcescape/topology/measures.hpp"
#include "gudhi_oracle.hpp"
#include "test_inputs.hpp"

namespace fo = forcescape::oracle;
namespace ft = forcescape::topology;
namespace fs = forcescape::synthetic;
namespace ti = forcescape::testinputs;
using ft::Connectivity;
using ft::DimSet;

namespace {

// ---- graphs ---------------------------------------------------------------------

struct Adjacency {
  std::map<std::int64_t, std::set<std::int64_t>> nb;
  explicit Adjacency(const ft::WeightedGraph& g, double theta) {
    for (const auto& e : g.edges)
      if (e.weight >= theta) nb[e.u].insert(e.v), nb[e.v].insert(e.u);
  }
};

// Components of the subgraph of edges >= theta; with strict, only those holding an
// edge > theta (components entirely at the floor have zero lifespan).
std::size_t graph_components(const ft::WeightedGraph& g, double theta, bool strict) {
  std::map<std::int64_t, std::int64_t> parent;
  auto find = [&](std::int64_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& e : g.edges)
    if (e.weight >= theta) parent.emplace(e.u, e.u), parent.emplace(e.v, e.v);
  for (const auto& e : g.edges)
    if (e.weight >= theta) parent[find(e.u)] = find(e.v);
  std::set<std::int64_t> roots, above;
  for (auto& [v, p] : parent) roots.insert(find(v));
  for (const auto& e : g.edges)
    if (e.weight > theta) above.insert(find(e.u));
  return strict ? above.size() : roots.size();
}

// Cliques of the flag complex at theta, by size (index k = k-simplices, up to 4).
std::array<long, 5> clique_counts(const ft::WeightedGraph& g, double theta) {
  Adjacency a(g, theta);
  std::array<long, 5> c{};
  c[0] = static_cast<long>(a.nb.size());
  for (auto& [u, nu] : a.nb)
    for (std::int64_t v : nu) {
      if (v <= u) continue;
      ++c[1];
      for (std::int64_t w : a.nb[v]) {
        if (w <= v || !nu.count(w)) continue;
        ++c[2];
        for (std::int64_t x : a.nb[w]) {
          if (x <= w || !nu.count(x) || !a.nb[v].count(x)) continue;
          ++c[3];
          for (std::int64_t y : a.nb[x])
            if (y > x && nu.count(y) && a.nb[v].count(y) && a.nb[w].count(y)) ++c[4];
        }
      }
    }
  return c;
}

std::vector<double> distinct_weights(const ft::WeightedGraph& g) {
  std::set<double> s;
  for (const auto& e : g.edges) s.insert(e.weight);
  return {s.begin(), s.end()};
}

// A point with its cells replaced by the vertex pairs of those edges.
using LocatedPoint = std::tuple<int, double, double, bool, std::int64_t, std::int64_t,
                                std::int64_t, std::int64_t>;
std::vector<LocatedPoint> located(const ft::Diagram& d, const ft::WeightedGraph& g) {
  std::vector<LocatedPoint> out;
  auto ends = [&](std::int64_t cell) -> std::pair<std::int64_t, std::int64_t> {
    if (cell < 0) return {-1, -1};
    const auto& e = g.edges[static_cast<std::size_t>(cell)];
    return {std::min(e.u, e.v), std::max(e.u, e.v)};
  };
  for (const auto& p : d.points) {
    auto [bu, bv] = ends(p.birth_cell);
    auto [du, dv] = ends(p.death_cell);
    out.emplace_back(p.dim, p.birth, p.death, p.essential, bu, bv, du, dv);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<ft::WeightedGraph> property_graphs() {
  std::vector<ft::WeightedGraph> gs;
  ti::Rand r(301);
  for (int k = 0; k < 80; ++k) {
    const auto levels = ti::level_set(r, static_cast<int>(r.range(1, 4)), 0, 9, true);
    gs.push_back(ti::random_graph(r, static_cast<int>(r.range(1, 5)), 16, levels, 0.7));
  }
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    fs::PackingOptions o;
    o.n_particles = 300;
    o.seed = seed;
    o.force_levels = seed % 2 ? 5 : 0;
    gs.push_back(fs::contact_graph(seed <= 2 ? fs::disk_packing_2d(o) : fs::sphere_packing_3d(o)));
  }
  return gs;
}

// ---- grids ----------------------------------------------------------------------

// Euler characteristic of the superlevel set at theta, counting the cells of the
// cubical complex that are present (top cells: a cell is in when any pixel of its
// star is; vertices: when all its pixels are).
long grid_euler(const std::vector<double>& f, std::int64_t nx, std::int64_t ny, double theta,
                Connectivity conn) {
  auto in = [&](std::int64_t x, std::int64_t y) {
    return x >= 0 && y >= 0 && x < nx && y < ny && f[static_cast<std::size_t>(x + nx * y)] >= theta;
  };
  long chi = 0;
  if (conn == Connectivity::vertices) {
    for (std::int64_t y = 0; y < ny; ++y)
      for (std::int64_t x = 0; x < nx; ++x) {
        chi += in(x, y);
        chi -= in(x, y) && in(x + 1, y);
        chi -= in(x, y) && in(x, y + 1);
        chi += in(x, y) && in(x + 1, y) && in(x, y + 1) && in(x + 1, y + 1);
      }
    return chi;
  }
  // corners (x, y) in [0, nx] x [0, ny]; pixel (i, j) spans corners i..i+1, j..j+1
  for (std::int64_t y = 0; y <= ny; ++y)
    for (std::int64_t x = 0; x <= nx; ++x) {
      chi += in(x - 1, y - 1) || in(x, y - 1) || in(x - 1, y) || in(x, y);  // vertex
      chi -= in(x, y - 1) || in(x, y);          // horizontal edge (x,y)-(x+1,y)
      chi -= in(x - 1, y) || in(x, y);          // vertical edge (x,y)-(x,y+1)
      chi += in(x, y);                          // the square
    }
  return chi;
}

std::size_t grid_components(const std::vector<double>& f, std::int64_t nx, std::int64_t ny,
                            double theta, Connectivity conn, bool strict) {
  std::vector<int> seen(f.size(), 0);
  std::size_t count = 0;
  for (std::size_t s = 0; s < f.size(); ++s) {
    if (seen[s] || f[s] < theta) continue;
    bool above = false;
    std::vector<std::size_t> stack{s};
    seen[s] = 1;
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      above = above || f[i] > theta;
      const std::int64_t x = static_cast<std::int64_t>(i) % nx, y = static_cast<std::int64_t>(i) / nx;
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          if ((dx == 0 && dy == 0) || (conn == Connectivity::vertices && dx != 0 && dy != 0)) continue;
          const std::int64_t X = x + dx, Y = y + dy;
          if (X < 0 || Y < 0 || X >= nx || Y >= ny) continue;
          const auto j = static_cast<std::size_t>(X + nx * Y);
          if (!seen[j] && f[j] >= theta) seen[j] = 1, stack.push_back(j);
        }
    }
    count += (above || !strict);
  }
  return count;
}

template <class T>
ft::Diagram grid_diagram(const std::vector<double>& f, std::int64_t nx, std::int64_t ny,
                         const ft::CubicalOptions& opt) {
  std::vector<T> v(f.begin(), f.end());
  return ft::cubical_persistence(ft::GridView<T>{v.data(), nx, ny, 1}, opt);
}

std::size_t essential0(const ft::Diagram& d) {
  return static_cast<std::size_t>(std::count_if(d.points.begin(), d.points.end(), [](const auto& p) {
    return p.dim == 0 && p.essential;
  }));
}

}  // namespace

TEST(GraphProperties, EssentialDim0CountsComponents) {
  ti::Rand r(11);
  for (const auto& g : property_graphs()) {
    const auto w = distinct_weights(g);
    for (double floor : {0.0, w[r.below(w.size())]}) {
      ft::FlagOptions opt;
      opt.dims = {0};
      opt.floor = floor;
      EXPECT_EQ(essential0(ft::flag_persistence(g, opt)), graph_components(g, floor, true));
    }
  }
}

TEST(GraphProperties, BettiAndEulerAtThresholds) {
  int checked = 0;
  for (const auto& g : property_graphs()) {
    ft::FlagOptions opt;
    opt.dims = {0, 1, 2};
    const ft::Diagram d = ft::flag_persistence(g, opt);
    for (double theta : distinct_weights(g)) {
      if (theta <= opt.floor) continue;
      EXPECT_EQ(ft::betti_at(d, 0, theta), graph_components(g, theta, false)) << theta;
      const auto c = clique_counts(g, theta);
      if (c[4] > 0) continue;  // 4-simplices would need beta_3
      const long chi = c[0] - c[1] + c[2] - c[3];
      const long alt = static_cast<long>(ft::betti_at(d, 0, theta)) -
                       static_cast<long>(ft::betti_at(d, 1, theta)) +
                       static_cast<long>(ft::betti_at(d, 2, theta));
      EXPECT_EQ(alt, chi) << "theta " << theta;
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
}

TEST(GraphProperties, InvariantUnderRelabelling) {
  ti::Rand r(12);
  for (const auto& g : property_graphs()) {
    std::map<std::int64_t, std::int64_t> relabel;
    std::set<std::int64_t> used;
    for (const auto& e : g.edges)
      for (std::int64_t v : {e.u, e.v})
        if (!relabel.count(v)) {
          std::int64_t id;
          do id = static_cast<std::int64_t>(r.below(1ull << 40)); while (!used.insert(id).second);
          relabel[v] = id;
        }
    ft::WeightedGraph h = g;
    for (auto& e : h.edges) e.u = relabel[e.u], e.v = relabel[e.v];
    ft::FlagOptions opt;
    opt.dims = {0, 1, 2};
    EXPECT_EQ(fo::from_diagram(ft::flag_persistence(g, opt)), fo::from_diagram(ft::flag_persistence(h, opt)));
  }
}

TEST(GraphProperties, InvariantUnderEdgeOrderAndOrientation) {
  ti::Rand r(13);
  for (const auto& g : property_graphs()) {
    ft::WeightedGraph h = g;
    r.shuffle(h.edges);
    for (auto& e : h.edges)
      if (r.coin(0.5)) std::swap(e.u, e.v);
    for (DimSet dims : {DimSet{0, 1}, DimSet{0, 1, 2}}) {
      ft::FlagOptions opt;
      opt.dims = dims;
      const auto a = ft::flag_persistence(g, opt), b = ft::flag_persistence(h, opt);
      EXPECT_EQ(located(a, g), located(b, h));
    }
  }
}

TEST(GraphProperties, OnlyAskedDimsAndDeterministic) {
  for (const auto& g : property_graphs()) {
    ft::FlagOptions all;
    all.dims = {0, 1, 2};
    const auto d = ft::flag_persistence(g, all);
    for (DimSet dims : {DimSet{0}, DimSet{1}, DimSet{2}, DimSet{0, 2}}) {
      ft::FlagOptions opt;
      opt.dims = dims;
      const auto e = ft::flag_persistence(g, opt);
      for (const auto& p : e.points) EXPECT_TRUE(dims.has(p.dim));
      EXPECT_EQ(fo::from_diagram(e), fo::restrict_dims(fo::from_diagram(d), dims));
    }
    EXPECT_EQ(ft::flag_persistence(g, all).points, d.points);  // same bytes on a rerun
  }
}

TEST(GridProperties, ComponentsBettiEulerAtThresholds) {
  ti::Rand r(21);
  for (int trial = 0; trial < 150; ++trial) {
    const std::int64_t nx = r.range(1, 30), ny = r.range(1, 30);
    const auto levels = ti::level_set(r, static_cast<int>(r.range(2, 5)), 0, 256, true);
    const auto f = ti::random_grid(r, nx, ny, 1, levels);
    for (Connectivity conn : {Connectivity::top_cells, Connectivity::vertices}) {
      ft::CubicalOptions opt;
      opt.connectivity = conn;
      opt.floor = levels[r.below(levels.size())];
      const auto d = grid_diagram<std::uint8_t>(f, nx, ny, opt);
      ASSERT_EQ(essential0(d), grid_components(f, nx, ny, opt.floor, conn, true)) << trial;
      for (double theta : levels) {
        if (theta <= opt.floor) continue;
        ASSERT_EQ(ft::betti_at(d, 0, theta), grid_components(f, nx, ny, theta, conn, false)) << trial;
        const long alt = static_cast<long>(ft::betti_at(d, 0, theta)) -
                         static_cast<long>(ft::betti_at(d, 1, theta));
        ASSERT_EQ(alt, grid_euler(f, nx, ny, theta, conn)) << "trial " << trial << " theta " << theta;
      }
    }
  }
}

TEST(GridProperties, SamePointsForEveryInputType) {
  ti::Rand r(22);
  for (int trial = 0; trial < 60; ++trial) {
    const std::int64_t nx = r.range(1, 25), ny = r.range(1, 25);
    const auto levels = ti::level_set(r, trial % 3 == 0 ? 100 : static_cast<int>(r.range(2, 4)), 0, 256, true);
    const auto f = ti::random_grid(r, nx, ny, 1, levels);
    for (Connectivity conn : {Connectivity::top_cells, Connectivity::vertices}) {
      ft::CubicalOptions opt;
      opt.connectivity = conn;
      opt.floor = trial % 2 ? 0 : levels[0];
      const auto a = grid_diagram<std::uint8_t>(f, nx, ny, opt);
      EXPECT_EQ(a.points, grid_diagram<std::uint16_t>(f, nx, ny, opt).points) << trial;
      EXPECT_EQ(a.points, grid_diagram<float>(f, nx, ny, opt).points) << trial;
      EXPECT_EQ(a.points, grid_diagram<double>(f, nx, ny, opt).points) << trial;
      EXPECT_EQ(a.points, grid_diagram<std::uint8_t>(f, nx, ny, opt).points) << "rerun " << trial;
    }
  }
}

TEST(GridProperties, InvariantUnderTransposeAndFlips) {
  ti::Rand r(23);
  for (int trial = 0; trial < 60; ++trial) {
    const std::int64_t nx = r.range(1, 25), ny = r.range(1, 25);
    const auto levels = ti::level_set(r, static_cast<int>(r.range(2, 4)), 0, 256, true);
    const auto f = ti::random_grid(r, nx, ny, 1, levels);
    std::vector<double> t(f.size()), flip(f.size());
    for (std::int64_t y = 0; y < ny; ++y)
      for (std::int64_t x = 0; x < nx; ++x) {
        t[static_cast<std::size_t>(y + ny * x)] = f[static_cast<std::size_t>(x + nx * y)];
        flip[static_cast<std::size_t>((nx - 1 - x) + nx * y)] = f[static_cast<std::size_t>(x + nx * y)];
      }
    for (Connectivity conn : {Connectivity::top_cells, Connectivity::vertices}) {
      ft::CubicalOptions opt;
      opt.connectivity = conn;
      const auto a = fo::from_diagram(grid_diagram<std::uint8_t>(f, nx, ny, opt));
      EXPECT_EQ(a, fo::from_diagram(grid_diagram<std::uint8_t>(t, ny, nx, opt))) << trial;
      EXPECT_EQ(a, fo::from_diagram(grid_diagram<std::uint8_t>(flip, nx, ny, opt))) << trial;
    }
  }
}

TEST(GridProperties, CellsCarryTheValues) {
  ti::Rand r(24);
  for (int trial = 0; trial < 40; ++trial) {
    const std::int64_t nx = r.range(1, 20), ny = r.range(1, 20);
    const auto levels = ti::level_set(r, static_cast<int>(r.range(2, 6)), 0, 256, true);
    const auto f = ti::random_grid(r, nx, ny, 1, levels);
    for (Connectivity conn : {Connectivity::top_cells, Connectivity::vertices}) {
      ft::CubicalOptions opt;
      opt.connectivity = conn;
      const auto d = grid_diagram<std::uint8_t>(f, nx, ny, opt);
      EXPECT_EQ(d.shape, (std::array<std::int64_t, 3>{nx, ny, 1}));
      for (const auto& p : d.points) {
        ASSERT_GE(p.birth_cell, 0);
        ASSERT_LT(p.birth_cell, nx * ny);
        EXPECT_EQ(f[static_cast<std::size_t>(p.birth_cell)], p.birth);
        if (!p.essential) {
          EXPECT_EQ(f[static_cast<std::size_t>(p.death_cell)], p.death);
        }
      }
    }
  }
}

TEST(DiagramCanonical, OrderAndIdempotence) {
  ft::Diagram d;
  d.points = {{1, 0, 3, 4, 1, false}, {5, 0, 0, -1, 0, true}, {2, 1, 1, 2, 0, false},
              {2, 1, 0, 1, 0, false}, {3, 2, 5, 6, 1, false}};
  d.canonicalize();
  for (std::size_t i = 1; i < d.points.size(); ++i)
    EXPECT_TRUE(ft::canonical_less(d.points[i - 1], d.points[i]) || d.points[i - 1] == d.points[i]);
  EXPECT_EQ(d.points[0].birth, 5);  // dim 0 first, birth descending
  EXPECT_EQ(d.points[1].birth_cell, 0);
  EXPECT_EQ(d.points[2].birth_cell, 1);  // equal (birth, death): birth_cell ascending
  EXPECT_EQ(d.points[3].dim, 1);
  EXPECT_EQ(d.points[3].birth, 3);
  auto before = d.points;
  d.canonicalize();
  EXPECT_EQ(d.points, before);
  EXPECT_EQ(d.count(0), 3u);
  EXPECT_EQ(d.of_dim(1).size(), 2u);
}
