// Cubical persistence under hostile values: magnitudes spanning 1e-300..1e300 with
// subnormals (double) and FLT_TRUE_MIN..FLT_MAX (float), all-equal grids and two-level
// images with known diagrams. Persistence depends only on the order of the values, so a
// grid and its rank transform must pair the same cells; every birth/death must be a
// value of the grid, read back exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <map>

#include "forcescape/topology/cubical_persistence.hpp"
#include "forcescape/topology/measures.hpp"
#include "stress_util.hpp"

using namespace forcescape::topology;

namespace {

// Values spread over the whole positive double range, subnormals and exact ties included.
std::vector<double> extreme_values(std::size_t n, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> expo(-300, 300), pick(0, 9);
  std::uniform_real_distribution<double> mant(1, 10);
  std::vector<double> v(n);
  for (auto& x : v) {
    switch (pick(rng)) {
      case 0: x = std::numeric_limits<double>::denorm_min() * (1 + pick(rng)); break;  // subnormal
      case 1: x = 1e300; break;                                                       // ties at the top
      case 2: x = DBL_MIN / 4; break;                                                 // subnormal tie
      default: x = mant(rng) * std::pow(10.0, expo(rng));
    }
  }
  return v;
}

// Each value replaced by its rank among the distinct values (ties kept), plus 1.
template <class T>
std::vector<double> ranks(const std::vector<T>& v) {
  std::vector<T> s(v);
  std::sort(s.begin(), s.end());
  s.erase(std::unique(s.begin(), s.end()), s.end());
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    r[i] = 1.0 + static_cast<double>(std::lower_bound(s.begin(), s.end(), v[i]) - s.begin());
  return r;
}

template <class T>
void expect_values_from_cells(const Diagram& d, const std::vector<T>& v, double floor) {
  for (const auto& p : d.points) {
    ASSERT_GE(p.birth_cell, 0);
    EXPECT_EQ(p.birth, static_cast<double>(v[static_cast<std::size_t>(p.birth_cell)]));
    if (p.essential) {
      EXPECT_EQ(p.death, floor);
    } else {
      ASSERT_GE(p.death_cell, 0);
      EXPECT_EQ(p.death, static_cast<double>(v[static_cast<std::size_t>(p.death_cell)]));
    }
    EXPECT_GT(p.birth, p.death) << "zero-lifespan or inverted point";
  }
}

// Same cells paired in both diagrams (canonical order differs only by the values).
void expect_same_pairing(Diagram a, Diagram b) {
  auto key = [](const PersistencePoint& p) {
    return std::tuple(p.dim, p.birth_cell, p.death_cell, p.essential);
  };
  std::vector<std::tuple<int, std::int64_t, std::int64_t, bool>> ka, kb;
  for (const auto& p : a.points) ka.push_back(key(p));
  for (const auto& p : b.points) kb.push_back(key(p));
  std::sort(ka.begin(), ka.end());
  std::sort(kb.begin(), kb.end());
  EXPECT_EQ(ka, kb);
}

}  // namespace

TEST(StressCubical, ExtremeDoublesPairLikeTheirRanks) {
  for (auto conn : {Connectivity::top_cells, Connectivity::vertices}) {
    for (std::uint32_t seed = 1; seed <= 6; ++seed) {
      const std::int64_t nx = 37, ny = 23, nz = seed % 2 ? 1 : 5;
      auto v = extreme_values(static_cast<std::size_t>(nx * ny * nz), seed);
      auto r = ranks(v);
      CubicalOptions o;
      o.dims = nz == 1 ? DimSet{0, 1} : DimSet{0, 1, 2};
      o.connectivity = conn;
      Diagram dv = cubical_persistence(GridView<double>{v.data(), nx, ny, nz}, o);
      Diagram dr = cubical_persistence(GridView<double>{r.data(), nx, ny, nz}, o);
      ASSERT_TRUE(stress::all_finite_superlevel(dv));
      expect_values_from_cells(dv, v, 0.0);
      expect_same_pairing(dv, dr);
      // TP: compare with a long-double sum of the same lifespans, smallest first.
      for (int dim = 0; dim <= o.dims.max_dim(); ++dim) {
        std::vector<long double> life;
        for (const auto& p : dv.points)
          if (p.dim == dim) life.push_back(static_cast<long double>(p.birth) - p.death);
        std::sort(life.begin(), life.end());
        long double exact = 0;
        for (auto l : life) exact += l;
        EXPECT_LE(stress::ulps(total_persistence(dv, dim), static_cast<double>(exact)), 1.0)
            << "dim " << dim << " seed " << seed;
      }
    }
  }
}

TEST(StressCubical, FloatInputEqualsTheSameValuesAsDouble) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> expo(-44, 38), pick(0, 7);
  std::uniform_real_distribution<float> mant(1, 9.9f);
  for (std::int64_t nz : {1, 4}) {
    const std::int64_t nx = 31, ny = 19;
    std::vector<float> f(static_cast<std::size_t>(nx * ny * nz));
    for (auto& x : f) {
      switch (pick(rng)) {
        case 0: x = std::numeric_limits<float>::denorm_min(); break;
        case 1: x = FLT_MAX; break;
        default: x = mant(rng) * std::pow(10.0f, static_cast<float>(expo(rng)));
      }
      if (!std::isfinite(x)) x = FLT_MAX;
    }
    std::vector<double> d(f.begin(), f.end());
    CubicalOptions o;
    o.dims = nz == 1 ? DimSet{0, 1} : DimSet{0, 1, 2};
    Diagram df = cubical_persistence(GridView<float>{f.data(), nx, ny, nz}, o);
    Diagram dd = cubical_persistence(GridView<double>{d.data(), nx, ny, nz}, o);
    expect_values_from_cells(df, f, 0.0);
    EXPECT_EQ(stress::csv(df), stress::csv(dd));
    EXPECT_EQ(df.points, dd.points);
  }
}

TEST(StressCubical, NegativeAndTinyValuesAgainstAFloor) {
  // Values below the floor never enter; a subnormal floor must behave like any other.
  const double floor = std::numeric_limits<double>::denorm_min();
  std::vector<double> v{-1e300, 0.0, floor, 2 * floor, 1e-300, -0.0, 3 * floor, 1e300, 0.5};
  CubicalOptions o;
  o.floor = floor;
  Diagram d = cubical_persistence(GridView<double>{v.data(), 3, 3, 1}, o);
  ASSERT_TRUE(stress::all_finite_superlevel(d));
  for (const auto& p : d.points) EXPECT_GE(p.death, floor);
  EXPECT_EQ(generator_count(d, 0) >= 1, true);
  expect_values_from_cells(d, v, floor);
}

TEST(StressCubical, AllEqualGrids) {
  for (double c : {7.0, 1e300, std::numeric_limits<double>::denorm_min()}) {
    for (auto conn : {Connectivity::top_cells, Connectivity::vertices}) {
      for (std::int64_t nz : {1, 3}) {
        std::vector<double> v(static_cast<std::size_t>(20 * 11 * nz), c);
        CubicalOptions o;
        o.connectivity = conn;
        o.dims = nz == 1 ? DimSet{0, 1} : DimSet{0, 1, 2};
        Diagram d = cubical_persistence(GridView<double>{v.data(), 20, 11, nz}, o);
        ASSERT_EQ(d.size(), 1u) << stress::csv(d);
        EXPECT_EQ(d.points[0].dim, 0);
        EXPECT_TRUE(d.points[0].essential);
        EXPECT_EQ(d.points[0].birth, c);
        EXPECT_EQ(d.points[0].death, 0.0);
        EXPECT_EQ(total_persistence(d, 0), c);
      }
    }
  }
  // All equal to the floor: nothing has positive lifespan.
  std::vector<std::uint8_t> z(64, 0);
  EXPECT_EQ(cubical_persistence(GridView<std::uint8_t>{z.data(), 8, 8, 1}).size(), 0u);
}

TEST(StressCubical, TwoLevelImageKnownDiagram) {
  // 0 background, value 200 on: three solid blocks, two rings (one hole each) and two
  // blocks touching only at a corner (one component with 8-connectivity, two with 4).
  const int W = 40, H = 30;
  std::vector<std::uint8_t> img(W * H, 0);
  auto fill = [&](int x0, int y0, int w, int h) {
    for (int y = y0; y < y0 + h; ++y)
      for (int x = x0; x < x0 + w; ++x) img[static_cast<std::size_t>(x + W * y)] = 200;
  };
  auto ring = [&](int x0, int y0) {
    fill(x0, y0, 5, 5);
    img[static_cast<std::size_t>(x0 + 2 + W * (y0 + 2))] = 0;
  };
  fill(2, 2, 3, 3);
  fill(10, 2, 4, 2);
  fill(20, 2, 1, 1);
  ring(2, 10);
  ring(12, 10);
  fill(25, 20, 2, 2);
  fill(27, 22, 2, 2);  // touches (26,21) at a corner
  for (auto conn : {Connectivity::top_cells, Connectivity::vertices}) {
    CubicalOptions o;
    o.connectivity = conn;
    Diagram d = cubical_persistence(GridView<std::uint8_t>{img.data(), W, H, 1}, o);
    const std::size_t comps = conn == Connectivity::top_cells ? 6 : 7;
    EXPECT_EQ(generator_count(d, 0), comps);
    EXPECT_EQ(generator_count(d, 1), 2u);
    for (const auto& p : d.points) {
      EXPECT_EQ(p.birth, 200.0);
      EXPECT_EQ(p.death, 0.0);
    }
    std::size_t essential = 0;
    for (const auto& p : d.points) essential += p.essential;
    EXPECT_EQ(essential, 1u);
    EXPECT_EQ(total_persistence(d, 0), 200.0 * static_cast<double>(comps));
    EXPECT_EQ(betti_at(d, 0, 100), comps);
    EXPECT_EQ(betti_at(d, 1, 200), 2u);
    EXPECT_EQ(betti_at(d, 1, 200.5), 0u);
  }
}
