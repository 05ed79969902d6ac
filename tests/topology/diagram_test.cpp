// Diagram::canonicalize (radix sort of the keys + run sorts) against std::sort with the
// canonical comparison, on random diagrams with heavy ties in every field, -0/+0,
// negative and huge values, several dims, essential points and duplicates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "forcescape/topology/diagram.hpp"

namespace ft = forcescape::topology;

namespace {

ft::Diagram random_diagram(std::mt19937_64& rng, std::size_t n, int value_kind) {
  std::uniform_int_distribution<int> level(0, 5), dim(0, 2), cell(-1, 40), coin(0, 1);
  std::uniform_real_distribution<double> real(-1e300, 1e300), unit(0, 1);
  const double specials[] = {0.0, -0.0, 1.0, -1.0, std::numeric_limits<double>::denorm_min(),
                             -std::numeric_limits<double>::denorm_min(), 1e-300, 1e300,
                             std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest()};
  auto value = [&]() -> double {
    switch (value_kind) {
      case 0: return static_cast<double>(level(rng));            // 6 levels: ties everywhere
      case 1: return specials[static_cast<std::size_t>(rng() % 10)];
      case 2: return real(rng);
      default: return unit(rng) < 0.5 ? static_cast<double>(rng() % 300) : unit(rng);
    }
  };
  ft::Diagram d;
  for (std::size_t i = 0; i < n; ++i) {
    ft::PersistencePoint p;
    p.birth = value();
    p.death = value();
    p.dim = dim(rng);
    p.essential = coin(rng) == 1;
    p.birth_cell = cell(rng);
    p.death_cell = cell(rng);
    d.points.push_back(p);
    if (coin(rng) && i + 1 < n) {  // exact duplicates
      d.points.push_back(p);
      ++i;
    }
  }
  return d;
}

TEST(Canonicalize, MatchesComparisonSort) {
  std::mt19937_64 rng(20261213);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = trial < 20 ? static_cast<std::size_t>(trial) : 300 + rng() % 5000;
    ft::Diagram d = random_diagram(rng, n, trial % 4);
    std::vector<ft::PersistencePoint> expect = d.points;
    std::sort(expect.begin(), expect.end(), ft::canonical_less);
    d.canonicalize();
    ASSERT_EQ(d.points.size(), expect.size());
    for (std::size_t i = 0; i < expect.size(); ++i) {
      // -0 and +0 are equal values: compare with ==, and the rest field by field.
      ASSERT_TRUE(!ft::canonical_less(d.points[i], expect[i]) && !ft::canonical_less(expect[i], d.points[i]))
          << "trial " << trial << " position " << i;
      ASSERT_EQ(d.points[i].birth_cell, expect[i].birth_cell);
      ASSERT_EQ(d.points[i].death_cell, expect[i].death_cell);
    }
  }
}

TEST(Canonicalize, IndependentOfInputOrder) {
  std::mt19937_64 rng(7);
  ft::Diagram d = random_diagram(rng, 4000, 0);
  ft::Diagram e = d;
  std::shuffle(e.points.begin(), e.points.end(), rng);
  d.canonicalize();
  e.canonicalize();
  EXPECT_EQ(d.points, e.points);
}

}  // namespace
