// Differential tests: the engine's superlevel cubical persistence against GUDHI 3.7.1
// (gudhi_oracle.hpp) on seeded random grids. Exact multiset equality of
// (dim, birth, death, essential): values are copies of input values, so no tolerance.
// Inputs: heavy ties (1-4 grey levels), continuous values, constants, 1x1, 1xN, Nx1,
// uint8/uint16/float/double, pixels as top cells and as vertices, 3D grids, dims
// subsets and floors (default 0, at a grey level, between levels, negative, above all).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

#include "forcescape/common/cancel.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "forcescape/synthetic/photoelastic.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "gudhi_oracle.hpp"
#include "test_inputs.hpp"

namespace fo = forcescape::oracle;
namespace ft = forcescape::topology;
namespace ti = forcescape::testinputs;
using ft::Connectivity;
using ft::DimSet;

namespace {

enum class Type { u8, u16, f32, f64 };
const char* type_name(Type t) {
  switch (t) {
    case Type::u8: return "uint8";
    case Type::u16: return "uint16";
    case Type::f32: return "float";
    default: return "double";
  }
}

template <class T>
ft::Diagram run_as(const std::vector<double>& f, std::array<std::int64_t, 3> n,
                   const ft::CubicalOptions& opt) {
  std::vector<T> v(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) v[i] = static_cast<T>(f[i]);
  return ft::cubical_persistence(ft::GridView<T>{v.data(), n[0], n[1], n[2]}, opt);
}

ft::Diagram run(Type t, const std::vector<double>& f, std::array<std::int64_t, 3> n,
                const ft::CubicalOptions& opt) {
  switch (t) {
    case Type::u8: return run_as<std::uint8_t>(f, n, opt);
    case Type::u16: return run_as<std::uint16_t>(f, n, opt);
    case Type::f32: return run_as<float>(f, n, opt);
    default: return run_as<double>(f, n, opt);
  }
}

// Grey levels representable exactly in type t.
std::vector<double> levels_for(ti::Rand& r, Type t, int count) {
  switch (t) {
    case Type::u8: return ti::level_set(r, count, 0, 256, true);
    case Type::u16: return ti::level_set(r, count, 0, 65536, true);
    case Type::f32: {
      auto l = ti::level_set(r, count, -50, 300, false);
      for (double& v : l) v = static_cast<double>(static_cast<float>(v));
      std::sort(l.begin(), l.end());
      l.erase(std::unique(l.begin(), l.end()), l.end());
      return l;
    }
    default: return ti::level_set(r, count, -1e3, 1e3, false);
  }
}

double pick_floor(ti::Rand& r, Type t, const std::vector<double>& levels, int trial) {
  switch (trial % 5) {
    case 0: return 0;                                  // the default
    case 1: return levels[r.below(levels.size())];     // ties with a grey level
    case 2: {                                          // between two levels
      if (levels.size() < 2) return levels[0] - 1;
      const std::size_t i = r.below(levels.size() - 1);
      return (levels[i] + levels[i + 1]) / 2;
    }
    case 3: return (t == Type::u8 || t == Type::u16) ? 0.0 : -1e4;  // below everything
    default: return trial % 10 == 4 ? levels.back() + 1 : levels.front();  // above all / at min
  }
}

std::vector<unsigned> shape_of(std::array<std::int64_t, 3> n, bool three) {
  std::vector<unsigned> s{static_cast<unsigned>(n[0]), static_cast<unsigned>(n[1])};
  if (three) s.push_back(static_cast<unsigned>(n[2]));
  return s;
}

fo::Points oracle(const std::vector<double>& f, std::array<std::int64_t, 3> n, bool three,
                  const ft::CubicalOptions& opt) {
  const auto shape = shape_of(n, three);
  return opt.connectivity == Connectivity::top_cells
             ? fo::cubical_top_cells(f, shape, opt.dims, opt.floor)
             : fo::cubical_vertices(f, shape, opt.dims, opt.floor);
}

std::array<std::int64_t, 3> random_shape_2d(ti::Rand& r, int trial) {
  switch (trial % 8) {
    case 0: return {1, 1, 1};
    case 1: return {1, r.range(2, 40), 1};
    case 2: return {r.range(2, 40), 1, 1};
    case 3: return {r.range(2, 5), r.range(2, 5), 1};
    default: return {r.range(2, 28), r.range(2, 28), 1};
  }
}

// One randomized differential trial; returns a description of the input on failure.
void check_trial(ti::Rand& r, int trial, bool three, Connectivity conn, DimSet dims) {
  const Type t = static_cast<Type>(trial % 4);
  const int n_levels = (trial % 7 == 6) ? 200 : static_cast<int>(r.range(1, 4));
  const auto levels = levels_for(r, t, n_levels);
  const auto n = three ? std::array<std::int64_t, 3>{r.range(1, 7), r.range(1, 7), r.range(2, 7)}
                       : random_shape_2d(r, trial);
  const auto f = ti::random_grid(r, n[0], n[1], n[2], levels);
  ft::CubicalOptions opt;
  opt.dims = dims;
  opt.connectivity = conn;
  opt.floor = pick_floor(r, t, levels, trial);
  const ft::Diagram d = run(t, f, n, opt);
  const auto want = oracle(f, n, three, opt);
  ASSERT_EQ(fo::diff(fo::from_diagram(d), want), "")
      << "trial " << trial << ": " << type_name(t) << " " << n[0] << "x" << n[1] << "x" << n[2]
      << ", " << levels.size() << " levels, floor " << opt.floor << ", dims mask " << dims.mask()
      << (conn == Connectivity::top_cells ? ", top cells" : ", vertices");
  for (const auto& p : d.points) {
    ASSERT_GT(p.birth, p.death) << "zero-lifespan or inverted point, trial " << trial;
    ASSERT_GE(p.death, opt.floor);
    ASSERT_EQ(p.essential, p.death_cell < 0) << "essential points have no death cell";
  }
}

}  // namespace

TEST(CubicalVsGudhi, TopCells2D) {
  ti::Rand r(101);
  for (int trial = 0; trial < 240; ++trial) check_trial(r, trial, false, Connectivity::top_cells, {0, 1});
}

TEST(CubicalVsGudhi, TopCells2DDimSubsets) {
  ti::Rand r(102);
  for (int trial = 0; trial < 80; ++trial)
    check_trial(r, trial, false, Connectivity::top_cells, trial % 2 ? DimSet{0} : DimSet{1});
}

TEST(CubicalVsGudhi, Vertices2D) {
  ti::Rand r(103);
  for (int trial = 0; trial < 200; ++trial) check_trial(r, trial, false, Connectivity::vertices, {0, 1});
}

TEST(CubicalVsGudhi, Vertices2DDimSubsets) {
  ti::Rand r(104);
  for (int trial = 0; trial < 60; ++trial)
    check_trial(r, trial, false, Connectivity::vertices, trial % 2 ? DimSet{0} : DimSet{1});
}

TEST(CubicalVsGudhi, TopCells3DDims0And2) {
  ti::Rand r(105);
  for (int trial = 0; trial < 60; ++trial)
    check_trial(r, trial, true, Connectivity::top_cells, trial % 3 == 0 ? DimSet{2} : DimSet{0, 2});
}

TEST(CubicalVsGudhi, TopCells3DAllDims) {
  ti::Rand r(106);
  for (int trial = 0; trial < 60; ++trial)
    check_trial(r, trial, true, Connectivity::top_cells, trial % 4 == 0 ? DimSet{1} : DimSet{0, 1, 2});
}

TEST(CubicalVsGudhi, Vertices3DDims0And2) {
  ti::Rand r(107);
  for (int trial = 0; trial < 40; ++trial)
    check_trial(r, trial, true, Connectivity::vertices, trial % 3 == 0 ? DimSet{2} : DimSet{0, 2});
}

TEST(CubicalVsGudhi, Vertices3DAllDims) {
  ti::Rand r(108);
  for (int trial = 0; trial < 40; ++trial)
    check_trial(r, trial, true, Connectivity::vertices, trial % 4 == 0 ? DimSet{1} : DimSet{0, 1, 2});
}

static void check_constant(std::array<std::int64_t, 3> n) {
  {
    for (Connectivity conn : {Connectivity::top_cells, Connectivity::vertices}) {
      const bool three = n[2] > 1;
      std::vector<double> f(static_cast<std::size_t>(n[0] * n[1] * n[2]), 42.0);
      ft::CubicalOptions opt;
      opt.dims = three ? DimSet{0, 1, 2} : DimSet{0, 1};
      opt.connectivity = conn;
      const auto d = run(Type::u8, f, n, opt);
      const fo::Points want{{0, 42, 0, true}};
      ASSERT_EQ(fo::diff(fo::from_diagram(d), want), "") << n[0] << "x" << n[1] << "x" << n[2];
      ASSERT_EQ(fo::diff(fo::from_diagram(d), oracle(f, n, three, opt)), "");
      opt.floor = 42;  // the whole grid enters at the floor: nothing lives
      EXPECT_TRUE(run(Type::u8, f, n, opt).points.empty());
    }
  }
}

TEST(CubicalVsGudhi, ConstantGrids2D) {
  for (auto n : {std::array<std::int64_t, 3>{1, 1, 1}, {1, 9, 1}, {9, 1, 1}, {6, 5, 1}}) check_constant(n);
}

TEST(CubicalVsGudhi, ConstantGrids3D) {
  for (auto n : {std::array<std::int64_t, 3>{1, 1, 3}, {3, 4, 2}}) check_constant(n);
}

TEST(CubicalVsGudhi, EmptyGridGivesEmptyDiagram) {
  std::vector<std::uint8_t> none;
  EXPECT_TRUE(ft::cubical_persistence(ft::GridView<std::uint8_t>{none.data(), 0, 0, 1}).points.empty());
  EXPECT_TRUE(ft::cubical_persistence(ft::GridView<std::uint8_t>{none.data(), 5, 0, 1}).points.empty());
}

TEST(CubicalVsGudhi, NonFiniteValuesThrow) {
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    std::vector<double> f{1, 2, bad, 4};
    EXPECT_THROW(ft::cubical_persistence(ft::GridView<double>{f.data(), 2, 2, 1}), std::invalid_argument);
    std::vector<float> g{1, 2, static_cast<float>(bad), 4};
    EXPECT_THROW(ft::cubical_persistence(ft::GridView<float>{g.data(), 4, 1, 1}), std::invalid_argument);
  }
}

// Realistic input: photoelastic-like frames of synthetic packings (many long-lived
// bright disks, fringes, noise), both connectivities.
TEST(CubicalVsGudhi, PhotoelasticFrames) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    forcescape::synthetic::PackingOptions po;
    po.n_particles = 150;
    po.seed = seed;
    const auto p = forcescape::synthetic::disk_packing_2d(po);
    forcescape::synthetic::PhotoelasticOptions ro;
    ro.width = 150 + 17 * static_cast<std::int64_t>(seed);
    ro.height = 120;
    ro.seed = seed;
    const auto frame = forcescape::synthetic::render_photoelastic(p, ro);
    std::vector<double> f(frame.pixels.begin(), frame.pixels.end());
    const std::array<std::int64_t, 3> n{frame.width, frame.height, 1};
    for (Connectivity conn : {Connectivity::top_cells, Connectivity::vertices}) {
      ft::CubicalOptions opt;
      opt.connectivity = conn;
      opt.floor = seed == 3 ? 90 : 0;  // the thesis' threshold as a floor
      const auto d = run(Type::u8, f, n, opt);
      ASSERT_EQ(fo::diff(fo::from_diagram(d), oracle(f, n, false, opt)), "") << "seed " << seed;
      ASSERT_GT(d.count(1), 10u) << "the frame should have loops";
    }
  }
}

// Medium 3D grids: enough columns for the dim-1 reduction (clearing, compression) to
// matter, with heavy ties and with continuous values.
TEST(CubicalVsGudhi, Medium3DGrids) {
  ti::Rand r(109);
  for (int trial = 0; trial < 8; ++trial) {
    const std::array<std::int64_t, 3> n{r.range(10, 18), r.range(10, 18), r.range(6, 14)};
    const Type t = trial % 2 ? Type::u8 : Type::f64;
    const auto levels = levels_for(r, t, trial % 4 < 2 ? 3 : 300);
    const auto f = ti::random_grid(r, n[0], n[1], n[2], levels);
    for (Connectivity conn : {Connectivity::top_cells, Connectivity::vertices}) {
      ft::CubicalOptions opt;
      opt.dims = {0, 1, 2};
      opt.connectivity = conn;
      opt.floor = t == Type::u8 ? 0.0 : -2e3;
      const auto d = run(t, f, n, opt);
      ASSERT_EQ(fo::diff(fo::from_diagram(d), oracle(f, n, true, opt)), "")
          << "trial " << trial << " " << n[0] << "x" << n[1] << "x" << n[2];
    }
  }
}

// Large enough for the engine's threaded and raster-scan paths (>= 2^16 cells): serial,
// threaded and the reference algorithm must give the same points, cells included, and
// GUDHI's diagram.
TEST(CubicalVsGudhi, SerialThreadedReferenceAgree) {
  forcescape::synthetic::PackingOptions po;
  po.n_particles = 400;
  po.seed = 21;
  const auto p = forcescape::synthetic::disk_packing_2d(po);
  forcescape::synthetic::PhotoelasticOptions ro;
  ro.width = 320;
  ro.height = 240;
  const auto frame = forcescape::synthetic::render_photoelastic(p, ro);
  const std::vector<double> f(frame.pixels.begin(), frame.pixels.end());
  ti::Rand r(110);
  const auto g3 = ti::random_grid(r, 42, 40, 40, levels_for(r, Type::u8, 4));
  struct Input {
    const std::vector<double>* f;
    std::array<std::int64_t, 3> n;
    DimSet dims;
  };
  for (const Input& in : {Input{&f, {320, 240, 1}, {0, 1}}, Input{&g3, {42, 40, 40}, {0, 1, 2}}}) {
    const bool three = in.n[2] > 1;
    for (Connectivity conn : {Connectivity::top_cells, Connectivity::vertices}) {
      ft::CubicalOptions opt;
      opt.dims = in.dims;
      opt.connectivity = conn;
      opt.threads = 1;
      const auto serial = run(Type::u8, *in.f, in.n, opt);
      opt.threads = 2;
      const auto threaded = run(Type::u8, *in.f, in.n, opt);
      opt.threads = 1;
      opt.reference_algorithm = true;
      const auto reference = run(Type::u8, *in.f, in.n, opt);
      EXPECT_EQ(serial.points, threaded.points) << (three ? "3D" : "2D");
      EXPECT_EQ(serial.points, reference.points) << (three ? "3D" : "2D");
      // (the Simplex_tree oracle of a 70k-voxel vertex grid is too slow for the suite;
      // Vertices3D* and Medium3DGrids cover that construction)
      if (three && conn == Connectivity::vertices) continue;
      ASSERT_EQ(fo::diff(fo::from_diagram(serial), oracle(*in.f, in.n, three, opt)), "")
          << (three ? "3D" : "2D") << (conn == Connectivity::top_cells ? " top cells" : " vertices");
    }
  }
}

// The 2D raster-scan path against the reference union-find on sorted pixels, points and
// cells exactly: 600 random frames of every value type, 1-200 grey levels or continuous,
// both connectivities, thin and square shapes, floors at, between and outside the levels,
// dims {0}, {1} and {0,1}.
TEST(CubicalFastPath, EqualsReferenceWithCells) {
  ti::Rand r(20261213);
  const Type types[] = {Type::u8, Type::u16, Type::f32, Type::f64};
  for (int trial = 0; trial < 600; ++trial) {
    const Type t = types[trial % 4];
    const std::int64_t nx = 1 + static_cast<std::int64_t>(r.below(trial % 7 == 0 ? 3 : 60));
    const std::int64_t ny = 1 + static_cast<std::int64_t>(r.below(trial % 5 == 0 ? 2 : 60));
    const int n_levels = trial % 3 == 0 ? 2 + static_cast<int>(r.below(3)) : 1 + static_cast<int>(r.below(200));
    const auto levels = levels_for(r, t, n_levels);
    const auto f = ti::random_grid(r, nx, ny, 1, levels);
    ft::CubicalOptions opt;
    opt.connectivity = r.coin(0.5) ? Connectivity::top_cells : Connectivity::vertices;
    const int d = static_cast<int>(r.below(3));
    opt.dims = d == 0 ? DimSet{0} : d == 1 ? DimSet{1} : DimSet{0, 1};
    switch (r.below(4)) {
      case 0: opt.floor = 0; break;
      case 1: opt.floor = levels[r.below(levels.size())]; break;
      case 2: opt.floor = levels.front() - 1; break;
      default: opt.floor = 0.5 * (levels.front() + levels.back()) + 0.25; break;
    }
    opt.threads = trial % 2 == 0 ? 1 : 2;
    const auto fast = run(t, f, {nx, ny, 1}, opt);
    opt.reference_algorithm = true;
    const auto ref = run(t, f, {nx, ny, 1}, opt);
    ASSERT_EQ(fast.points, ref.points) << "trial " << trial << " " << type_name(t) << " " << nx << "x" << ny
                                       << " levels " << levels.size() << " floor " << opt.floor;
  }
}

// Frames large enough that both passes have more roots than the union-finds' prefetch
// threshold (2^17: cubical_2d.cpp's kPrefetchNodes), so the prefetching loops run: a
// noisy 1800 x 1400 frame (150k-210k points in each dimension), every value
// type, both connectivities, 1 and 2 threads, against the reference path with cells.
TEST(CubicalFastPath, LargeNoisyFramesEqualReferenceWithCells) {
  ti::Rand r(20261219);
  const Type types[] = {Type::u8, Type::u16, Type::f32, Type::f64};
  const std::int64_t nx = 1800, ny = 1400;
  for (int trial = 0; trial < 4; ++trial) {
    const Type t = types[trial];
    const auto levels = levels_for(r, t, 256);
    const auto f = ti::random_grid(r, nx, ny, 1, levels);
    ft::CubicalOptions opt;
    opt.connectivity = trial % 2 == 0 ? Connectivity::top_cells : Connectivity::vertices;
    opt.dims = DimSet{0, 1};
    opt.floor = levels.front() - 1;
    opt.threads = 1;
    const auto fast = run(t, f, {nx, ny, 1}, opt);
    opt.threads = 2;
    const auto two = run(t, f, {nx, ny, 1}, opt);
    opt.threads = 1;
    opt.reference_algorithm = true;
    const auto ref = run(t, f, {nx, ny, 1}, opt);
    EXPECT_GT(fast.count(0), std::size_t(1) << 17) << type_name(t);
    EXPECT_GT(fast.count(1), std::size_t(1) << 17) << type_name(t);
    ASSERT_EQ(fast.points, ref.points) << type_name(t);
    ASSERT_EQ(two.points, ref.points) << type_name(t) << ", 2 threads";
  }
}

// The 2D path on strips (threads = strips, min(threads, rows)): each strip builds its
// own forest and the cuts are merged by cross records. Inputs made to stress the cuts:
// plateaus that cross them (few levels, vertical bands, constant rows), strips of one
// row (ny up to 9 with up to 9 threads), more threads than rows, both connectivities,
// every value type and floors at and between the levels. Points, cells and order must
// equal the reference path's, for every thread count; a few are checked against GUDHI.
TEST(CubicalStrips, CutsMergeExactlyAtEveryThreadCount) {
  ti::Rand r(20261217);
  const Type types[] = {Type::u8, Type::u16, Type::f32, Type::f64};
  for (int trial = 0; trial < 240; ++trial) {
    const Type t = types[trial % 4];
    const std::int64_t nx = 1 + static_cast<std::int64_t>(r.below(trial % 6 == 0 ? 2 : 24));
    const std::int64_t ny = 1 + static_cast<std::int64_t>(r.below(9));
    const auto levels = levels_for(r, t, 1 + static_cast<int>(r.below(trial % 3 == 0 ? 3 : 40)));
    std::vector<double> f = ti::random_grid(r, nx, ny, 1, levels);
    switch (trial % 5) {
      case 1:  // vertical bands: every plateau crosses every cut
        for (std::int64_t y = 0; y < ny; ++y)
          for (std::int64_t x = 0; x < nx; ++x)
            f[static_cast<std::size_t>(x + nx * y)] = levels[static_cast<std::size_t>(x / 2) % levels.size()];
        break;
      case 2:  // constant rows alternating with noise
        for (std::int64_t y = 0; y < ny; y += 2)
          for (std::int64_t x = 0; x < nx; ++x) f[static_cast<std::size_t>(x + nx * y)] = levels.back();
        break;
      case 3:  // one plateau over the whole grid but a few pixels
        for (double& v : f)
          if (!r.coin(0.1)) v = levels.front();
        break;
      default: break;
    }
    ft::CubicalOptions opt;
    opt.connectivity = r.coin(0.5) ? Connectivity::top_cells : Connectivity::vertices;
    opt.dims = trial % 7 == 0 ? DimSet{0} : trial % 7 == 1 ? DimSet{1} : DimSet{0, 1};
    opt.floor = r.coin(0.7) ? levels.front() - 1 : levels[r.below(levels.size())] + (r.coin(0.5) ? 0.0 : 0.5);
    opt.reference_algorithm = true;
    opt.threads = 1;
    const auto ref = run(t, f, {nx, ny, 1}, opt);
    opt.reference_algorithm = false;
    for (unsigned threads : {1u, 2u, 3u, 4u, 5u, 9u, 16u}) {
      opt.threads = threads;
      const auto fast = run(t, f, {nx, ny, 1}, opt);
      ASSERT_EQ(fast.points, ref.points) << "trial " << trial << " " << type_name(t) << " " << nx << "x" << ny
                                         << " threads " << threads << " floor " << opt.floor;
    }
    if (trial % 8 == 0) {
      opt.threads = 4;
      ASSERT_EQ(fo::diff(fo::from_diagram(run(t, f, {nx, ny, 1}, opt)), oracle(f, {nx, ny, 1}, false, opt)), "")
          << "trial " << trial;
    }
  }
}

// A frame large enough for the vectorised interior scan on every strip, cut into 1-7
// strips, both connectivities: the same points and cells as the reference.
TEST(CubicalStrips, PhotoelasticFrameAtOneToSevenStrips) {
  forcescape::synthetic::PackingOptions po;
  po.n_particles = 300;
  po.seed = 5;
  const auto p = forcescape::synthetic::disk_packing_2d(po);
  forcescape::synthetic::PhotoelasticOptions ro;
  ro.width = 257;
  ro.height = 203;
  const auto frame = forcescape::synthetic::render_photoelastic(p, ro);
  const std::vector<double> f(frame.pixels.begin(), frame.pixels.end());
  for (Connectivity conn : {Connectivity::top_cells, Connectivity::vertices}) {
    ft::CubicalOptions opt;
    opt.connectivity = conn;
    opt.reference_algorithm = true;
    const auto ref = run(Type::u8, f, {257, 203, 1}, opt);
    opt.reference_algorithm = false;
    for (unsigned threads = 1; threads <= 7; ++threads) {
      opt.threads = threads;
      ASSERT_EQ(run(Type::u8, f, {257, 203, 1}, opt).points, ref.points) << threads << " strips";
      ASSERT_EQ(run(Type::f32, f, {257, 203, 1}, opt).points, ref.points) << threads << " strips, float";
    }
  }
}

// The 2D path polls the caller's cancel flag in its loops, at one and at several strips
// (the flag reaches the strip workers), and a cancelled call leaves nothing behind that
// changes the next one (the per-thread scratch is reused).
TEST(CubicalStrips, CancelledAtEveryThreadCountThenExact) {
  forcescape::synthetic::PackingOptions po;
  po.n_particles = 400;
  po.seed = 9;
  const auto p = forcescape::synthetic::disk_packing_2d(po);
  forcescape::synthetic::PhotoelasticOptions ro;
  ro.width = 400;
  ro.height = 300;
  const auto frame = forcescape::synthetic::render_photoelastic(p, ro);
  const ft::GridView<std::uint8_t> g{frame.pixels.data(), 400, 300, 1};
  ft::CubicalOptions opt;
  opt.reference_algorithm = true;
  const auto ref = ft::cubical_persistence(g, opt);
  opt.reference_algorithm = false;
  for (unsigned threads : {1u, 2u, 3u}) {
    opt.threads = threads;
    std::atomic<bool> stop{true};
    {
      forcescape::common::CancelScope scope(&stop);
      EXPECT_THROW(ft::cubical_persistence(g, opt), forcescape::common::Cancelled) << threads << " threads";
    }
    EXPECT_EQ(ft::cubical_persistence(g, opt).points, ref.points) << threads << " threads, after a cancel";
  }
}

// Cancelled part-way, at whatever phase the flag catches it (set by another thread after
// 0-12 ms): the call either finishes exactly or throws Cancelled, never hangs (the dual
// task waits for the primal one to size the diagram), and the next call is exact.
TEST(CubicalStrips, CancelledPartWayNeverHangsNorCorrupts) {
  forcescape::synthetic::PackingOptions po;
  po.n_particles = 1500;
  po.seed = 13;
  const auto p = forcescape::synthetic::disk_packing_2d(po);
  forcescape::synthetic::PhotoelasticOptions ro;
  ro.width = ro.height = 800;
  const auto frame = forcescape::synthetic::render_photoelastic(p, ro);
  const ft::GridView<std::uint8_t> g{frame.pixels.data(), 800, 800, 1};
  ft::CubicalOptions opt;
  opt.threads = 1;
  const auto ref = ft::cubical_persistence(g, opt);
  int cancelled = 0;
  for (int delay_us = 0; delay_us <= 12000; delay_us += 1000) {
    for (unsigned threads : {1u, 2u}) {
      opt.threads = threads;
      std::atomic<bool> stop{false};
      std::thread setter([&] {
        std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
        stop = true;
      });
      try {
        forcescape::common::CancelScope scope(&stop);
        EXPECT_EQ(ft::cubical_persistence(g, opt).points, ref.points);
      } catch (const forcescape::common::Cancelled&) {
        ++cancelled;
      }
      setter.join();
      EXPECT_EQ(ft::cubical_persistence(g, opt).points, ref.points) << "after a cancel at " << delay_us << " us";
    }
  }
  EXPECT_GT(cancelled, 0);
}
