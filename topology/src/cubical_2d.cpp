// Fast path for 2D grids: dims 0 and 1 without sorting the pixels.
//
// Every question the union-find asks about a pixel's neighbourhood ("which neighbours
// entered before me, and are they already connected around me?") depends only on the
// total order (value desc, index asc), not on the processing order. So one raster
// scan -- sequential, cache friendly -- classifies each pixel by the mask of its 8
// neighbours that come earlier, using two 256-entry tables:
//   * no earlier neighbour: a local maximum (a dim-0 birth), a root;
//   * one local component of earlier neighbours: regular, no topological event; its
//     parent pointer goes to an earlier neighbour (an ascending forest);
//   * two or more: a saddle candidate, queued.
// Only the queued saddles (a few per cent of the pixels) are then sorted and run through
// union-find with the elder rule; find() walks the ascending forest with path halving.
// The dual pass (top dimension, Alexander duality) is the same scan read the other way:
// a neighbour is earlier in the complement filtration iff it is later in the primal one,
// pixels outside the image are the exterior, and the adjacency is the dual one.
// This gives exactly the pairs of the plain union-find over the sorted pixels (the
// reference path in cubical_persistence.cpp, which the tests compare against).
#include <algorithm>
#include <array>
#include <cstdint>
#include <thread>
#include <type_traits>
#include <vector>

#include "cubical_internal.hpp"

namespace forcescape::topology::detail {
namespace {

// Ring positions: 0 N, 1 NE, 2 E, 3 SE, 4 S, 5 SW, 6 W, 7 NW.
constexpr int kDx[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr int kDy[8] = {-1, -1, 0, 1, 1, 1, 0, -1};

// Local components of a set of ring neighbours and one representative of each.
struct RingClass {
  std::uint8_t count = 0;
  std::array<std::uint8_t, 4> rep{};
  // A member of the first component already visited by the raster scan (N, NE, W, NW),
  // or 255: the scan can then copy that pixel's pointer and keep chains short.
  std::uint8_t rep_prev = 255;
};

// adjacency8: ring neighbours i, j are adjacent if they are 8-adjacent pixels
// (consecutive on the ring, or two edge neighbours around a corner); otherwise
// 4-adjacent (consecutive only). A component under 4-adjacency that holds no edge
// neighbour does not touch the centre pixel and is not counted.
std::array<RingClass, 256> make_table(bool adjacency8) {
  std::array<RingClass, 256> table{};
  for (int mask = 0; mask < 256; ++mask) {
    int label[8];
    for (int& l : label) l = -1;
    RingClass rc;
    int n_labels = 0;
    for (int s = 0; s < 8; ++s) {
      if (!((mask >> s) & 1) || label[s] >= 0) continue;
      // Flood the component of s (labels count every component, touching or not).
      int stack[8], top = 0, comp = n_labels++;
      bool touches = false;
      int rep = -1;
      stack[top++] = s;
      label[s] = comp;
      while (top > 0) {
        int i = stack[--top];
        if (i % 2 == 0) {
          touches = true;
          if (rep < 0) rep = i;
        }
        for (int j = 0; j < 8; ++j) {
          if (!((mask >> j) & 1) || label[j] >= 0) continue;
          int diff = (i - j + 8) % 8;
          bool adj = diff == 1 || diff == 7 ||
                     (adjacency8 && diff == 2 && i % 2 == 0 && j % 2 == 0);
          if (adj) {
            label[j] = comp;
            stack[top++] = j;
          }
        }
      }
      if (adjacency8) {
        touches = true;
        if (rep < 0) rep = s;
      }
      if (touches) {
        if (rc.count == 0)
          for (int j : {0, 1, 6, 7})
            if (label[j] == comp) {
              rc.rep_prev = static_cast<std::uint8_t>(j);
              break;
            }
        rc.rep[rc.count++] = static_cast<std::uint8_t>(rep);
      }
    }
    table[static_cast<std::size_t>(mask)] = rc;
  }
  return table;
}

const std::array<RingClass, 256>& table8() {
  static const auto t = make_table(true);
  return t;
}
const std::array<RingClass, 256>& table4() {
  static const auto t = make_table(false);
  return t;
}

inline std::uint32_t find_root(std::uint32_t* parent, std::uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

template <class T>
class Grid2D {
 public:
  Grid2D(const T* v, std::int64_t nx, std::int64_t ny) : v_(v), nx_(nx), ny_(ny) {}

  double value(std::uint32_t p) const { return static_cast<double>(v_[p]) + 0.0; }
  // Strict total order of the filtration: earlier = larger value, then smaller index.
  bool earlier(std::uint32_t a, std::uint32_t b) const {
    return v_[a] > v_[b] || (v_[a] == v_[b] && a < b);
  }

  // Bit i set: ring neighbour i exists and is earlier than p. `outside`: bit i set if
  // ring neighbour i lies outside the image.
  void masks(std::int64_t x, std::int64_t y, std::uint8_t& earlier_mask,
             std::uint8_t& outside) const {
    const std::int64_t p = x + nx_ * y;
    const T vp = v_[p];
    earlier_mask = 0;
    outside = 0;
    if (x > 0 && y > 0 && x + 1 < nx_ && y + 1 < ny_) {
      const T* r0 = v_ + p - nx_;
      const T* r1 = v_ + p;
      const T* r2 = v_ + p + nx_;
      // Neighbours before p in index order win ties (>=), those after need (>).
      earlier_mask = static_cast<std::uint8_t>(
          (r0[0] >= vp) | ((r0[1] >= vp) << 1) | ((r1[1] > vp) << 2) | ((r2[1] > vp) << 3) |
          ((r2[0] > vp) << 4) | ((r2[-1] > vp) << 5) | ((r1[-1] >= vp) << 6) |
          ((r0[-1] >= vp) << 7));
      return;
    }
    for (int i = 0; i < 8; ++i) {
      const std::int64_t qx = x + kDx[i], qy = y + kDy[i];
      if (qx < 0 || qy < 0 || qx >= nx_ || qy >= ny_) {
        outside |= static_cast<std::uint8_t>(1u << i);
        continue;
      }
      const std::int64_t q = qx + nx_ * qy;
      if (v_[q] > vp || (v_[q] == vp && q < p)) earlier_mask |= static_cast<std::uint8_t>(1u << i);
    }
  }
  std::int64_t neighbour(std::int64_t x, std::int64_t y, int i) const {
    return (x + kDx[i]) + nx_ * (y + kDy[i]);
  }
  std::int64_t nx() const { return nx_; }
  std::int64_t ny() const { return ny_; }
  const T* data() const { return v_; }

 private:
  const T* v_;
  std::int64_t nx_, ny_;
};

// Saddles sorted into filtration order (value desc, index asc). They are collected in
// index order, so a stable bucket sort by value suffices for 8/16-bit input.
template <class T>
void sort_saddles(const T* v, std::vector<std::uint32_t>& s) {
  if constexpr (std::is_integral_v<T>) {
    constexpr std::size_t K = std::size_t(1) << (8 * sizeof(T));
    std::vector<std::uint32_t> start(K + 1, 0);
    for (std::uint32_t p : s) ++start[K - v[p]];
    for (std::size_t k = 1; k <= K; ++k) start[k] += start[k - 1];
    std::vector<std::uint32_t> out(s.size());
    for (std::uint32_t p : s) out[start[K - 1 - v[p]]++] = p;
    s.swap(out);
  } else {
    std::sort(s.begin(), s.end(), [v](std::uint32_t a, std::uint32_t b) {
      return v[a] > v[b] || (v[a] == v[b] && a < b);
    });
  }
}

struct Pass {
  std::vector<std::uint32_t> parent;
  std::vector<std::uint32_t> saddles;
};

// One raster scan: parent pointers (roots for local extrema) and the saddle queue for
// either the primal (dual = false) or the dual pass.
template <class T>
void scan(const Grid2D<T>& g, bool dual, const std::array<RingClass, 256>& table,
          std::uint32_t exterior, Pass& out) {
  const std::int64_t nx = g.nx(), ny = g.ny();
  out.parent.resize(static_cast<std::size_t>(nx * ny) + (dual ? 1 : 0));
  if (dual) out.parent[exterior] = exterior;
  std::uint32_t* par = out.parent.data();
  for (std::int64_t y = 0; y < ny; ++y) {
    for (std::int64_t x = 0; x < nx; ++x) {
      std::uint8_t em, outside;
      g.masks(x, y, em, outside);
      // Dual: a neighbour entered the complement before p iff it is later in the primal
      // order; pixels outside the image are the exterior, always present.
      const std::uint8_t mask = dual ? static_cast<std::uint8_t>(~em) : em;
      const RingClass& rc = table[mask];
      const auto p = static_cast<std::uint32_t>(x + nx * y);
      if (rc.count == 0) {
        par[p] = p;
        continue;
      }
      const int r = rc.rep[0];
      const int rp = rc.rep_prev;
      // Pointer jumping at scan time: a neighbour the scan has already visited passes on
      // its own pointer (earlier still in the filtration), so ascending chains through
      // plateaus and slopes stay short and find() rarely misses the cache.
      if (rp != 255 && !((outside >> rp) & 1))
        par[p] = par[g.neighbour(x, y, rp)];
      else
        par[p] = ((outside >> r) & 1) ? exterior : static_cast<std::uint32_t>(g.neighbour(x, y, r));
      if (rc.count >= 2) out.saddles.push_back(p);
    }
  }
}

}  // namespace

template <class T>
void cubical_2d_fast(const T* values, std::int64_t nx, std::int64_t ny, bool top_cells,
                     bool want0, bool want1, double floor, bool parallel,
                     std::vector<PersistencePoint>& p0, std::vector<PersistencePoint>& p1) {
  const Grid2D<T> g(values, nx, ny);
  const auto n = static_cast<std::uint32_t>(nx * ny);
  const std::uint32_t exterior = n;
  // Primal adjacency: 8 for pixels as top cells, 4 for pixels as vertices; dual: the other.
  const auto& primal_table = top_cells ? table8() : table4();
  const auto& dual_table = top_cells ? table4() : table8();

  auto primal = [&] {
    Pass ps;
    scan(g, false, primal_table, exterior, ps);
    sort_saddles(values, ps.saddles);
    std::uint32_t* par = ps.parent.data();
    for (std::uint32_t p : ps.saddles) {
      const double vp = g.value(p);
      if (vp < floor) break;  // saddles are sorted by value: the rest never enter
      std::uint8_t em, outside;
      const std::int64_t x = p % nx, y = p / nx;
      g.masks(x, y, em, outside);
      const RingClass& rc = primal_table[em];
      std::uint32_t roots[4];
      int k = 0;
      for (int i = 0; i < rc.count; ++i) {
        std::uint32_t r = find_root(par, static_cast<std::uint32_t>(g.neighbour(x, y, rc.rep[i])));
        bool seen = false;
        for (int j = 0; j < k; ++j) seen |= roots[j] == r;
        if (!seen) roots[k++] = r;
      }
      if (k < 2) continue;
      std::uint32_t oldest = roots[0];
      for (int j = 1; j < k; ++j)
        if (g.earlier(roots[j], oldest)) oldest = roots[j];
      for (int j = 0; j < k; ++j) {
        const std::uint32_t young = roots[j];
        if (young == oldest) continue;
        const double b = g.value(young);
        if (b > vp) p0.push_back({b, vp, young, p, 0, false});
        par[young] = oldest;
      }
      par[p] = oldest;
    }
    for (std::uint32_t p = 0; p < n; ++p) {
      if (par[p] != p) continue;
      const double b = g.value(p);
      if (b > floor) p0.push_back({b, floor, p, -1, 0, true});
    }
  };

  auto dual = [&] {
    Pass ps;
    scan(g, true, dual_table, exterior, ps);
    sort_saddles(values, ps.saddles);
    std::uint32_t* par = ps.parent.data();
    // Complement order: the reverse of the primal one; the exterior is oldest.
    auto older = [&](std::uint32_t a, std::uint32_t b) {
      if (a == exterior) return true;
      if (b == exterior) return false;
      return g.earlier(b, a);
    };
    for (auto it = ps.saddles.rbegin(); it != ps.saddles.rend(); ++it) {
      const std::uint32_t p = *it;
      std::uint8_t em, outside;
      const std::int64_t x = p % nx, y = p / nx;
      g.masks(x, y, em, outside);
      const RingClass& rc = dual_table[static_cast<std::uint8_t>(~em)];
      std::uint32_t roots[4];
      int k = 0;
      for (int i = 0; i < rc.count; ++i) {
        const int r = rc.rep[i];
        const std::uint32_t q = ((outside >> r) & 1) ? exterior
                                                     : static_cast<std::uint32_t>(g.neighbour(x, y, r));
        const std::uint32_t root = find_root(par, q);
        bool seen = false;
        for (int j = 0; j < k; ++j) seen |= roots[j] == root;
        if (!seen) roots[k++] = root;
      }
      if (k < 2) continue;
      std::uint32_t oldest = roots[0];
      for (int j = 1; j < k; ++j)
        if (older(roots[j], oldest)) oldest = roots[j];
      const double b = g.value(p);
      for (int j = 0; j < k; ++j) {
        const std::uint32_t young = roots[j];
        if (young == oldest) continue;
        const double d = g.value(young);
        if (b > d && b >= floor) {
          if (d >= floor)
            p1.push_back({b, d, p, young, 1, false});
          else if (b > floor)
            p1.push_back({b, floor, p, -1, 1, true});
        }
        par[young] = oldest;
      }
      par[p] = oldest;
    }
  };

  if (want0 && want1 && parallel) {
    std::thread t(primal);
    dual();
    t.join();
  } else {
    if (want0) primal();
    if (want1) dual();
  }
}

template void cubical_2d_fast<std::uint8_t>(const std::uint8_t*, std::int64_t, std::int64_t, bool,
                                            bool, bool, double, bool, std::vector<PersistencePoint>&,
                                            std::vector<PersistencePoint>&);
template void cubical_2d_fast<std::uint16_t>(const std::uint16_t*, std::int64_t, std::int64_t,
                                             bool, bool, bool, double, bool,
                                             std::vector<PersistencePoint>&,
                                             std::vector<PersistencePoint>&);
template void cubical_2d_fast<float>(const float*, std::int64_t, std::int64_t, bool, bool, bool,
                                     double, bool, std::vector<PersistencePoint>&,
                                     std::vector<PersistencePoint>&);
template void cubical_2d_fast<double>(const double*, std::int64_t, std::int64_t, bool, bool, bool,
                                      double, bool, std::vector<PersistencePoint>&,
                                      std::vector<PersistencePoint>&);

}  // namespace forcescape::topology::detail
