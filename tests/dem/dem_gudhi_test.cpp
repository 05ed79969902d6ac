// Diagrams of DEM force networks against GUDHI on the same graph: Simplex_tree with
// filtration = -weight on edges and -max incident weight on vertices, expanded to the
// flag complex (dim 2 for beta0/beta1, dim 3 for beta2), Persistent_cohomology over Z/2;
// (b, d) maps back to (-b, -d), an infinite death becomes an essential point with
// death = floor 0. Exact multisets of (dim, birth, death) must agree.
#include <iostream>  // GUDHI 3.7 headers use std::cout without including it

#include <gudhi/Persistent_cohomology.h>
#include <gudhi/Simplex_tree.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <tuple>

#include "dem_test_util.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/lammps_import.hpp"
#include "forcescape/topology/flag_persistence.hpp"

namespace forcescape::dem {
namespace {

using Point = std::tuple<int, double, double>;  // dim, birth, death

std::vector<Point> gudhi_points(const topology::WeightedGraph& g, int max_dim) {
  using ST = Gudhi::Simplex_tree<>;
  ST st;
  std::map<std::int64_t, double> vmax;
  for (const auto& e : g.edges) {
    auto u = vmax.emplace(e.u, e.weight).first;
    u->second = std::max(u->second, e.weight);
    auto v = vmax.emplace(e.v, e.weight).first;
    v->second = std::max(v->second, e.weight);
  }
  std::map<std::int64_t, int> dense;
  for (const auto& [id, w] : vmax) {
    const int k = static_cast<int>(dense.size());
    dense[id] = k;
    st.insert_simplex({k}, -w);
  }
  for (const auto& e : g.edges) st.insert_simplex({dense[e.u], dense[e.v]}, -e.weight);
  st.expansion(max_dim + 1);
  st.initialize_filtration();
  // persistence_dim_max = true: without it GUDHI ignores the top dimension of the
  // complex, so the loops of a triangle-free network (dilute frames) would vanish.
  Gudhi::persistent_cohomology::Persistent_cohomology<ST, Gudhi::persistent_cohomology::Field_Zp> pc(st, true);
  pc.init_coefficients(2);
  pc.compute_persistent_cohomology(0.0);
  std::vector<Point> out;
  for (const auto& [sb, sd, coeff] : pc.get_persistent_pairs()) {
    (void)coeff;
    const int dim = st.dimension(sb);
    if (dim > max_dim) continue;
    const double birth = -st.filtration(sb);
    const double death = sd == st.null_simplex() ? 0.0 : -st.filtration(sd);
    if (birth == death) continue;
    out.emplace_back(dim, birth, death);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Point> engine_points(const topology::WeightedGraph& g, int max_dim) {
  topology::FlagOptions fo;
  fo.dims = {};
  for (int d = 0; d <= max_dim; ++d) fo.dims.add(d);
  const topology::Diagram dg = topology::flag_persistence(g, fo);
  std::vector<Point> out;
  for (const auto& p : dg.points) out.emplace_back(p.dim, p.birth, p.death);
  std::sort(out.begin(), out.end());
  return out;
}

void expect_same(const topology::WeightedGraph& g, int max_dim, const std::string& what) {
  const auto a = engine_points(g, max_dim), b = gudhi_points(g, max_dim);
  ASSERT_EQ(a.size(), b.size()) << what;
  std::size_t bad = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a[k] != b[k] && ++bad <= 5)
      ADD_FAILURE() << what << ": engine (" << std::get<0>(a[k]) << "," << std::get<1>(a[k]) << ","
                    << std::get<2>(a[k]) << ") gudhi (" << std::get<0>(b[k]) << "," << std::get<1>(b[k])
                    << "," << std::get<2>(b[k]) << ")";
  EXPECT_EQ(bad, 0u) << what;
}

struct Source {
  std::string name, map;
  std::vector<int> walls;
};

void check_dataset(const Source& s, int max_dim, const std::vector<GraphViewOptions>& views) {
  const std::string dir = test::shared_dem() + "/" + s.name + "/" + s.name;
  ImportOptions opt;
  opt.walls.types = s.walls;
  DumpPairReader r(dir + "_particles.dump", dir + "_contacts.dump", ColumnMap::parse(s.map), opt);
  ContactNetwork net;
  topology::WeightedGraph g;
  int frames = 0;
  while (r.next(net)) {
    ++frames;
    for (std::size_t v = 0; v < views.size(); ++v) {
      graph_view(net, views[v], g);
      expect_same(g, max_dim, s.name + " timestep " + std::to_string(net.timestep) + " view " + std::to_string(v));
    }
  }
  EXPECT_GT(frames, 0);
}

GraphViewOptions view(WeightKind w, bool walls = false) {
  GraphViewOptions o;
  o.weight = w;
  o.exclude_walls = walls;
  return o;
}

TEST(DemGudhi, LammpsShearEveryFrameNormalTangentialWallsExcluded) {
  FORCESCAPE_REQUIRE_SHARED();
  check_dataset({"B_shear", "id1=2,id2=3,fn=5,fnx=6,fny=7,fnz=8,ftx=9,fty=10,ftz=11,ft=12", {3, 4}}, 1,
                {view(WeightKind::normal), view(WeightKind::tangential), view(WeightKind::normal, true)});
}

TEST(DemGudhi, LiggghtsEveryFrameNormalAndTotal) {
  FORCESCAPE_REQUIRE_SHARED();
  check_dataset({"A_mu0p1", "id1=1,id2=2,fnx=7,fny=8,fnz=9,ftx=10,fty=11,ftz=12", {}}, 1,
                {view(WeightKind::normal), view(WeightKind::total)});
}

TEST(DemGudhi, LiggghtsFrictionlessBeta2) {
  FORCESCAPE_REQUIRE_SHARED();
  check_dataset({"A_mu0", "id1=1,id2=2,fnx=7,fny=8,fnz=9,ftx=10,fty=11,ftz=12", {}}, 2,
                {view(WeightKind::normal)});
}

// Ties: integer-valued forces on a random dense packing graph, so the tie order of the
// engine is exercised, with a cutoff that removes part of the network.
TEST(DemGudhi, TiedWeightsWithCutoff) {
  std::mt19937_64 rng(20261213);
  for (int rep = 0; rep < 20; ++rep) {
    ContactNetwork net;
    const int n = 40 + rep * 3;
    for (int k = 0; k < n; ++k) {
      Particle p;
      p.id = 10 * k + 1;
      net.particles.push_back(p);
    }
    std::uniform_int_distribution<int> pick(0, n - 1), w(0, 6);
    for (int e = 0; e < 3 * n; ++e) {
      int a = pick(rng), b = pick(rng);
      if (a == b) continue;
      Contact c;
      c.id1 = net.particles[static_cast<std::size_t>(std::min(a, b))].id;
      c.id2 = net.particles[static_cast<std::size_t>(std::max(a, b))].id;
      c.i = std::min(a, b);
      c.j = std::max(a, b);
      c.fn_mag = w(rng);
      bool dup = false;
      for (const auto& o : net.contacts) dup |= (o.id1 == c.id1 && o.id2 == c.id2);
      if (!dup) net.contacts.push_back(c);
    }
    GraphViewOptions o;
    o.cutoff = rep % 2 ? 2 : 0;
    topology::WeightedGraph g;
    graph_view(net, o, g);
    expect_same(g, 2, "random graph " + std::to_string(rep));
  }
}

}  // namespace
}  // namespace forcescape::dem
