// Validates the GUDHI oracle itself before it judges the engine: the Bitmap cubical
// complex (pixels as top cells) must agree with an independent Simplex_tree
// construction of the same filtration (Kuhn triangulation of the pixel-corner grid),
// in 2D and 3D, including degenerate shapes; and both oracles' essential dim-0 counts
// must equal a direct component count.
#include <gtest/gtest.h>

#include <functional>

#include "gudhi_oracle.hpp"
#include "test_inputs.hpp"

namespace fo = forcescape::oracle;
namespace ti = forcescape::testinputs;
using forcescape::topology::DimSet;

namespace {

// Components of {f >= floor} with 8/26 (top cells) or 4/6 (vertices) adjacency; with
// strict, only those holding a value > floor (the others have zero lifespan).
std::size_t components(const std::vector<double>& f, std::array<std::int64_t, 3> n, double floor,
                       bool full_adjacency, bool strict = false) {
  std::vector<int> seen(f.size(), 0);
  std::size_t count = 0;
  for (std::size_t s = 0; s < f.size(); ++s) {
    if (seen[s] || f[s] < floor) continue;
    bool above = false;
    std::vector<std::size_t> stack{s};
    seen[s] = 1;
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      above = above || f[i] > floor;
      const std::int64_t x = static_cast<std::int64_t>(i) % n[0],
                         y = (static_cast<std::int64_t>(i) / n[0]) % n[1],
                         z = static_cast<std::int64_t>(i) / (n[0] * n[1]);
      for (std::int64_t dz = -1; dz <= 1; ++dz)
        for (std::int64_t dy = -1; dy <= 1; ++dy)
          for (std::int64_t dx = -1; dx <= 1; ++dx) {
            const int nonzero = (dx != 0) + (dy != 0) + (dz != 0);
            if (nonzero == 0 || (!full_adjacency && nonzero > 1)) continue;
            const std::int64_t X = x + dx, Y = y + dy, Z = z + dz;
            if (X < 0 || Y < 0 || Z < 0 || X >= n[0] || Y >= n[1] || Z >= n[2]) continue;
            const auto j = static_cast<std::size_t>(X + n[0] * (Y + n[1] * Z));
            if (!seen[j] && f[j] >= floor) {
              seen[j] = 1;
              stack.push_back(j);
            }
          }
    }
    if (above || !strict) ++count;
  }
  return count;
}

std::size_t essential_dim0(const fo::Points& p) {
  return static_cast<std::size_t>(std::count_if(
      p.begin(), p.end(), [](const fo::Point& q) { return q.dim == 0 && q.essential; }));
}

// beta_d(theta) from a diagram: points alive at theta, death < theta <= birth.
long betti(const fo::Points& p, int dim, double theta) {
  return static_cast<long>(std::count_if(p.begin(), p.end(), [&](const fo::Point& q) {
    return q.dim == dim && q.death < theta && theta <= q.birth;
  }));
}

}  // namespace

TEST(GudhiOracle, BitmapAgreesWithSimplicialTopCells2D) {
  ti::Rand r(20261213);
  for (int trial = 0; trial < 120; ++trial) {
    const std::int64_t nx = r.range(1, 9), ny = r.range(1, 9);
    const auto levels = ti::level_set(r, static_cast<int>(r.range(1, 5)), -3, 12, trial % 2 == 0);
    const auto f = ti::random_grid(r, nx, ny, 1, levels);
    // A floor equal to a grey level makes components made only of floor pixels
    // zero-lifespan (dropped): count those apart.
    const double floor = trial % 3 == 0 ? levels[r.below(levels.size())] : -100.0;
    const std::vector<unsigned> shape{static_cast<unsigned>(nx), static_cast<unsigned>(ny)};
    const auto bitmap = fo::cubical_top_cells(f, shape, DimSet{0, 1}, floor);
    const auto simplicial = fo::cubical_top_cells_simplicial(f, shape, DimSet{0, 1}, floor);
    ASSERT_EQ(fo::diff(bitmap, simplicial), "") << "trial " << trial << " " << nx << "x" << ny;
    ASSERT_EQ(essential_dim0(bitmap), components(f, {nx, ny, 1}, floor, true, true))
        << "trial " << trial;
  }
}

TEST(GudhiOracle, BitmapAgreesWithSimplicialTopCells3D) {
  ti::Rand r(77);
  for (int trial = 0; trial < 40; ++trial) {
    const std::int64_t nx = r.range(1, 5), ny = r.range(1, 5), nz = r.range(1, 5);
    const auto levels = ti::level_set(r, static_cast<int>(r.range(2, 4)), 0, 10, true);
    const auto f = ti::random_grid(r, nx, ny, nz, levels);
    const std::vector<unsigned> shape{static_cast<unsigned>(nx), static_cast<unsigned>(ny),
                                      static_cast<unsigned>(nz)};
    const auto bitmap = fo::cubical_top_cells(f, shape, DimSet{0, 1, 2}, 0);
    const auto simplicial = fo::cubical_top_cells_simplicial(f, shape, DimSet{0, 1, 2}, 0);
    ASSERT_EQ(fo::diff(bitmap, simplicial), "") << "trial " << trial;
    ASSERT_EQ(essential_dim0(bitmap), components(f, {nx, ny, nz}, 0, true)) << "trial " << trial;
  }
}

TEST(GudhiOracle, VertexOracleComponentsAndEuler) {
  ti::Rand r(5);
  for (int trial = 0; trial < 80; ++trial) {
    const bool three = trial % 2 == 1;
    const std::int64_t nx = r.range(1, 7), ny = r.range(1, 7), nz = three ? r.range(1, 4) : 1;
    const auto levels = ti::level_set(r, static_cast<int>(r.range(2, 4)), 0, 10, true);
    const auto f = ti::random_grid(r, nx, ny, nz, levels);
    std::vector<unsigned> shape{static_cast<unsigned>(nx), static_cast<unsigned>(ny)};
    if (three) shape.push_back(static_cast<unsigned>(nz));
    const double theta = levels[r.below(levels.size())];
    const auto p = fo::cubical_vertices(f, shape, DimSet{0, 1, 2}, -1);
    ASSERT_EQ(betti(p, 0, theta), static_cast<long>(components(f, {nx, ny, nz}, theta, false)))
        << "trial " << trial;
    // Euler characteristic of the superlevel set at theta, cubical count: the
    // alternating sum of cubes (products of unit intervals) all of whose vertices are in.
    long chi = 0;
    for (std::int64_t z = 0; z < nz; ++z)
      for (std::int64_t y = 0; y < ny; ++y)
        for (std::int64_t x = 0; x < nx; ++x)
          for (int mask = 0; mask < 8; ++mask) {
            const std::int64_t d[3] = {mask & 1, (mask >> 1) & 1, (mask >> 2) & 1};
            if (x + d[0] >= nx || y + d[1] >= ny || z + d[2] >= nz) continue;
            bool in = true;
            for (int c = 0; c < 8; ++c) {
              if ((c & ~mask) != 0) continue;
              const std::int64_t X = x + (c & 1), Y = y + ((c >> 1) & 1), Z = z + ((c >> 2) & 1);
              in = in && f[static_cast<std::size_t>(X + nx * (Y + ny * Z))] >= theta;
            }
            if (in) chi += (__builtin_popcount(static_cast<unsigned>(mask)) % 2 == 0) ? 1 : -1;
          }
    ASSERT_EQ(betti(p, 0, theta) - betti(p, 1, theta) + betti(p, 2, theta), chi)
        << "trial " << trial;
  }
}

TEST(GudhiOracle, FlagOracleSmallCases) {
  using forcescape::topology::WeightedGraph;
  // A square 0-1-2-3 with strong sides and one weak diagonal: a loop born at the
  // weakest side (2) that dies when the diagonal (1) fills it.
  WeightedGraph g{{{0, 1, 5}, {1, 2, 4}, {2, 3, 3}, {3, 0, 2}, {0, 2, 1}}};
  const auto p = fo::flag(g, DimSet{0, 1}, 0);
  const fo::Points want{{0, 5, 0, true}, {1, 2, 1, false}};
  EXPECT_EQ(fo::diff(p, want), "");
  // Floor above the diagonal: the loop is essential.
  const auto q = fo::flag(g, DimSet{0, 1}, 1.5);
  const fo::Points want_q{{0, 5, 1.5, true}, {1, 2, 1.5, true}};
  EXPECT_EQ(fo::diff(q, want_q), "");
  // A hollow tetrahedron boundary is impossible in a flag complex; an octahedron
  // (K_{2,2,2}) has a 2-cycle: six vertices, all edges but the three antipodal pairs.
  WeightedGraph oct;
  for (int a = 0; a < 6; ++a)
    for (int b = a + 1; b < 6; ++b)
      if (b != a + 3) oct.edges.push_back({a, b, 1});
  const auto o = fo::flag(oct, DimSet{0, 1, 2}, 0);
  const fo::Points want_o{{0, 1, 0, true}, {2, 1, 0, true}};
  EXPECT_EQ(fo::diff(o, want_o), "");
}
