// The synthetic packings: deterministic for a seed, exactly the size asked for,
// contacts within the tolerance with positive forces, sorted and unique; planar-like
// 2D networks with many triangles, 3D networks with tetrahedra; quantised forces tie.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>

#include "forcescape/synthetic/packing.hpp"
#include "forcescape/topology/weighted_graph.hpp"

namespace fs = forcescape::synthetic;

namespace {

fs::PackingOptions opts(std::int64_t n, std::uint64_t seed) {
  fs::PackingOptions o;
  o.n_particles = n;
  o.seed = seed;
  return o;
}

struct Cliques {
  long triangles = 0, tetrahedra = 0;
};
Cliques cliques(const fs::Packing& p) {
  std::vector<std::set<std::int64_t>> nb(p.particles.size());
  for (const auto& c : p.contacts) nb[c.i].insert(c.j), nb[c.j].insert(c.i);
  Cliques k;
  for (std::size_t i = 0; i < nb.size(); ++i)
    for (auto j : nb[i])
      if (j > static_cast<std::int64_t>(i))
        for (auto l : nb[j])
          if (l > j && nb[i].count(l)) {
            ++k.triangles;
            for (auto m : nb[l])
              if (m > l && nb[i].count(m) && nb[j].count(m)) ++k.tetrahedra;
          }
  return k;
}

void check_contacts(const fs::Packing& p, const fs::PackingOptions& o) {
  double dbar = 0;
  for (const auto& q : p.particles) dbar += 2 * q.radius;
  dbar /= static_cast<double>(p.particles.size());
  for (std::size_t k = 0; k < p.contacts.size(); ++k) {
    const auto& c = p.contacts[k];
    ASSERT_LT(c.i, c.j);
    if (k > 0) {
      const auto& b = p.contacts[k - 1];
      ASSERT_TRUE(b.i < c.i || (b.i == c.i && b.j < c.j)) << "sorted and unique";
    }
    const auto &a = p.particles[static_cast<std::size_t>(c.i)], &b = p.particles[static_cast<std::size_t>(c.j)];
    const double gap = std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                                 (a.z - b.z) * (a.z - b.z)) - a.radius - b.radius;
    EXPECT_NEAR(gap, c.gap, 1e-12);
    EXPECT_LT(c.gap, o.tolerance * dbar);
    EXPECT_GT(c.force, 0);
    EXPECT_TRUE(std::isfinite(c.force));
  }
  for (const auto& q : p.particles) {
    EXPECT_GE(q.x, 0);
    EXPECT_LE(q.x, p.box[0]);
    EXPECT_GE(q.y, 0);
    EXPECT_LE(q.y, p.box[1]);
    if (p.dim == 2) {
      EXPECT_EQ(q.z, 0);
    }
  }
}

}  // namespace

TEST(Packing, Disk2DExactSizeContactsTriangles) {
  for (std::int64_t n : {1, 7, 2500}) {
    const auto o = opts(n, 3);
    const auto p = fs::disk_packing_2d(o);
    EXPECT_EQ(p.dim, 2);
    ASSERT_EQ(static_cast<std::int64_t>(p.particles.size()), n);
    check_contacts(p, o);
    if (n == 2500) {
      const double z = 2.0 * static_cast<double>(p.contacts.size()) / static_cast<double>(n);
      EXPECT_GT(z, 3.0);  // a jammed 2D packing has coordination ~3-4
      EXPECT_LT(z, 6.0);  // and stays planar-like (a triangulation has < 6)
      EXPECT_GT(cliques(p).triangles, 500);
    }
  }
}

TEST(Packing, Sphere3DExactSizeContactsTetrahedra) {
  for (std::int64_t n : {1, 30, 5000}) {
    const auto o = opts(n, 4);
    const auto p = fs::sphere_packing_3d(o);
    EXPECT_EQ(p.dim, 3);
    ASSERT_EQ(static_cast<std::int64_t>(p.particles.size()), n);
    check_contacts(p, o);
    if (n == 5000) {
      const double z = 2.0 * static_cast<double>(p.contacts.size()) / static_cast<double>(n);
      EXPECT_GT(z, 4.5);
      EXPECT_LT(z, 12.0);
      const auto k = cliques(p);
      EXPECT_GT(k.triangles, 2000);
      EXPECT_GT(k.tetrahedra, 100);
    }
  }
}

TEST(Packing, DeterministicForASeedDifferentAcrossSeeds) {
  const auto a = fs::disk_packing_2d(opts(500, 9)), b = fs::disk_packing_2d(opts(500, 9));
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (std::size_t k = 0; k < a.contacts.size(); ++k) {
    EXPECT_EQ(a.contacts[k].i, b.contacts[k].i);
    EXPECT_EQ(a.contacts[k].force, b.contacts[k].force);
  }
  for (std::size_t k = 0; k < a.particles.size(); ++k) EXPECT_EQ(a.particles[k].x, b.particles[k].x);
  const auto c = fs::disk_packing_2d(opts(500, 10));
  EXPECT_NE(a.particles[0].x, c.particles[0].x);
}

TEST(Packing, QuantisedForcesTie) {
  auto o = opts(800, 5);
  o.force_levels = 4;
  for (auto model : {fs::ForceModel::overlap, fs::ForceModel::exponential}) {
    o.force_model = model;
    const auto p = fs::disk_packing_2d(o);
    std::set<double> levels;
    for (const auto& c : p.contacts) levels.insert(c.force);
    EXPECT_LE(levels.size(), 4u);
    EXPECT_GE(levels.size(), 2u);
    for (double f : levels) {
      EXPECT_EQ(f, std::floor(f));
      EXPECT_GE(f, 1);
      EXPECT_LE(f, 4);
    }
  }
}

TEST(Packing, ContactGraphIsValid) {
  const auto p = fs::sphere_packing_3d(opts(400, 6));
  const auto g = fs::contact_graph(p);
  ASSERT_EQ(g.edges.size(), p.contacts.size());
  EXPECT_FALSE(forcescape::topology::find_defect(g).has_value());
  for (std::size_t k = 0; k < g.edges.size(); ++k) EXPECT_EQ(g.edges[k].weight, p.contacts[k].force);
}

TEST(Packing, BadOptionsThrow) {
  auto bad = [](auto mutate) {
    auto o = opts(10, 1);
    mutate(o);
    return o;
  };
  EXPECT_THROW(fs::disk_packing_2d(bad([](auto& o) { o.n_particles = 0; })), std::invalid_argument);
  EXPECT_THROW(fs::disk_packing_2d(bad([](auto& o) { o.size_ratio = 0.5; })), std::invalid_argument);
  EXPECT_THROW(fs::sphere_packing_3d(bad([](auto& o) { o.vacancy = 0.95; })), std::invalid_argument);
  EXPECT_THROW(fs::sphere_packing_3d(bad([](auto& o) { o.packing_fraction = 1.2; })), std::invalid_argument);
  EXPECT_THROW(fs::disk_packing_2d(bad([](auto& o) { o.force_levels = -1; })), std::invalid_argument);
}
