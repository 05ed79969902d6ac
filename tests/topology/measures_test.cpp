// Measures on hand-checked diagrams: total persistence, counts, mean lifespan, TP and
// counts by birth band (the thesis' weak/medium/strong bands), Betti numbers at a
// threshold (alive for death < theta <= birth), cluster size, compensated sums.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "forcescape/topology/measures.hpp"

namespace ft = forcescape::topology;

namespace {

ft::PersistencePoint pt(int dim, double birth, double death, bool essential = false) {
  ft::PersistencePoint p;
  p.dim = dim;
  p.birth = birth;
  p.death = death;
  p.essential = essential;
  return p;
}

// dim 0: an essential class (10 -> floor 0) and (5, 2); dim 1: (4, 1), (2.5, 2), (1, 0.5).
ft::Diagram hand_diagram() {
  ft::Diagram d;
  d.points = {pt(0, 10, 0, true), pt(0, 5, 2), pt(1, 4, 1), pt(1, 2.5, 2), pt(1, 1, 0.5)};
  return d;
}

}  // namespace

TEST(Measures, TotalPersistenceCountsMeanLifespan) {
  const auto d = hand_diagram();
  EXPECT_EQ(ft::total_persistence(d, 0), 13.0);  // essential points included: 10 + 3
  EXPECT_EQ(ft::total_persistence(d, 1), 4.0);   // 3 + 0.5 + 0.5
  EXPECT_EQ(ft::total_persistence(d, 2), 0.0);
  EXPECT_EQ(ft::generator_count(d, 0), 2u);
  EXPECT_EQ(ft::generator_count(d, 1), 3u);
  EXPECT_EQ(ft::generator_count(d, 2), 0u);
  EXPECT_DOUBLE_EQ(ft::mean_lifespan(d, 1), 4.0 / 3.0);
  EXPECT_EQ(ft::mean_lifespan(d, 0), 6.5);
  EXPECT_TRUE(std::isnan(ft::mean_lifespan(d, 2)));
}

TEST(Measures, ByBirthBandThesisBands) {
  const auto d = hand_diagram();
  const std::vector<double> edges{0, 1, 2.5};  // weak [0,1), medium [1,2.5), strong >= 2.5
  const auto b = ft::by_birth_band(d, 1, edges);
  ASSERT_EQ(b.tp.size(), 3u);
  ASSERT_EQ(b.count.size(), 3u);
  // births 4 (strong), 2.5 (strong: the lower edge belongs to the band), 1 (medium)
  EXPECT_EQ(b.count, (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(b.tp, (std::vector<double>{0, 0.5, 3.5}));
  // relative to a reference (the frame's mean force) of 2: [0,2), [2,5), [5,inf)
  const auto r = ft::by_birth_band(d, 1, edges, 2.0);
  EXPECT_EQ(r.count, (std::vector<std::size_t>{1, 2, 0}));
  EXPECT_EQ(r.tp, (std::vector<double>{0.5, 3.5, 0}));
  // births below the first edge are counted in no band
  const std::vector<double> high{1.5, 3};
  const auto h = ft::by_birth_band(d, 1, high);
  EXPECT_EQ(h.count, (std::vector<std::size_t>{1, 1}));
  EXPECT_EQ(h.tp, (std::vector<double>{0.5, 3}));
  const auto z = ft::by_birth_band(d, 0, edges);
  EXPECT_EQ(z.count, (std::vector<std::size_t>{0, 0, 2}));
  EXPECT_EQ(z.tp, (std::vector<double>{0, 0, 13}));
}

TEST(Measures, BettiAtThreshold) {
  const auto d = hand_diagram();
  EXPECT_EQ(ft::betti_at(d, 1, 2.0), 1u);   // (4,1) alive; (2.5,2) dies at 2 (death < theta fails)
  EXPECT_EQ(ft::betti_at(d, 1, 2.5), 2u);   // (4,1) and (2.5,2): theta <= birth
  EXPECT_EQ(ft::betti_at(d, 1, 1.0), 1u);   // (1,0.5) only
  EXPECT_EQ(ft::betti_at(d, 1, 0.75), 1u);
  EXPECT_EQ(ft::betti_at(d, 1, 4.5), 0u);
  EXPECT_EQ(ft::betti_at(d, 0, 0.0), 0u);   // at the floor itself nothing is "alive"
  EXPECT_EQ(ft::betti_at(d, 0, 0.01), 1u);
  EXPECT_EQ(ft::betti_at(d, 0, 3.0), 2u);
  EXPECT_EQ(ft::betti_at(d, 0, 10.0), 1u);
  EXPECT_EQ(ft::betti_at(d, 0, 10.5), 0u);
}

TEST(Measures, ClusterSize) {
  EXPECT_EQ(ft::cluster_size(10, 4), 2.5);
  EXPECT_TRUE(std::isnan(ft::cluster_size(3, 0)));
}

TEST(Measures, CompensatedSums) {
  ft::CompensatedSum s;
  s.add(1e16);
  s.add(1.0);
  s.add(1.0);
  EXPECT_EQ(s.value(), 1e16 + 2);  // naive summation gives 1e16
  ft::CompensatedSum t;
  t.add(1.0);
  t.add(1e100);
  t.add(1.0);
  t.add(-1e100);
  EXPECT_EQ(t.value(), 2.0);
  ft::Diagram d;
  d.points = {pt(0, 1e16, 0, true), pt(0, 1, 0), pt(0, 1, 0)};
  EXPECT_EQ(ft::total_persistence(d, 0), 1e16 + 2);
}
