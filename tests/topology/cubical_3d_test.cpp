// The 3D top-cell engine (topology/src/cubical_3d_top.cpp: two sweeps, 32-bit column
// keys, apparent pairs by bit operations) against the reference engine
// (CubicalOptions::reference_algorithm: union-find over sorted cells for dims 0 and 2,
// cubical_h1_3d's boundary reduction for dim 1), points compared exactly, cells included:
// the two are written independently, so every birth, death, birth_cell and death_cell
// must agree. Seeded random grids of every value type, 1-300 grey levels (heavy ties) or
// continuous, thin and flat shapes (1 x n x m, n x 1 x m), dims subsets and floors at,
// between or below the levels. GUDHI itself is the oracle of both engines in
// cubical_gudhi_test (TopCells3D*, Medium3DGrids); this test covers many more grids than
// GUDHI's Bitmap_cubical_complex could check in the suite's time.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "forcescape/topology/cubical_persistence.hpp"
#include "test_inputs.hpp"

namespace ft = forcescape::topology;
namespace ti = forcescape::testinputs;

namespace {

template <class T>
ft::Diagram run_as(const std::vector<double>& f, std::int64_t nx, std::int64_t ny, std::int64_t nz,
                   const ft::CubicalOptions& opt) {
  std::vector<T> v(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) v[i] = static_cast<T>(f[i]);
  return ft::cubical_persistence(ft::GridView<T>{v.data(), nx, ny, nz}, opt);
}

ft::Diagram run(int type, const std::vector<double>& f, std::int64_t nx, std::int64_t ny, std::int64_t nz,
                const ft::CubicalOptions& opt) {
  switch (type) {
    case 0: return run_as<std::uint8_t>(f, nx, ny, nz, opt);
    case 1: return run_as<std::uint16_t>(f, nx, ny, nz, opt);
    case 2: return run_as<float>(f, nx, ny, nz, opt);
    default: return run_as<double>(f, nx, ny, nz, opt);
  }
}

}  // namespace

TEST(Cubical3DTop, EqualsReferenceWithCellsOnRandomGrids) {
  ti::Rand r(20261218);
  std::size_t points = 0, dim1 = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int type = trial % 4;
    const std::int64_t nx = r.range(1, trial % 10 == 0 ? 40 : 14), ny = r.range(1, 14),
                       nz = r.range(2, trial % 10 == 0 ? 30 : 12);
    const int n_levels = trial % 5 == 0 ? 1 + static_cast<int>(r.below(3)) : 1 + static_cast<int>(r.below(300));
    std::vector<double> levels;
    if (type == 0) levels = ti::level_set(r, n_levels, 0, 256, true);
    else if (type == 1) levels = ti::level_set(r, n_levels, 0, 65536, true);
    else {
      levels = ti::level_set(r, n_levels, -50, 300, false);
      if (type == 2)
        for (double& x : levels) x = static_cast<double>(static_cast<float>(x));
    }
    const auto f = ti::random_grid(r, nx, ny, nz, levels);
    ft::CubicalOptions opt;
    const int dm = trial % 7;
    opt.dims = dm == 0 ? ft::DimSet{1} : dm == 1 ? ft::DimSet{0, 1} : dm == 2 ? ft::DimSet{1, 2} : ft::DimSet{0, 1, 2};
    opt.floor = trial % 3 == 0 ? levels[r.below(levels.size())] : (type < 2 ? 0.0 : -1e4);
    opt.threads = 1;
    const ft::Diagram fast = run(type, f, nx, ny, nz, opt);
    opt.threads = 2;
    const ft::Diagram threaded = trial % 4 == 0 ? run(type, f, nx, ny, nz, opt) : fast;
    opt.threads = 1;
    opt.reference_algorithm = true;
    const ft::Diagram ref = run(type, f, nx, ny, nz, opt);
    ASSERT_EQ(fast.points, ref.points) << "trial " << trial << ": type " << type << ", " << nx << "x" << ny << "x"
                                       << nz << ", " << levels.size() << " levels, floor " << opt.floor
                                       << ", dims mask " << opt.dims.mask();
    ASSERT_EQ(fast.points, threaded.points) << "trial " << trial << ": 1 and 2 threads differ";
    points += fast.points.size();
    dim1 += fast.count(1);
  }
  // The grids must exercise the dim-1 reduction, not only trivial diagrams.
  EXPECT_GT(points, 10000u);
  EXPECT_GT(dim1, 2500u);
}

namespace {

// Uniform noise in [0, 1) box-blurred twice along each axis (radius 1): n^3 values.
std::vector<double> blurred_field(std::uint64_t seed, std::int64_t n) {
  ti::Rand r(seed);
  std::vector<double> f(static_cast<std::size_t>(n * n * n));
  for (double& x : f) x = r.uniform();
  for (int pass = 0; pass < 2; ++pass)  // box blur of radius 1 along each axis
    for (std::int64_t stride : {std::int64_t{1}, n, n * n}) {
      std::vector<double> g(f.size());
      for (std::size_t i = 0; i < f.size(); ++i) {
        const auto c = (static_cast<std::int64_t>(i) / stride) % n;
        double s = f[i];
        int k = 1;
        if (c > 0) s += f[i - static_cast<std::size_t>(stride)], ++k;
        if (c + 1 < n) s += f[i + static_cast<std::size_t>(stride)], ++k;
        g[i] = s / k;
      }
      f.swap(g);
    }
  return f;
}

}  // namespace

// A smooth field with long-lived classes: the general path of the dim-1 reduction
// (records, emergent pairs, long columns) rather than apparent pairs only.
TEST(Cubical3DTop, EqualsReferenceOnSmoothField) {
  const std::int64_t n = 24;
  const auto f = blurred_field(77, n);
  for (int type : {2, 3}) {
    ft::CubicalOptions opt;
    opt.dims = {0, 1, 2};
    opt.floor = -1;
    const auto fast = run(type, f, n, n, n, opt);
    opt.reference_algorithm = true;
    const auto ref = run(type, f, n, n, n, opt);
    ASSERT_EQ(fast.points, ref.points) << "type " << type;
    EXPECT_GT(fast.count(1), 50u);
  }
}

// A field whose forward sweep meets more edges than one block of the bit run holds
// (32 KB, 262,144 edges: 48^3 voxels meet ~330,000): the backward sweep reads the bits
// back across a block it returns.
TEST(Cubical3DTop, EqualsReferenceAcrossBitRunBlocks) {
  const std::int64_t n = 48;
  const auto f = blurred_field(78, n);
  ft::CubicalOptions opt;
  opt.dims = {0, 1, 2};
  opt.floor = -1;
  const auto fast = run(2, f, n, n, n, opt);
  opt.reference_algorithm = true;
  const auto ref = run(2, f, n, n, n, opt);
  ASSERT_EQ(fast.points, ref.points);
  EXPECT_GT(fast.count(1), 1000u);
}
