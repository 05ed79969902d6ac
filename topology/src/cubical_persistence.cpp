// Superlevel cubical persistence of 2D/3D grids (see cubical_persistence.hpp).
//
// Outline:
//   1. pad the grid by one sentinel cell on every side and sort the cells once:
//      value descending, linear index ascending (counting sort for 8/16-bit input,
//      LSD radix sort of order-preserving keys for float/double). rank[c] = position.
//   2. dim 0: union-find over the cells in that order with the primal connectivity;
//      a component's root is its oldest cell (elder rule), so the root is its birth.
//   3. top dimension (1 in 2D, 2 in 3D): Alexander duality. A hole/void of the
//      superlevel set is a bounded component of its complement under the dual
//      connectivity (8<->4 in 2D, 26<->6 in 3D). Union-find in reverse order with all
//      sentinels glued into one exterior component (oldest of all); a complement
//      component born at m that merges at p is the superlevel class (birth v(p),
//      death v(m)).
//   4. dim 1 of 3D grids: a reduction over the cubical complex (cubical_h1_3d.cpp).
//   3D grids with voxels as top cells do 2-4 in two sweeps instead (cubical_3d_top.cpp);
//   `reference_algorithm` keeps them on the passes above (a differential check).
//   5. the floor: computing on the full filtration and truncating at the floor gives
//      the persistence of the truncated filtration: births below the floor vanish,
//      deaths below it become essential with death = floor.
#include <algorithm>
#include <array>
#include <cstring>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <functional>
#include <type_traits>
#include <vector>

#include "cubical_internal.hpp"
#include "desc_key.hpp"
#include "forcescape/common/cancel.hpp"
#include "huge_pages.hpp"
#include "forcescape/common/out_of_memory.hpp"
#include "forcescape/common/parallel.hpp"
#include "forcescape/common/radix_sort.hpp"
#include "forcescape/common/union_find.hpp"
#include "forcescape/topology/cubical_persistence.hpp"

namespace forcescape::topology {
namespace detail {

PaddedLayout::PaddedLayout(std::int64_t nx_, std::int64_t ny_, std::int64_t nz_)
    : nx(nx_), ny(ny_), nz(nz_), three_d(nz_ > 1) {
  W = nx + 2;
  H = ny + 2;
  D = three_d ? nz + 2 : 1;
  WH = W * H;
  size = WH * D;
}

// 3D, voxels as top cells: dims 0, 1, 2 appended to p0, p1, p2 (cubical_3d_top.cpp).
template <class T>
void cubical_3d_top(const T* data, std::int64_t nx, std::int64_t ny, std::int64_t nz, bool want0, bool want1,
                    bool want2, double floor, std::vector<PersistencePoint>& p0, std::vector<PersistencePoint>& p1,
                    std::vector<PersistencePoint>& p2);

namespace {


template <class T, class F>
void for_each_cell(const PaddedLayout& L, F&& f) {
  // f(unpadded index, padded index), in ascending linear order.
  std::int64_t u = 0;
  for (std::int64_t z = 0; z < L.nz; ++z)
    for (std::int64_t y = 0; y < L.ny; ++y) {
      std::int64_t base = L.pad(0, y, z);
      for (std::int64_t x = 0; x < L.nx; ++x, ++u) f(u, base + x);
    }
}

// Counting sort for 8/16-bit values: one histogram pass, one placement pass.
template <class T>
void counting_order(const GridView<T>& g, const PaddedLayout& L, std::vector<std::uint32_t>& order) {
  constexpr std::size_t K = std::size_t(1) << (8 * sizeof(T));
  std::vector<std::uint32_t> start(K + 1, 0);
  for (std::int64_t i = 0; i < g.size(); ++i) ++start[K - 1 - g.data[i]];
  std::uint32_t acc = 0;
  for (std::size_t k = 0; k < K; ++k) {
    std::uint32_t c = start[k];
    start[k] = acc;
    acc += c;
  }
  order.resize(static_cast<std::size_t>(g.size()));
  for_each_cell<T>(L, [&](std::int64_t u, std::int64_t p) {
    order[start[K - 1 - g.data[u]]++] = static_cast<std::uint32_t>(p);
  });
}

// LSD radix sort (16-bit digits) of (key, padded index); stable, so equal keys keep
// ascending index order.
template <class T>
void radix_order(const GridView<T>& g, const PaddedLayout& L, std::vector<std::uint32_t>& order) {
  using Key = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
  const std::size_t n = static_cast<std::size_t>(g.size());
  std::vector<Key> keys(n);
  std::vector<std::uint32_t> idx(n);
  for_each_cell<T>(L, [&](std::int64_t u, std::int64_t p) {
    keys[static_cast<std::size_t>(u)] = desc_key(g.data[u]);
    idx[static_cast<std::size_t>(u)] = static_cast<std::uint32_t>(p);
  });
  common::sort_keys_with_index(keys, idx);
  order.swap(idx);
}

template <class T>
void check_finite(const GridView<T>& g) {
  if constexpr (std::is_floating_point_v<T>) {
    for (std::int64_t i = 0; i < g.size(); ++i)
      if (!std::isfinite(g.data[i]))
        throw std::invalid_argument("non-finite value at cell " + std::to_string(i) + " (x=" +
                                    std::to_string(i % g.nx) + ", y=" +
                                    std::to_string((i / g.nx) % g.ny) + ")");
  }
}

// Neighbour offsets in the padded layout.
std::vector<std::int64_t> offsets(const PaddedLayout& L, bool full) {
  std::vector<std::int64_t> off;
  const int zr = L.three_d ? 1 : 0;
  for (int dz = -zr; dz <= zr; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        int nonzero = (dx != 0) + (dy != 0) + (dz != 0);
        if (nonzero == 0) continue;
        if (!full && nonzero != 1) continue;
        off.push_back(dx + dy * L.W + dz * L.WH);
      }
  return off;
}

template <class T>
struct Engine {
  const GridView<T>& g;
  const PaddedLayout& L;
  const std::vector<std::uint32_t>& order;  // padded indices, filtration order
  const std::vector<std::uint32_t>& rank;   // rank[padded]; sentinels: UINT32_MAX
  double floor;

  double value(std::uint32_t p) const { return static_cast<double>(g.data[L.unpad(p)]) + 0.0; }

  // dim 0: union-find in filtration order over cells with value >= floor.
  void primal(const std::vector<std::int64_t>& off, std::vector<PersistencePoint>& out) const {
    const std::size_t n = order.size();
    std::size_t m = n;  // cells at or above the floor form a prefix of the order
    while (m > 0 && value(order[m - 1]) < floor) --m;
    std::vector<std::uint32_t> parent(static_cast<std::size_t>(L.size));
    std::uint32_t* par = parent.data();
    const std::uint32_t* rk = rank.data();
    for (std::size_t i = 0; i < m; ++i) {
      if ((i & 4095) == 0) common::poll_cancel();
      const std::uint32_t p = order[i];
      const std::uint32_t rp = static_cast<std::uint32_t>(i);
      par[p] = p;
      std::uint32_t root = p;
      for (std::int64_t o : off) {
        const std::uint32_t q = static_cast<std::uint32_t>(p + o);
        if (rk[q] >= rp) continue;  // not yet entered (or a sentinel)
        std::uint32_t r = common::find_root(par, q);
        if (r == root) continue;
        // Elder rule: the younger root (larger rank) dies here.
        std::uint32_t young = rk[r] < rk[root] ? root : r;
        std::uint32_t old = young == r ? root : r;
        double b = value(young), d = value(p);
        if (b > d) out.push_back({b, d, L.unpad(young), L.unpad(p), 0, false});
        par[young] = old;
        root = old;
      }
    }
    for (std::size_t i = 0; i < m; ++i) {
      const std::uint32_t p = order[i];
      if (par[p] != p) continue;
      double b = value(p);
      if (b > floor) out.push_back({b, floor, L.unpad(p), -1, 0, true});
    }
  }

  // Top dimension by duality: reverse order, dual connectivity, exterior = sentinels.
  void dual(const std::vector<std::int64_t>& off, int dim, std::vector<PersistencePoint>& out) const {
    const std::size_t n = order.size();
    constexpr std::uint32_t kExterior = 0;  // padded cell 0 is always a sentinel
    std::vector<std::uint32_t> parent(static_cast<std::size_t>(L.size), kExterior);
    std::uint32_t* par = parent.data();
    const std::uint32_t* rk = rank.data();
    for (std::size_t j = n; j-- > 0;) {
      if ((j & 4095) == 0) common::poll_cancel();
      const std::uint32_t p = order[j];
      const std::uint32_t rp = static_cast<std::uint32_t>(j);
      par[p] = p;
      std::uint32_t root = p;
      for (std::int64_t o : off) {
        const std::uint32_t q = static_cast<std::uint32_t>(p + o);
        if (rk[q] <= rp) continue;  // not yet in the complement
        std::uint32_t r = rk[q] == kSentinel ? kExterior : common::find_root(par, q);
        if (r == root) continue;
        // Complement elder rule: later in the superlevel order = older; exterior oldest.
        auto older = [&](std::uint32_t a, std::uint32_t b) {
          if (a == kExterior) return true;
          if (b == kExterior) return false;
          return rk[a] > rk[b];
        };
        std::uint32_t young = older(r, root) ? root : r;
        std::uint32_t old = young == r ? root : r;
        double b = value(p), d = value(young);
        if (b > d && b >= floor) {
          if (d >= floor)
            out.push_back({b, d, L.unpad(p), L.unpad(young), dim, false});
          else if (b > floor)
            out.push_back({b, floor, L.unpad(p), -1, dim, true});
        }
        par[young] = old;
        root = old;
      }
    }
  }
};

template <class T>
Diagram compute(const GridView<T>& g, const CubicalOptions& opt) {
  if (g.nx < 0 || g.ny < 0 || g.nz < 0) throw std::invalid_argument("negative grid extent");
  if (!std::isfinite(opt.floor)) throw std::invalid_argument("the floor must be finite");
  Diagram dg;
  dg.cell_kind = CellKind::grid;
  dg.shape = {g.nx, g.ny, g.nz};
  dg.floor = opt.floor;
  const bool three_d = g.nz > 1;
  const int top = three_d ? 3 : 2;
  for (int d = 0; d < 32; ++d)
    if (opt.dims.has(d) && d >= top)
      throw std::invalid_argument("dimension " + std::to_string(d) + " is not below the grid's dimension " +
                                  std::to_string(top));
  if (g.size() == 0 || opt.dims.empty()) return dg;
  check_finite(g);
  // The 2D path labels pixels with 31-bit ids; larger frames (46k x 46k) take the
  // reference path, which addresses 2^32 cells.
  if (!three_d && !opt.reference_algorithm && g.size() < (std::int64_t{1} << 31)) {
    // threads = 0: every core on frames of 2^16 pixels or more; an explicit count
    // always splits (min(threads, rows) strips), so that small grids test the cuts.
    const unsigned threads = opt.threads != 0 ? opt.threads
                             : g.size() >= (1 << 16) ? common::thread_count(0u) : 1u;
    const bool sorted = cubical_2d_fast(g.data, g.nx, g.ny, opt.connectivity == Connectivity::top_cells,
                                        opt.dims.has(0), opt.dims.has(1), opt.floor, threads, dg.points);
    if (!sorted) dg.canonicalize();
    return dg;
  }
  PaddedLayout L(g.nx, g.ny, g.nz);
  if (L.size >= static_cast<std::int64_t>(kSentinel))
    throw std::invalid_argument("grid too large (more than 2^32 cells)");
  if (three_d && opt.connectivity == Connectivity::top_cells && !opt.reference_algorithm) {
    // Voxels as top cells: two sweeps (cubical_3d_top.cpp), one thread, any `threads`.
    std::vector<PersistencePoint> p0, p1, p2;
    cubical_3d_top(g.data, g.nx, g.ny, g.nz, opt.dims.has(0), opt.dims.has(1), opt.dims.has(2), opt.floor,
                   p0, p1, p2);
    dg.points.reserve(p0.size() + p1.size() + p2.size());
    dg.points.insert(dg.points.end(), p0.begin(), p0.end());
    dg.points.insert(dg.points.end(), p1.begin(), p1.end());
    dg.points.insert(dg.points.end(), p2.begin(), p2.end());
    dg.canonicalize();
    return dg;
  }

  std::vector<std::uint32_t> order;
  if constexpr (std::is_integral_v<T>)
    counting_order(g, L, order);
  else
    radix_order(g, L, order);
  std::vector<std::uint32_t> rank(static_cast<std::size_t>(L.size), kSentinel);
  for (std::size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<std::uint32_t>(i);

  Engine<T> eng{g, L, order, rank, opt.floor};
  const bool top_cells = opt.connectivity == Connectivity::top_cells;
  const auto primal_off = offsets(L, top_cells);
  const auto dual_off = offsets(L, !top_cells);
  const int dual_dim = top - 1;

  std::vector<PersistencePoint> p0, ptop, p1;
  const bool want0 = opt.dims.has(0), want_top = opt.dims.has(dual_dim);
  const bool want_mid = three_d && opt.dims.has(1);
  const unsigned jobs = unsigned(want0) + unsigned(want_top) + unsigned(want_mid);
  const bool parallel = opt.threads != 1 && jobs > 1 && g.size() >= (1 << 16);
  // Tasks longest first (3D dim 1 is the reduction), so that two threads balance.
  std::vector<std::function<void()>> tasks;
  if (want_mid)  // the middle dimension of a 3D grid needs the cubical complex itself
    tasks.emplace_back([&] {
      cubical_h1_3d(order, rank, L, [&](std::uint32_t p) { return eng.value(p); }, top_cells,
                    opt.floor, p1);
    });
  if (want0) tasks.emplace_back([&] { eng.primal(primal_off, p0); });
  if (want_top) tasks.emplace_back([&] { eng.dual(dual_off, dual_dim, ptop); });
  common::parallel_for(tasks.size(), !parallel ? 1u : opt.threads == 0 ? jobs : opt.threads,
                       [&](std::size_t i) { tasks[i](); });
  dg.points.reserve(p0.size() + ptop.size() + p1.size());
  dg.points.insert(dg.points.end(), p0.begin(), p0.end());
  dg.points.insert(dg.points.end(), p1.begin(), p1.end());
  dg.points.insert(dg.points.end(), ptop.begin(), ptop.end());
  dg.canonicalize();
  return dg;
}

// Rough peak of compute() in bytes, from the measured peaks (docs/benchmarks-topology.md:
// 2048^2 frame, dims 0,1: ~36 B/pixel, dims 0: ~21; 128^3 and 256^3, dims 0,1,2:
// ~33 B/voxel): the 2D path ~20 B/pixel per pass (labels, candidates, saddle records,
// points); the reference/3D path 8 B/cell (order, rank) + 4 per union-find pass +
// ~20 for the 3D dim-1 reduction.
template <class T>
double estimate_bytes(const GridView<T>& g, const CubicalOptions& opt) {
  const double n = static_cast<double>(g.nx) * static_cast<double>(g.ny) * static_cast<double>(g.nz);
  const bool three_d = g.nz > 1;
  const int top = three_d ? 3 : 2;
  const int passes = int(opt.dims.has(0)) + int(opt.dims.has(top - 1));
  if (!three_d && !opt.reference_algorithm) return n * 20.0 * passes;
  const double cells = static_cast<double>(g.nx + 2) * static_cast<double>(g.ny + 2) *
                       (three_d ? static_cast<double>(g.nz + 2) : 1.0);
  if (three_d && opt.connectivity == Connectivity::top_cells)  // order, rank, union-find, 3 x 3 bits
    return cells * 13.5;
  return cells * (8.0 + 4.0 * passes + (three_d && opt.dims.has(1) ? 20.0 : 0.0));
}

// compute(), with an out-of-memory failure (in any pass, on any thread) said as one line:
// what was being built and about how much it needs.
template <class T>
Diagram compute_reporting(const GridView<T>& g, const CubicalOptions& opt) {
  try {
    return compute(g, opt);
  } catch (const std::bad_alloc& e) {
    std::string what = "the cubical complex of " + std::to_string(g.nx) + "x" + std::to_string(g.ny);
    what += g.nz > 1 ? "x" + std::to_string(g.nz) + " voxels" : " pixels";
    common::rethrow_out_of_memory(e, what, estimate_bytes(g, opt));
  }
}

}  // namespace
}  // namespace detail

Diagram cubical_persistence(GridView<std::uint8_t> g, const CubicalOptions& o) {
  return detail::compute_reporting(g, o);
}
Diagram cubical_persistence(GridView<std::uint16_t> g, const CubicalOptions& o) {
  return detail::compute_reporting(g, o);
}
Diagram cubical_persistence(GridView<float> g, const CubicalOptions& o) {
  return detail::compute_reporting(g, o);
}
Diagram cubical_persistence(GridView<double> g, const CubicalOptions& o) {
  return detail::compute_reporting(g, o);
}

}  // namespace forcescape::topology
