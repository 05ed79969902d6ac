// Representative cycles (topology/representatives.hpp) checked against the definitions,
// with an independent mod-2 linear algebra on small inputs:
//   dim 1: the cycle's boundary is zero mod 2; it is in the complex at its birth and not
//   before; it is not in Z(K before birth) + B(K before death) (so it is a new class that
//   is still alive just before death), and it is in B(K at death) (killed there);
//   essential: never in Z(K before birth) + B(K at the floor);
//   dim 0: the cluster / component is a whole component of the complex just before the
//   death cell, its earliest cell is the birth cell, and at the death cell it joins an
//   older one (union-find written here).
// Inputs: random grids and graphs with many ties, constants, one pixel, disconnected
// graphs, floors (essential classes), a shuffled edge order, and a real photoelastic
// frame (skipped visibly without ../shared/data).
#include "forcescape/topology/representatives.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <tuple>
#include <cstdint>
#include <filesystem>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <vector>

#include "forcescape/imaging/image_io.hpp"
#include "../support/require.hpp"

namespace fs = std::filesystem;
using namespace forcescape::topology;

namespace {

// ---- mod-2 vectors and a span test (Gaussian elimination on the highest set bit)
using Bits = std::vector<std::uint64_t>;
Bits zero_bits(std::size_t n) { return Bits((n + 63) / 64, 0); }
void flip(Bits& b, std::size_t i) { b[i / 64] ^= (std::uint64_t{1} << (i % 64)); }
long highest(const Bits& b) {
  for (std::size_t w = b.size(); w-- > 0;)
    if (b[w]) return static_cast<long>(w * 64 + 63 - static_cast<std::size_t>(__builtin_clzll(b[w])));
  return -1;
}
void xor_into(Bits& a, const Bits& b) {
  for (std::size_t w = 0; w < a.size(); ++w) a[w] ^= b[w];
}
struct Span {
  std::map<long, Bits> rows;  // pivot -> vector
  // reduces v; returns true if v is in the span
  bool reduce(Bits& v) const {
    for (long h = highest(v); h >= 0; h = highest(v)) {
      auto it = rows.find(h);
      if (it == rows.end()) return false;
      xor_into(v, it->second);
    }
    return true;
  }
  bool contains(Bits v) const { return reduce(v); }
  void add(Bits v) {
    if (!reduce(v)) rows.emplace(highest(v), std::move(v));
  }
};
// A basis of the cycles among the columns (chains over `ncols`) with boundaries `bd`
// over `nrows` rows: kernel of the boundary map by elimination with the chain tracked.
std::vector<Bits> cycle_basis(const std::vector<Bits>& bd, const std::vector<std::size_t>& cols, std::size_t ncols) {
  std::map<long, std::pair<Bits, Bits>> piv;  // boundary pivot -> (boundary, chain)
  std::vector<Bits> out;
  for (std::size_t c : cols) {
    Bits b = bd[c], ch = zero_bits(ncols);
    flip(ch, c);
    for (long h = highest(b); h >= 0; h = highest(b)) {
      auto it = piv.find(h);
      if (it == piv.end()) break;
      xor_into(b, it->second.first);
      xor_into(ch, it->second.second);
    }
    const long h = highest(b);
    if (h < 0)
      out.push_back(ch);
    else
      piv.emplace(h, std::make_pair(b, ch));
  }
  return out;
}

// ---- grids: the cubical complex written out cell by cell
struct Complex2D {
  std::int64_t nx, ny, w, h;  // w x h vertex positions
  bool top;
  std::size_t edge_count() const { return static_cast<std::size_t>(2 * w * h); }
  std::size_t edge_id(std::int64_t x, std::int64_t y, int axis) const {
    return static_cast<std::size_t>(((y * w + x) << 1) | axis);
  }
  std::size_t vert_id(std::int64_t x, std::int64_t y) const { return static_cast<std::size_t>(y * w + x); }
  // is the edge there when exactly the pixels with in[p] are?
  bool edge_in(const std::vector<char>& in, std::int64_t x, std::int64_t y, int axis) const {
    auto pix = [&](std::int64_t px, std::int64_t py) {
      return px >= 0 && py >= 0 && px < nx && py < ny && in[static_cast<std::size_t>(px + nx * py)];
    };
    if (top) return axis == 0 ? (pix(x, y - 1) || pix(x, y)) : (pix(x - 1, y) || pix(x, y));
    return axis == 0 ? (pix(x, y) && pix(x + 1, y)) : (pix(x, y) && pix(x, y + 1));
  }
  bool edge_exists(std::int64_t x, std::int64_t y, int axis) const {
    if (x < 0 || y < 0 || x >= w || y >= h) return false;
    return axis == 0 ? x + 1 < w : y + 1 < h;
  }
  // squares: (x, y) lower corner; present with its pixel (top) or its 4 pixels (vertices)
  std::int64_t sq_nx() const { return top ? nx : nx - 1; }
  std::int64_t sq_ny() const { return top ? ny : ny - 1; }
  bool square_in(const std::vector<char>& in, std::int64_t x, std::int64_t y) const {
    auto pix = [&](std::int64_t px, std::int64_t py) { return in[static_cast<std::size_t>(px + nx * py)] != 0; };
    if (top) return pix(x, y);
    return pix(x, y) && pix(x + 1, y) && pix(x, y + 1) && pix(x + 1, y + 1);
  }
  Bits square_boundary(std::int64_t x, std::int64_t y) const {
    Bits b = zero_bits(edge_count());
    flip(b, edge_id(x, y, 0));
    flip(b, edge_id(x, y + 1, 0));
    flip(b, edge_id(x, y, 1));
    flip(b, edge_id(x + 1, y, 1));
    return b;
  }
  Span boundaries(const std::vector<char>& in) const {
    Span s;
    for (std::int64_t y = 0; y < sq_ny(); ++y)
      for (std::int64_t x = 0; x < sq_nx(); ++x)
        if (square_in(in, x, y)) s.add(square_boundary(x, y));
    return s;
  }
  std::vector<Bits> cycles(const std::vector<char>& in) const {
    std::vector<Bits> bd(edge_count(), zero_bits(static_cast<std::size_t>(w * h)));
    std::vector<std::size_t> cols;
    for (std::int64_t y = 0; y < h; ++y)
      for (std::int64_t x = 0; x < w; ++x)
        for (int a = 0; a < 2; ++a) {
          if (!edge_exists(x, y, a) || !edge_in(in, x, y, a)) continue;
          const std::size_t e = edge_id(x, y, a);
          flip(bd[e], vert_id(x, y));
          flip(bd[e], a == 0 ? vert_id(x + 1, y) : vert_id(x, y + 1));
          cols.push_back(e);
        }
    return cycle_basis(bd, cols, edge_count());
  }
};

template <class T>
struct GridCase {
  std::vector<T> v;
  std::int64_t nx, ny;
  CubicalOptions opt;
  bool earlier(std::int64_t p, std::int64_t q) const {
    return v[p] > v[q] || (v[p] == v[q] && p < q);
  }
  std::vector<char> pixels_before(std::int64_t c, bool inclusive) const {
    std::vector<char> in(v.size(), 0);
    for (std::int64_t p = 0; p < nx * ny; ++p)
      in[p] = static_cast<double>(v[p]) >= opt.floor && (earlier(p, c) || (inclusive && p == c));
    return in;
  }
  std::vector<char> pixels_at_floor() const {
    std::vector<char> in(v.size(), 0);
    for (std::size_t p = 0; p < v.size(); ++p) in[p] = static_cast<double>(v[p]) >= opt.floor;
    return in;
  }
};

struct UnionFind {
  std::vector<std::size_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::size_t a, std::size_t b) { parent[find(a)] = find(b); }
};

// UF of the pixels with in[p], 8- or 4-adjacent
UnionFind grid_components(const std::vector<char>& in, std::int64_t nx, std::int64_t ny, bool eight) {
  UnionFind uf(in.size());
  for (std::int64_t y = 0; y < ny; ++y)
    for (std::int64_t x = 0; x < nx; ++x) {
      if (!in[x + nx * y]) continue;
      for (int dy = 0; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if ((dy == 0 && dx <= 0) || (!eight && dx != 0 && dy != 0)) continue;
          const std::int64_t qx = x + dx, qy = y + dy;
          if (qx < 0 || qx >= nx || qy >= ny || !in[qx + nx * qy]) continue;
          uf.unite(static_cast<std::size_t>(x + nx * y), static_cast<std::size_t>(qx + nx * qy));
        }
    }
  return uf;
}

// Checks every representative of `d` against the definitions; `rank_checks` runs the
// linear algebra (small inputs only).
template <class T>
void check_image(const GridCase<T>& gc, const Diagram& d, const std::vector<ImageRepresentative>& reps,
                 bool rank_checks) {
  const bool top = gc.opt.connectivity == Connectivity::top_cells;
  const Complex2D cx{gc.nx, gc.ny, top ? gc.nx + 1 : gc.nx, top ? gc.ny + 1 : gc.ny, top};
  for (const auto& r : reps) {
    const PersistencePoint& p = d.points[r.point];
    SCOPED_TRACE("point " + std::to_string(r.point) + " dim " + std::to_string(p.dim) + " birth cell " +
                 std::to_string(p.birth_cell) + " death cell " + std::to_string(p.death_cell));
    ASSERT_EQ(r.dim, p.dim);
    if (p.dim == 0) {
      ASSERT_TRUE(r.edges.empty());
      ASSERT_TRUE(std::is_sorted(r.pixels.begin(), r.pixels.end()));
      const auto before = p.essential ? gc.pixels_at_floor() : gc.pixels_before(p.death_cell, false);
      UnionFind uf = grid_components(before, gc.nx, gc.ny, top);
      ASSERT_TRUE(before[p.birth_cell]);
      std::vector<std::int64_t> comp;
      for (std::int64_t q = 0; q < gc.nx * gc.ny; ++q)
        if (before[q] && uf.find(q) == uf.find(p.birth_cell)) comp.push_back(q);
      EXPECT_EQ(r.pixels, comp) << "not the whole component of the birth pixel";
      for (std::int64_t q : comp) EXPECT_FALSE(gc.earlier(q, p.birth_cell)) << "older pixel " << q;
      if (!p.essential) {
        const auto at = gc.pixels_before(p.death_cell, true);
        UnionFind uf2 = grid_components(at, gc.nx, gc.ny, top);
        bool older = false;
        for (std::int64_t q = 0; q < gc.nx * gc.ny; ++q)
          older = older || (at[q] && uf2.find(q) == uf2.find(p.birth_cell) && gc.earlier(q, p.birth_cell));
        EXPECT_TRUE(older) << "does not merge into an older cluster at death";
      }
      continue;
    }
    ASSERT_EQ(p.dim, 1);
    ASSERT_FALSE(r.edges.empty());
    // boundary zero mod 2: every vertex of the complex has even degree in the cycle
    std::map<std::pair<std::int64_t, std::int64_t>, int> deg;
    Bits z = zero_bits(cx.edge_count());
    for (const auto& e : r.edges) {
      ASSERT_TRUE(cx.edge_exists(e.x, e.y, e.axis)) << e.x << "," << e.y << "," << e.axis;
      ++deg[{e.x, e.y}];
      ++deg[e.axis == 0 ? std::make_pair(e.x + 1, e.y) : std::make_pair(e.x, e.y + 1)];
      flip(z, cx.edge_id(e.x, e.y, e.axis));
    }
    for (const auto& [v, k] : deg) EXPECT_EQ(k % 2, 0) << "vertex " << v.first << "," << v.second;
    // present at birth, not before
    const auto at_b = gc.pixels_before(p.birth_cell, true), before_b = gc.pixels_before(p.birth_cell, false);
    bool all_in = true, new_edge = false;
    for (const auto& e : r.edges) {
      all_in = all_in && cx.edge_in(at_b, e.x, e.y, e.axis);
      new_edge = new_edge || !cx.edge_in(before_b, e.x, e.y, e.axis);
    }
    EXPECT_TRUE(all_in) << "not in the complex at birth";
    EXPECT_TRUE(new_edge) << "already in the complex before birth";
    if (!rank_checks) continue;
    Span old = cx.boundaries(p.essential ? gc.pixels_at_floor() : gc.pixels_before(p.death_cell, false));
    for (auto& c : cx.cycles(before_b)) old.add(c);
    EXPECT_FALSE(old.contains(z)) << "an older class or a boundary before death";
    if (!p.essential) {
      EXPECT_TRUE(cx.boundaries(gc.pixels_before(p.death_cell, true)).contains(z)) << "not killed at death";
    }
  }
}

std::vector<std::size_t> all_points(const Diagram& d) {
  std::vector<std::size_t> v(d.points.size());
  std::iota(v.begin(), v.end(), 0);
  return v;
}

template <class T>
void run_image_case(GridCase<T> gc, bool rank_checks = true) {
  const Diagram d = cubical_persistence(GridView<T>{gc.v.data(), gc.nx, gc.ny, 1}, gc.opt);
  const auto reps = image_representatives(GridView<T>{gc.v.data(), gc.nx, gc.ny, 1}, d, gc.opt, all_points(d));
  ASSERT_EQ(reps.size(), d.points.size());
  check_image(gc, d, reps, rank_checks);
}

TEST(Representatives, RandomImagesWithTies) {
  std::mt19937 rng(17);
  int n1 = 0, ness = 0;
  for (int it = 0; it < 400; ++it) {
    GridCase<std::uint8_t> gc;
    gc.nx = 1 + static_cast<std::int64_t>(rng() % 9);
    gc.ny = 1 + static_cast<std::int64_t>(rng() % 9);
    const int levels = 2 + static_cast<int>(rng() % 5);
    gc.v.resize(static_cast<std::size_t>(gc.nx * gc.ny));
    for (auto& x : gc.v) x = static_cast<std::uint8_t>(rng() % levels);
    gc.opt.connectivity = (it % 2) ? Connectivity::vertices : Connectivity::top_cells;
    gc.opt.floor = (it % 3 == 0) ? 1.5 : 0;
    gc.opt.dims = DimSet{0, 1};
    const Diagram d = cubical_persistence(GridView<std::uint8_t>{gc.v.data(), gc.nx, gc.ny, 1}, gc.opt);
    for (const auto& p : d.points) {
      n1 += p.dim == 1;
      ness += p.dim == 1 && p.essential;
    }
    SCOPED_TRACE("case " + std::to_string(it));
    run_image_case(gc);
    if (HasFatalFailure()) return;
  }
  EXPECT_GT(n1, 200);  // the cases do exercise holes, and holes that outlive the floor
  EXPECT_GT(ness, 5);
}

TEST(Representatives, FloatImagesNegativeZeroAndConstants) {
  GridCase<float> gc{{0.5f, -0.0f, 0.5f, 0.0f, 2.f, 0.0f, 0.5f, 0.0f, 0.5f}, 3, 3, {}};
  run_image_case(gc);
  GridCase<double> one{{3.0}, 1, 1, {}};
  run_image_case(one);
  for (auto conn : {Connectivity::top_cells, Connectivity::vertices}) {
    GridCase<std::uint16_t> flat{std::vector<std::uint16_t>(30, 7), 6, 5, {}};
    flat.opt.connectivity = conn;
    const Diagram d = cubical_persistence(GridView<std::uint16_t>{flat.v.data(), 6, 5, 1}, flat.opt);
    ASSERT_EQ(d.points.size(), 1u);  // one essential cluster: the whole frame
    const auto reps = image_representatives(GridView<std::uint16_t>{flat.v.data(), 6, 5, 1}, d, flat.opt, {0});
    EXPECT_EQ(reps[0].pixels.size(), 30u);
    run_image_case(flat);
  }
}

TEST(Representatives, RingHoleIsItsBoundary) {
  // a bright ring around a dark 2x1 hole: the cycle is the hole's 6 boundary edges (8-conn)
  const std::vector<std::uint8_t> v = {9, 9, 9, 9, 9, 1, 2, 9, 9, 9, 9, 9};
  GridCase<std::uint8_t> gc{v, 4, 3, {}};
  const Diagram d = cubical_persistence(GridView<std::uint8_t>{v.data(), 4, 3, 1}, gc.opt);
  const auto one = most_persistent(d, 1, 1);
  ASSERT_EQ(one.size(), 1u);
  const auto r = image_representatives(GridView<std::uint8_t>{v.data(), 4, 3, 1}, d, gc.opt, one);
  EXPECT_EQ(r[0].pixels, (std::vector<std::int64_t>{5, 6}));
  EXPECT_EQ(r[0].edges.size(), 6u);
  check_image(gc, d, r, true);
}

TEST(Representatives, BadRequestsAreOneLine) {
  const std::vector<std::uint8_t> v = {1, 5, 1, 5, 1, 5};
  const CubicalOptions opt;
  const Diagram d = cubical_persistence(GridView<std::uint8_t>{v.data(), 3, 2, 1}, opt);
  EXPECT_THROW(image_representatives(GridView<std::uint8_t>{v.data(), 3, 2, 1}, d, opt, {d.size()}),
               std::invalid_argument);
  EXPECT_THROW(image_representatives(GridView<std::uint8_t>{v.data(), 2, 3, 1}, d, opt, {0}), std::invalid_argument);
  std::vector<std::uint8_t> other = {5, 1, 5, 1, 5, 1};
  try {
    image_representatives(GridView<std::uint8_t>{other.data(), 3, 2, 1}, d, opt, all_points(d));
    ADD_FAILURE() << "another grid's diagram was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not this grid's"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(image_representatives(GridView<std::uint8_t>{v.data(), 3, 2, 1}, d, opt, {}).empty());
}

TEST(Representatives, RealPhotoelasticFrame) {
  const fs::path f = fs::path(FORCESCAPE_SHARED_DATA) / "photoelastic/pegs2_step09/Step09-0001.jpg";
  if (!fs::exists(f)) FORCESCAPE_MISSING_DATA() << f;
  const auto img = forcescape::imaging::read_grey_image(f.string(), forcescape::imaging::Channel::green);
  ASSERT_EQ(img.bits, 8);
  GridCase<std::uint8_t> gc{img.u8, img.width, img.height, {}};
  gc.opt.floor = 20;
  const Diagram d = cubical_persistence(GridView<std::uint8_t>{gc.v.data(), gc.nx, gc.ny, 1}, gc.opt);
  std::vector<std::size_t> pick = most_persistent(d, 0, 5);
  for (std::size_t i : most_persistent(d, 1, 5)) pick.push_back(i);
  ASSERT_GE(pick.size(), 6u);
  const auto reps = image_representatives(GridView<std::uint8_t>{gc.v.data(), gc.nx, gc.ny, 1}, d, gc.opt, pick);
  check_image(gc, d, reps, false);  // whole frame: no rank checks (the crops below have them)
  std::size_t longest = 0;
  for (const auto& r : reps) longest = std::max(longest, r.edges.size());
  EXPECT_GT(longest, 8u);
  // 20 x 20 crops around the frame, both connectivities, with the rank checks
  for (std::int64_t c = 0; c < 6; ++c) {
    GridCase<std::uint8_t> crop;
    crop.nx = crop.ny = 20;
    const std::int64_t x0 = (img.width - 20) * c / 5, y0 = (img.height - 20) * (5 - c) / 5;
    for (std::int64_t y = 0; y < 20; ++y)
      for (std::int64_t x = 0; x < 20; ++x) crop.v.push_back(img.u8[(x0 + x) + img.width * (y0 + y)]);
    crop.opt.connectivity = c % 2 ? Connectivity::vertices : Connectivity::top_cells;
    crop.opt.floor = 30;
    SCOPED_TRACE("crop " + std::to_string(c));
    run_image_case(crop);
  }
}

TEST(Representatives, Random3DClustersWithTies) {
  // dim 0 of 3D grids: the cluster is the whole 26- (6-) connected component of the birth
  // voxel among the voxels before the death voxel, the birth voxel its earliest, and at
  // the death voxel it joins an older one (union-find written here)
  std::mt19937 rng(333);
  for (int it = 0; it < 150; ++it) {
    const std::int64_t nx = 1 + rng() % 5, ny = 1 + rng() % 5, nz = 2 + rng() % 3, n = nx * ny * nz;
    std::vector<std::uint8_t> v(static_cast<std::size_t>(n));
    for (auto& x : v) x = static_cast<std::uint8_t>(rng() % 4);
    CubicalOptions opt;
    opt.dims = DimSet{0};
    opt.connectivity = it % 2 ? Connectivity::vertices : Connectivity::top_cells;
    opt.floor = it % 3 == 0 ? 1.5 : 0;
    const bool full = opt.connectivity == Connectivity::top_cells;
    const GridView<std::uint8_t> g{v.data(), nx, ny, nz};
    const Diagram d = cubical_persistence(g, opt);
    const auto reps = image_representatives(g, d, opt, all_points(d));
    auto earlier = [&](std::int64_t p, std::int64_t q) { return v[p] > v[q] || (v[p] == v[q] && p < q); };
    auto components = [&](const std::vector<char>& in) {
      UnionFind uf(v.size());
      for (std::int64_t p = 0; p < n; ++p)
        for (std::int64_t q = p + 1; q < n; ++q) {
          if (!in[p] || !in[q]) continue;
          const std::int64_t dx = std::abs(p % nx - q % nx), dy = std::abs((p / nx) % ny - (q / nx) % ny),
                             dz = std::abs(p / (nx * ny) - q / (nx * ny));
          if (dx > 1 || dy > 1 || dz > 1) continue;
          if (!full && dx + dy + dz != 1) continue;
          uf.unite(static_cast<std::size_t>(p), static_cast<std::size_t>(q));
        }
      return uf;
    };
    for (const auto& r : reps) {
      const auto& p = d.points[r.point];
      SCOPED_TRACE("case " + std::to_string(it) + " point " + std::to_string(r.point));
      std::vector<char> before(v.size());
      for (std::int64_t q = 0; q < n; ++q) before[q] = v[q] >= opt.floor && (p.essential || earlier(q, p.death_cell));
      UnionFind uf = components(before);
      std::vector<std::int64_t> comp;
      for (std::int64_t q = 0; q < n; ++q)
        if (before[q] && uf.find(q) == uf.find(p.birth_cell)) comp.push_back(q);
      EXPECT_EQ(r.pixels, comp);
      for (std::int64_t q : comp) EXPECT_FALSE(earlier(q, p.birth_cell));
      if (!p.essential) {
        before[p.death_cell] = 1;
        UnionFind uf2 = components(before);
        bool older = false;
        for (std::int64_t q = 0; q < n; ++q)
          older = older || (before[q] && uf2.find(q) == uf2.find(p.birth_cell) && earlier(q, p.birth_cell));
        EXPECT_TRUE(older);
      }
    }
  }
}

// The 3D cubical complex written out: cells keyed ((z * H + y) * W + x) * 3 + axis (an edge
// along axis, a face normal to axis), present with the voxels `in` (any adjacent voxel for
// voxels as top cells, all corner voxels for voxels as vertices).
struct Complex3D {
  std::int64_t nx, ny, nz, W, H, D;
  bool top;
  const std::vector<char>* in = nullptr;
  std::size_t keys() const { return static_cast<std::size_t>(3 * W * H * D); }
  std::size_t key(std::int64_t x, std::int64_t y, std::int64_t z, int a) const {
    return static_cast<std::size_t>(((z * H + y) * W + x) * 3 + a);
  }
  bool vox(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return x >= 0 && y >= 0 && z >= 0 && x < nx && y < ny && z < nz && (*in)[static_cast<std::size_t>(x + nx * (y + ny * z))];
  }
  // voxels around a cell with lower corner c spanning the axes in `span` (top cells: the
  // cell is there if one is; vertices: the cell's corners, all needed)
  bool cell(std::array<std::int64_t, 3> c, std::array<bool, 3> span) const {
    for (int a = 0; a < 3; ++a)
      if (c[a] < 0 || c[a] >= (a == 0 ? W : a == 1 ? H : D) || (span[a] && c[a] + 1 >= (a == 0 ? W : a == 1 ? H : D)))
        return false;
    bool any = false, all = true;
    for (int m = 0; m < 8; ++m) {
      std::array<std::int64_t, 3> q = c;
      bool skip = false;
      for (int a = 0; a < 3; ++a) {
        const int bit = (m >> a) & 1;
        if (top) {
          if (span[a] && bit) skip = true;  // top cells: the voxels touching the cell
          if (!span[a]) q[a] -= bit;
        } else {
          if (!span[a] && bit) skip = true;  // vertices: the cell's corners
          if (span[a]) q[a] += bit;
        }
      }
      if (skip) continue;
      const bool v = vox(q[0], q[1], q[2]);
      any = any || v;
      all = all && v;
    }
    return top ? any : all;
  }
  bool edge_in(std::int64_t x, std::int64_t y, std::int64_t z, int a) const {
    return cell({x, y, z}, {a == 0, a == 1, a == 2});
  }
  bool face_in(std::int64_t x, std::int64_t y, std::int64_t z, int a) const {
    return cell({x, y, z}, {a != 0, a != 1, a != 2});
  }
  bool cube_in(std::int64_t x, std::int64_t y, std::int64_t z) const { return cell({x, y, z}, {true, true, true}); }
  std::array<std::size_t, 4> face_edges(std::int64_t x, std::int64_t y, std::int64_t z, int a) const {
    const int u = (a + 1) % 3, v = (a + 2) % 3;  // the two axes spanned
    std::array<std::int64_t, 3> c{x, y, z}, cu = c, cv = c;
    cu[u] += 1;
    cv[v] += 1;
    return {key(c[0], c[1], c[2], u), key(cv[0], cv[1], cv[2], u), key(c[0], c[1], c[2], v), key(cu[0], cu[1], cu[2], v)};
  }
  Bits cube_boundary(std::int64_t x, std::int64_t y, std::int64_t z) const {
    Bits b = zero_bits(keys());
    for (int a = 0; a < 3; ++a) {
      std::array<std::int64_t, 3> c{x, y, z};
      flip(b, key(c[0], c[1], c[2], a));
      c[a] += 1;
      flip(b, key(c[0], c[1], c[2], a));
    }
    return b;
  }
  Span boundaries() const {
    Span sp;
    for (std::int64_t z = 0; z < D; ++z)
      for (std::int64_t y = 0; y < H; ++y)
        for (std::int64_t x = 0; x < W; ++x)
          if (cube_in(x, y, z)) sp.add(cube_boundary(x, y, z));
    return sp;
  }
  std::vector<Bits> cycles() const {  // 2-cycles: kernel of the faces' boundary
    std::vector<Bits> bd(keys(), zero_bits(keys()));
    std::vector<std::size_t> cols;
    for (std::int64_t z = 0; z < D; ++z)
      for (std::int64_t y = 0; y < H; ++y)
        for (std::int64_t x = 0; x < W; ++x)
          for (int a = 0; a < 3; ++a) {
            if (!face_in(x, y, z, a)) continue;
            const std::size_t f = key(x, y, z, a);
            for (std::size_t e : face_edges(x, y, z, a)) flip(bd[f], e);
            cols.push_back(f);
          }
    return cycle_basis(bd, cols, keys());
  }
};

TEST(Representatives, Random3DVoids) {
  // dim 2 of 3D grids: the void's boundary squares have boundary zero mod 2, are there at
  // birth and not all before, are not in Z(before birth) + B(before death), are in B(at death)
  std::mt19937 rng(2222);
  int voids = 0, essential = 0;
  for (int it = 0; it < 200; ++it) {
    const std::int64_t nx = 4 + rng() % 2, ny = 4 + rng() % 2, nz = 3 + rng() % 3, n = nx * ny * nz;
    std::vector<std::uint8_t> v(static_cast<std::size_t>(n));
    for (auto& x : v) x = static_cast<std::uint8_t>(rng() % 3 == 0 ? rng() % 3 : 3 + rng() % 2);
    CubicalOptions opt;
    opt.dims = DimSet{0, 2};
    opt.connectivity = it % 2 ? Connectivity::vertices : Connectivity::top_cells;
    opt.floor = it % 3 == 0 ? 1.5 : 0;
    const bool top = opt.connectivity == Connectivity::top_cells;
    const GridView<std::uint8_t> g{v.data(), nx, ny, nz};
    const Diagram d = cubical_persistence(g, opt);
    std::vector<std::size_t> pts;
    for (std::size_t i = 0; i < d.size(); ++i)
      if (d.points[i].dim == 2) pts.push_back(i);
    const auto reps = image_representatives(g, d, opt, pts);
    auto earlier = [&](std::int64_t p, std::int64_t q) { return v[p] > v[q] || (v[p] == v[q] && p < q); };
    auto upto = [&](std::int64_t c, bool inclusive) {
      std::vector<char> in(v.size());
      for (std::int64_t q = 0; q < n; ++q) in[q] = v[q] >= opt.floor && (c < 0 || earlier(q, c) || (inclusive && q == c));
      return in;
    };
    const std::int64_t W = top ? nx + 1 : nx, H = top ? ny + 1 : ny, D = top ? nz + 1 : nz;
    for (const auto& r : reps) {
      const auto& p = d.points[r.point];
      SCOPED_TRACE("case " + std::to_string(it) + " point " + std::to_string(r.point));
      ++voids;
      essential += p.essential;
      ASSERT_FALSE(r.faces.empty());
      const auto at_b = upto(p.birth_cell, true), before_b = upto(p.birth_cell, false);
      const auto before_d = upto(p.essential ? -1 : p.death_cell, false), at_d = upto(p.essential ? -1 : p.death_cell, true);
      Complex3D cb{nx, ny, nz, W, H, D, top, &at_b}, cbb{nx, ny, nz, W, H, D, top, &before_b};
      Bits z = zero_bits(cb.keys());
      std::map<std::size_t, int> deg;
      bool all_in = true, new_face = false;
      for (const auto& f : r.faces) {
        flip(z, cb.key(f.x, f.y, f.z, f.axis));
        for (std::size_t e : cb.face_edges(f.x, f.y, f.z, f.axis)) ++deg[e];
        all_in = all_in && cb.face_in(f.x, f.y, f.z, f.axis);
        new_face = new_face || !cbb.face_in(f.x, f.y, f.z, f.axis);
      }
      for (const auto& [e, k] : deg) EXPECT_EQ(k % 2, 0) << "edge key " << e;
      EXPECT_TRUE(all_in) << "not in the complex at birth";
      EXPECT_TRUE(new_face) << "all in the complex before birth";
      Complex3D cd{nx, ny, nz, W, H, D, top, &before_d}, cdd{nx, ny, nz, W, H, D, top, &at_d};
      Span old = cd.boundaries();
      for (auto& c : cbb.cycles()) old.add(c);
      EXPECT_FALSE(old.contains(z)) << "an older class or a boundary before death";
      if (!p.essential) {
        EXPECT_TRUE(cdd.boundaries().contains(z)) << "not killed at death";
      }
    }
  }
  EXPECT_GT(voids, 40);
  EXPECT_GT(essential, 3);
  // dim 1 of 3D grids is refused, one line
  std::vector<std::uint8_t> v(27, 5);
  v[13] = 1;
  v[12] = v[14] = 1;
  std::vector<std::uint8_t> ring(5 * 5 * 1 * 3, 0);
  for (std::int64_t x = 1; x < 4; ++x)
    for (std::int64_t y = 1; y < 4; ++y) ring[static_cast<std::size_t>(x + 5 * (y + 5))] = (x == 2 && y == 2) ? 0 : 9;
  const GridView<std::uint8_t> g{ring.data(), 5, 5, 3};
  CubicalOptions opt;
  opt.dims = DimSet{0, 1};
  const Diagram d = cubical_persistence(g, opt);
  std::vector<std::size_t> one;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d.points[i].dim == 1) one.push_back(i);
  ASSERT_FALSE(one.empty());
  EXPECT_THROW(image_representatives(g, d, opt, one), std::invalid_argument);
}

// ---- graphs
struct GraphCase {
  WeightedGraph g;
  FlagOptions opt;
  std::vector<std::int64_t> rank;  // per edge, -1 below the floor
  std::vector<std::array<std::size_t, 3>> tris;  // edge indices
  std::vector<std::int64_t> tri_level;            // rank of the last edge
  void prepare() {
    const auto& E = g.edges;
    std::vector<std::size_t> o;
    for (std::size_t e = 0; e < E.size(); ++e)
      if (E[e].weight >= opt.floor) o.push_back(e);
    std::sort(o.begin(), o.end(), [&](std::size_t a, std::size_t b) {
      auto key = [&](std::size_t e) {
        return std::make_tuple(-E[e].weight, std::min(E[e].u, E[e].v), std::max(E[e].u, E[e].v));
      };
      return key(a) < key(b);
    });
    rank.assign(E.size(), -1);
    for (std::size_t r = 0; r < o.size(); ++r) rank[o[r]] = static_cast<std::int64_t>(r);
    std::map<std::pair<std::int64_t, std::int64_t>, std::size_t> idx;
    std::set<std::int64_t> vs;
    for (std::size_t e : o) {
      idx[{std::min(E[e].u, E[e].v), std::max(E[e].u, E[e].v)}] = e;
      vs.insert(E[e].u);
      vs.insert(E[e].v);
    }
    std::vector<std::int64_t> V(vs.begin(), vs.end());
    for (std::size_t a = 0; a < V.size(); ++a)
      for (std::size_t b = a + 1; b < V.size(); ++b)
        for (std::size_t c = b + 1; c < V.size(); ++c) {
          auto ab = idx.find({V[a], V[b]}), ac = idx.find({V[a], V[c]}), bc = idx.find({V[b], V[c]});
          if (ab == idx.end() || ac == idx.end() || bc == idx.end()) continue;
          tris.push_back({ab->second, ac->second, bc->second});
          tri_level.push_back(std::max({rank[ab->second], rank[ac->second], rank[bc->second]}));
        }
  }
  Bits edges_bits(const std::vector<std::size_t>& es) const {
    Bits b = zero_bits(g.edges.size());
    for (std::size_t e : es) flip(b, e);
    return b;
  }
  Span boundaries_upto(std::int64_t level) const {  // triangles with last edge rank <= level
    Span s;
    for (std::size_t t = 0; t < tris.size(); ++t)
      if (tri_level[t] <= level) s.add(edges_bits({tris[t][0], tris[t][1], tris[t][2]}));
    return s;
  }
  std::vector<Bits> cycles_before(std::int64_t r) const {  // cycles of the edges of rank < r
    std::map<std::int64_t, std::size_t> vid;
    for (const auto& e : g.edges) {
      vid.emplace(e.u, vid.size());
      vid.emplace(e.v, vid.size());
    }
    std::vector<Bits> bd(g.edges.size(), zero_bits(vid.size()));
    std::vector<std::size_t> cols;
    for (std::size_t e = 0; e < g.edges.size(); ++e) {
      flip(bd[e], vid[g.edges[e].u]);
      flip(bd[e], vid[g.edges[e].v]);
      if (rank[e] >= 0 && rank[e] < r) cols.push_back(e);
    }
    return cycle_basis(bd, cols, g.edges.size());
  }
};

void check_graph(const GraphCase& gc, const Diagram& d, const std::vector<GraphRepresentative>& reps) {
  const auto& E = gc.g.edges;
  for (const auto& r : reps) {
    const PersistencePoint& p = d.points[r.point];
    SCOPED_TRACE("point " + std::to_string(r.point) + " dim " + std::to_string(p.dim));
    ASSERT_EQ(r.dim, p.dim);
    ASSERT_TRUE(std::is_sorted(r.contacts.begin(), r.contacts.end()));
    std::set<std::int64_t> parts;
    for (std::size_t e : r.contacts) {
      parts.insert(E[e].u);
      parts.insert(E[e].v);
    }
    EXPECT_EQ(r.particles, std::vector<std::int64_t>(parts.begin(), parts.end()));
    const std::int64_t rb = gc.rank[p.birth_cell];
    const std::int64_t rd = p.essential ? static_cast<std::int64_t>(E.size()) : gc.rank[p.death_cell];
    if (p.dim == 0) {
      UnionFind uf(E.size() * 2 + 2);
      std::map<std::int64_t, std::size_t> vid;
      for (const auto& e : E) {
        vid.emplace(e.u, vid.size());
        vid.emplace(e.v, vid.size());
      }
      for (std::size_t e = 0; e < E.size(); ++e)
        if (gc.rank[e] >= 0 && gc.rank[e] < rd) uf.unite(vid[E[e].u], vid[E[e].v]);
      std::vector<std::size_t> comp;
      const std::size_t root = uf.find(vid[E[p.birth_cell].u]);
      for (std::size_t e = 0; e < E.size(); ++e)
        if (gc.rank[e] >= 0 && gc.rank[e] < rd && uf.find(vid[E[e].u]) == root) comp.push_back(e);
      EXPECT_EQ(r.contacts, comp) << "not the component of the birth contact";
      for (std::size_t e : comp) EXPECT_GE(gc.rank[e], rb) << "an older contact in the component";
      if (!p.essential) {
        uf.unite(vid[E[p.death_cell].u], vid[E[p.death_cell].v]);
        bool older = false;
        for (std::size_t e = 0; e < E.size(); ++e)
          older = older || (gc.rank[e] >= 0 && gc.rank[e] < rb &&
                            uf.find(vid[E[e].u]) == uf.find(vid[E[p.birth_cell].u]));
        EXPECT_TRUE(older) << "does not join an older component at death";
      }
      continue;
    }
    ASSERT_EQ(p.dim, 1);
    std::map<std::int64_t, int> deg;
    std::int64_t latest = -1;
    for (std::size_t e : r.contacts) {
      ++deg[E[e].u];
      ++deg[E[e].v];
      latest = std::max(latest, gc.rank[e]);
      EXPECT_GE(gc.rank[e], 0) << "a contact below the floor";
    }
    for (const auto& [v, k] : deg) EXPECT_EQ(k % 2, 0) << "particle " << v << ": boundary not zero";
    EXPECT_EQ(latest, rb) << "present before birth or not at it";
    const Bits z = gc.edges_bits(r.contacts);
    Span old = gc.boundaries_upto(p.essential ? static_cast<std::int64_t>(E.size()) : rd - 1);
    for (auto& c : gc.cycles_before(rb)) old.add(c);
    EXPECT_FALSE(old.contains(z)) << "an older class or a boundary before death";
    if (!p.essential) {
      EXPECT_TRUE(gc.boundaries_upto(rd).contains(z)) << "not a boundary at death";
    }
  }
}

GraphCase random_graph(std::mt19937& rng, int n, double p, int levels, std::int64_t id0) {
  GraphCase gc;
  std::uniform_real_distribution<double> u(0, 1);
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      if (u(rng) < p)
        gc.g.edges.push_back({id0 + 3 * b, id0 + 3 * a, static_cast<double>(1 + rng() % levels)});
  return gc;
}

TEST(Representatives, RandomGraphsWithTies) {
  std::mt19937 rng(1717);
  int n1 = 0, ness = 0;
  for (int it = 0; it < 300; ++it) {
    GraphCase gc = random_graph(rng, 4 + static_cast<int>(rng() % 8), 0.25 + 0.5 * (it % 3) / 2.0,
                                1 + static_cast<int>(rng() % 4), 5);
    if (it % 4 == 0) {  // disconnected: a second blob with other ids
      GraphCase more = random_graph(rng, 5, 0.6, 3, 1000);
      gc.g.edges.insert(gc.g.edges.end(), more.g.edges.begin(), more.g.edges.end());
    }
    gc.opt.floor = (it % 5 == 1) ? 2 : 0;
    gc.opt.dims = DimSet{0, 1};
    gc.prepare();
    const Diagram d = flag_persistence(gc.g, gc.opt);
    for (const auto& q : d.points) {
      n1 += q.dim == 1;
      ness += q.dim == 1 && q.essential;
    }
    SCOPED_TRACE("case " + std::to_string(it));
    const auto reps = graph_representatives(gc.g, d, gc.opt, all_points(d));
    ASSERT_EQ(reps.size(), d.size());
    check_graph(gc, d, reps);
    if (HasFatalFailure()) return;
  }
  EXPECT_GT(n1, 100);
  EXPECT_GT(ness, 20);
}

TEST(Representatives, GraphEdgeOrderDoesNotMatter) {
  std::mt19937 rng(4);
  for (int it = 0; it < 40; ++it) {
    GraphCase gc = random_graph(rng, 10, 0.35, 2, 0);
    const Diagram d = flag_persistence(gc.g, gc.opt);
    WeightedGraph s = gc.g;
    std::vector<std::size_t> perm(s.edges.size());
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);
    for (std::size_t k = 0; k < perm.size(); ++k) {
      s.edges[k] = gc.g.edges[perm[k]];
      if (k % 2) std::swap(s.edges[k].u, s.edges[k].v);
    }
    const Diagram ds = flag_persistence(s, gc.opt);
    ASSERT_EQ(d.size(), ds.size());
    const auto a = graph_representatives(gc.g, d, gc.opt, all_points(d));
    const auto b = graph_representatives(s, ds, gc.opt, all_points(ds));
    // points with equal values may come in another order (their cells are indices into
    // the edge list): match them by dimension and birth contact
    using Pairs = std::set<std::pair<std::int64_t, std::int64_t>>;
    auto pair_of = [](const WeightedGraph& g, std::size_t e) {
      return std::make_pair(std::min(g.edges[e].u, g.edges[e].v), std::max(g.edges[e].u, g.edges[e].v));
    };
    auto table = [&](const WeightedGraph& g, const Diagram& dd, const std::vector<GraphRepresentative>& reps) {
      std::map<std::tuple<int, std::int64_t, std::int64_t>, std::pair<Pairs, std::vector<std::int64_t>>> out;
      for (const auto& r : reps) {
        const auto& p = dd.points[r.point];
        const auto bp = pair_of(g, static_cast<std::size_t>(p.birth_cell));
        Pairs ps;
        for (std::size_t e : r.contacts) ps.insert(pair_of(g, e));
        EXPECT_TRUE(out.emplace(std::make_tuple(p.dim, bp.first, bp.second), std::make_pair(ps, r.particles)).second);
      }
      return out;
    };
    EXPECT_EQ(table(gc.g, d, a), table(s, ds, b)) << "case " << it;
  }
}

TEST(Representatives, GraphBadRequests) {
  WeightedGraph g{{{0, 1, 3}, {1, 2, 3}, {0, 2, 1}, {2, 3, 2}, {0, 3, 2}}};
  FlagOptions opt;
  opt.dims = DimSet{0, 1, 2};
  const Diagram d = flag_persistence(g, opt);
  EXPECT_THROW(graph_representatives(g, d, opt, {d.size()}), std::invalid_argument);
  WeightedGraph other{{{0, 1, 1}, {1, 2, 2}, {0, 2, 3}, {2, 3, 5}, {0, 3, 4}}};
  EXPECT_THROW(graph_representatives(other, d, opt, all_points(d)), std::invalid_argument);
  Diagram two = d;
  two.points.push_back(PersistencePoint{3, 1, 0, 2, 2, false});
  EXPECT_THROW(graph_representatives(g, two, opt, {two.size() - 1}), std::invalid_argument);
  GraphCase gc{g, FlagOptions{}, {}, {}, {}};
  gc.prepare();
  const Diagram d1 = flag_persistence(g, gc.opt);
  check_graph(gc, d1, graph_representatives(g, d1, gc.opt, all_points(d1)));
}

}  // namespace
