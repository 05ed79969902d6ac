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
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

#include "cubical_internal.hpp"
#include "forcescape/common/parallel.hpp"
#include "huge_pages.hpp"

namespace forcescape::topology::detail {
namespace {

// Ring positions: 0 N, 1 NE, 2 E, 3 SE, 4 S, 5 SW, 6 W, 7 NW.
constexpr int kDx[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr int kDy[8] = {-1, -1, 0, 1, 1, 1, 0, -1};

// Local components of a set of ring neighbours and one representative of each.
struct RingClass {
  std::uint8_t count = 0;
  std::array<std::uint8_t, 4> rep{};
  // A member of the first component already visited by the raster scan (N, NE, W, NW
  // scanning forward; S, SW, E, SE scanning backward), or 255: the scan can then copy
  // that pixel's pointer and keep chains short.
  std::uint8_t rep_prev = 255;
};

// adjacency8: ring neighbours i, j are adjacent if they are 8-adjacent pixels
// (consecutive on the ring, or two edge neighbours around a corner); otherwise
// 4-adjacent (consecutive only). A component under 4-adjacency that holds no edge
// neighbour does not touch the centre pixel and is not counted.
std::array<RingClass, 256> make_table(bool adjacency8, bool backward) {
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
          for (int j : backward ? std::array<int, 4>{4, 5, 2, 3} : std::array<int, 4>{0, 1, 6, 7})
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

const std::array<RingClass, 256>& table(bool adjacency8, bool backward) {
  static const std::array<std::array<RingClass, 256>, 4> t = {
      make_table(false, false), make_table(false, true), make_table(true, false), make_table(true, true)};
  return t[std::size_t(adjacency8) * 2 + std::size_t(backward)];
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

// Labels of the scan forest. After the scan every pixel holds either the index of an
// earlier pixel on its ascending chain, or kTag | id: it is (on the chain of) root `id`,
// a local extremum numbered in index order. Pixel indices stay below 2^31.
constexpr std::uint32_t kTag = 0x80000000u;
constexpr std::uint32_t kNoLabel = 0xFFFFFFFFu;

// A buffer that is written before it is read: no zero fill, and on Linux transparent
// huge pages when the kernel offers them (a 4096^2 frame's labels are 64 MB: 16k page
// faults with 4 KB pages, 32 with 2 MB pages). Grows, never shrinks until released.
class LabelBuffer {
 public:
  LabelBuffer() = default;
  LabelBuffer(const LabelBuffer&) = delete;
  LabelBuffer& operator=(const LabelBuffer&) = delete;
  ~LabelBuffer() { release(); }
  std::uint32_t* ensure(std::size_t n) {
    if (n <= capacity_ && data_) return data_;
    release();
    constexpr std::size_t kHuge = std::size_t(2) << 20;
    const std::size_t bytes = std::max<std::size_t>(n * sizeof(std::uint32_t), 1);
    if (bytes >= kHuge) {
      const std::size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
      data_ = static_cast<std::uint32_t*>(std::aligned_alloc(kHuge, rounded));
      advise_huge_pages(data_, rounded);
    } else {
      data_ = static_cast<std::uint32_t*>(std::malloc(bytes));
    }
    if (!data_) throw std::bad_alloc();
    capacity_ = n;
    return data_;
  }
  void release() {
    std::free(data_);
    data_ = nullptr;
    capacity_ = 0;
  }

 private:
  std::uint32_t* data_ = nullptr;
  std::size_t capacity_ = 0;
};

// A saddle candidate that touches at least two different roots of the scan forest:
// its pixel and the distinct root ids of its local components (kNoLabel-padded).
struct SaddleRecord {
  std::uint32_t p;
  std::uint32_t lab[4];
};

// Records sorted into filtration order (value desc, index asc), and their values in
// that order (the union-find then never reads the image at random). Records are
// collected in index order, so a stable bucket sort by value suffices for 8/16-bit input.
template <class T>
void sort_records(const T* v, bool ascending, std::vector<SaddleRecord>& s, std::vector<T>& values,
                  std::vector<SaddleRecord>& out) {
  reserve_huge(out, s.size());
  out.resize(s.size());
  values.resize(s.size());
  if constexpr (std::is_integral_v<T>) {
    constexpr std::size_t K = std::size_t(1) << (8 * sizeof(T));
    std::vector<std::uint32_t> start(K + 1, 0);
    // Bucket of a value: descending (primal) or ascending (dual).
    auto bucket = [&](T x) { return ascending ? std::size_t(x) : K - 1 - std::size_t(x); };
    for (const SaddleRecord& r : s) ++start[bucket(v[r.p]) + 1];
    for (std::size_t k = 1; k <= K; ++k) start[k] += start[k - 1];
    for (const SaddleRecord& r : s) {
      const T x = v[r.p];
      const std::uint32_t at = start[bucket(x)]++;
      out[at] = r;
      values[at] = x;
    }
  } else {
    std::vector<std::pair<T, std::uint32_t>> key(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) key[i] = {v[s[i].p], static_cast<std::uint32_t>(i)};
    std::stable_sort(key.begin(), key.end(), [ascending](const auto& a, const auto& b) {
      return ascending ? a.first < b.first : a.first > b.first;
    });
    for (std::size_t i = 0; i < s.size(); ++i) {
      out[i] = s[key[i].second];
      values[i] = key[i].first;
    }
  }
  s.swap(out);
}

// The result of one pass over the grid: the saddle records in filtration order and the
// roots of the scan forest (pixel of each root id; in the dual pass id 0 is the exterior).
template <class T>
struct Forest {
  std::vector<SaddleRecord> records;
  std::vector<T> value;  // value[i] = the image at records[i].p
  std::vector<std::uint32_t> root_pixel;
  void swap_into(Forest& other) {
    records.swap(other.records);
    value.swap(other.value);
    root_pixel.swap(other.root_pixel);
  }
};

// Per-thread scratch, kept between calls: a sequence of frames reuses the same memory
// instead of faulting in ~40 MB of fresh pages per 1024^2 frame (which cost as much as
// the computation). Released after frames above 2^24 pixels, so that one huge frame
// does not pin its buffers.
struct Scratch {
  LabelBuffer labels;
  std::vector<std::uint32_t> candidates;
  std::vector<SaddleRecord> sorted;
  void release() {
    labels.release();
    std::vector<std::uint32_t>().swap(candidates);
    std::vector<SaddleRecord>().swap(sorted);
  }
};
Scratch& scratch() {
  thread_local Scratch s;
  return s;
}
template <class T>
Forest<T>& forest_scratch() {
  thread_local Forest<T> f;
  return f;
}
constexpr std::size_t kKeepScratchPixels = std::size_t(1) << 24;

// One pass, in three sequential sweeps:
//   1. raster scan: every pixel gets a pointer to an earlier pixel of its first local
//      component (or that pixel's own pointer, when the scan has visited it: pointer
//      jumping), local extrema get a fresh root id, saddle candidates are queued;
//   2. flatten, in index order: every pixel's chain is followed to its root id and
//      compressed. Chains run uphill inside one blob, so this stays in cache;
//   3. records: each candidate reads the root ids of its local components; candidates
//      whose components all hang from one root cannot merge anything and are dropped.
// The union-find then runs over root ids only (a few per cent of the pixels, in cache)
// and never touches the pixel array again: this replaces the random-access find() over
// the whole frame, which was the bottleneck on noisy frames.
template <class T>
void build_forest(const Grid2D<T>& g, bool dual, const std::array<RingClass, 256>& table,
                  Forest<T>& out) {
  const std::int64_t nx = g.nx(), ny = g.ny();
  const auto n = static_cast<std::uint32_t>(nx * ny);
  Scratch& sc = scratch();
  std::uint32_t* par = sc.labels.ensure(n);
  std::vector<std::uint32_t>& candidates = sc.candidates;
  candidates.clear();
  reserve_huge(candidates, n / 8);
  out.root_pixel.clear();
  if (dual) out.root_pixel.push_back(n);  // id 0: the exterior
  const std::uint32_t exterior_label = kTag | 0u;
  auto visit = [&](std::int64_t x, std::int64_t y) {
    std::uint8_t em, outside;
    g.masks(x, y, em, outside);
    // Dual: a neighbour entered the complement before p iff it is later in the primal
    // order; pixels outside the image are the exterior, always present.
    const std::uint8_t mask = dual ? static_cast<std::uint8_t>(~em) : em;
    const RingClass& rc = table[mask];
    const auto p = static_cast<std::uint32_t>(x + nx * y);
    if (rc.count == 0) {
      par[p] = kTag | static_cast<std::uint32_t>(out.root_pixel.size());
      out.root_pixel.push_back(p);
      return;
    }
    const int r = rc.rep[0];
    const int rp = rc.rep_prev;
    if (rp != 255 && !((outside >> rp) & 1))
      par[p] = par[g.neighbour(x, y, rp)];
    else
      par[p] = ((outside >> r) & 1) ? exterior_label : static_cast<std::uint32_t>(g.neighbour(x, y, r));
    if (rc.count >= 2) candidates.push_back(p);
  };
  // The dual pass scans backward: on the plateaus of a thresholded frame, the pixels
  // that come first in the complement order are the later ones in index order, so a
  // backward scan has already visited them and copies their pointers (a forward scan
  // would chain every plateau pixel to the next one).
  if (!dual) {
    for (std::int64_t y = 0; y < ny; ++y)
      for (std::int64_t x = 0; x < nx; ++x) visit(x, y);
  } else {
    for (std::int64_t y = ny; y-- > 0;)
      for (std::int64_t x = nx; x-- > 0;) visit(x, y);
  }
  auto flatten = [&](std::uint32_t p) {
    std::uint32_t q = par[p];
    if (q & kTag) return;
    while (!(par[q] & kTag)) q = par[q];
    const std::uint32_t label = par[q];
    for (std::uint32_t s = p; !(par[s] & kTag);) {
      const std::uint32_t next = par[s];
      par[s] = label;
      s = next;
    }
  };
  if (!dual) {
    for (std::uint32_t p = 0; p < n; ++p) flatten(p);
  } else {
    for (std::uint32_t p = n; p-- > 0;) flatten(p);
  }
  out.records.clear();
  reserve_huge(out.records, candidates.size());
  for (std::uint32_t p : candidates) {
    const std::int64_t x = p % nx, y = p / nx;
    std::uint8_t em, outside;
    g.masks(x, y, em, outside);
    const RingClass& rc = table[dual ? static_cast<std::uint8_t>(~em) : em];
    std::uint32_t lab[4] = {kNoLabel, kNoLabel, kNoLabel, kNoLabel};
    int k = 0;
    for (int i = 0; i < rc.count; ++i) {
      const int r = rc.rep[i];
      const std::uint32_t label =
          ((outside >> r) & 1) ? 0u : (par[g.neighbour(x, y, r)] & ~kTag);
      bool seen = false;
      for (int j = 0; j < k; ++j) seen |= lab[j] == label;
      if (!seen) lab[k++] = label;
    }
    if (k >= 2) {
      SaddleRecord& rec = out.records.emplace_back();
      rec.p = p;
      for (int j = 0; j < 4; ++j) rec.lab[j] = lab[j];
    }
  }
  // Primal: filtration order (value desc, index asc). Dual: candidates were collected
  // backward, so a stable ascending sort gives the complement order (value asc, index desc).
  sort_records(g.data(), dual, out.records, out.value, sc.sorted);
}

// Union-find over root ids, with path halving.
inline std::uint32_t find_id(std::uint32_t* uf, std::uint32_t x) {
  while (uf[x] != x) {
    uf[x] = uf[uf[x]];
    x = uf[x];
  }
  return x;
}

// The distinct current roots of a record's components (their ids may have merged since
// the record was made); returns how many.
inline int current_roots(std::uint32_t* uf, const SaddleRecord& rec, std::uint32_t roots[4]) {
  int k = 0;
  for (int i = 0; i < 4 && rec.lab[i] != kNoLabel; ++i) {
    const std::uint32_t r = find_id(uf, rec.lab[i]);
    bool seen = false;
    for (int j = 0; j < k; ++j) seen |= roots[j] == r;
    if (!seen) roots[k++] = r;
  }
  return k;
}

}  // namespace

template <class T>
void cubical_2d_fast(const T* values, std::int64_t nx, std::int64_t ny, bool top_cells,
                     bool want0, bool want1, double floor, bool parallel,
                     std::vector<PersistencePoint>& p0, std::vector<PersistencePoint>& p1) {
  const Grid2D<T> g(values, nx, ny);
  const auto n = static_cast<std::size_t>(nx * ny);
  if (n >= kTag) throw std::invalid_argument("grid too large for the 2D path (2^31 pixels or more)");
  // Primal adjacency: 8 for pixels as top cells, 4 for pixels as vertices; dual: the other.
  const auto& primal_table = table(top_cells, false);
  const auto& dual_table = table(!top_cells, true);

  auto primal = [&] {
    Forest<T>& f = forest_scratch<T>();
    build_forest(g, false, primal_table, f);
    const std::size_t R = f.root_pixel.size();
    std::vector<std::uint32_t> uf(R);
    std::vector<T> birth(R);
    for (std::uint32_t i = 0; i < R; ++i) {
      uf[i] = i;
      birth[i] = values[f.root_pixel[i]];
    }
    // Elder rule: roots are numbered in index order, so ties go to the smaller id.
    auto earlier = [&](std::uint32_t a, std::uint32_t b) {
      return birth[a] > birth[b] || (birth[a] == birth[b] && a < b);
    };
    reserve_huge(p0, p0.size() + R);
    for (std::size_t ri = 0; ri < f.records.size(); ++ri) {
      const SaddleRecord& rec = f.records[ri];
      const double vp = static_cast<double>(f.value[ri]) + 0.0;
      if (vp < floor) break;  // records are sorted by value: the rest never enter
      std::uint32_t roots[4];
      const int k = current_roots(uf.data(), rec, roots);
      if (k < 2) continue;
      std::uint32_t oldest = roots[0];
      for (int j = 1; j < k; ++j)
        if (earlier(roots[j], oldest)) oldest = roots[j];
      for (int j = 0; j < k; ++j) {
        const std::uint32_t young = roots[j];
        if (young == oldest) continue;
        const double b = static_cast<double>(birth[young]) + 0.0;
        if (b > vp) p0.push_back({b, vp, f.root_pixel[young], rec.p, 0, false});
        uf[young] = oldest;
      }
    }
    for (std::uint32_t i = 0; i < R; ++i) {
      if (uf[i] != i) continue;
      const double b = static_cast<double>(birth[i]) + 0.0;
      if (b > floor) p0.push_back({b, floor, f.root_pixel[i], -1, 0, true});
    }
  };

  auto dual = [&] {
    Forest<T>& f = forest_scratch<T>();
    build_forest(g, true, dual_table, f);
    const std::size_t R = f.root_pixel.size();
    std::vector<std::uint32_t> uf(R);
    std::vector<T> death(R);  // the value at which the complement component is born
    for (std::uint32_t i = 0; i < R; ++i) {
      uf[i] = i;
      death[i] = i == 0 ? T{} : values[f.root_pixel[i]];
    }
    // Complement order: the reverse of the primal one; the exterior (id 0) is oldest.
    // Ids were given scanning backward: on equal values the smaller id is the larger
    // pixel index, which comes first in the complement.
    auto older = [&](std::uint32_t a, std::uint32_t b) {
      if (a == 0) return true;
      if (b == 0) return false;
      return death[a] < death[b] || (death[a] == death[b] && a < b);
    };
    reserve_huge(p1, p1.size() + R);
    for (std::size_t ri = 0; ri < f.records.size(); ++ri) {
      const SaddleRecord& rec = f.records[ri];
      std::uint32_t roots[4];
      const int k = current_roots(uf.data(), rec, roots);
      if (k < 2) continue;
      std::uint32_t oldest = roots[0];
      for (int j = 1; j < k; ++j)
        if (older(roots[j], oldest)) oldest = roots[j];
      const double b = static_cast<double>(f.value[ri]) + 0.0;
      for (int j = 0; j < k; ++j) {
        const std::uint32_t young = roots[j];
        if (young == oldest) continue;
        const double d = static_cast<double>(death[young]) + 0.0;
        if (b > d && b >= floor) {
          if (d >= floor)
            p1.push_back({b, d, rec.p, f.root_pixel[young], 1, false});
          else if (b > floor)
            p1.push_back({b, floor, rec.p, -1, 1, true});
        }
        uf[young] = oldest;
      }
    }
  };

  auto release = [n] {
    if (n > kKeepScratchPixels) {
      scratch().release();
      Forest<T>().swap_into(forest_scratch<T>());
    }
  };
  if (want0 && want1 && parallel) {
    // A helper thread's thread-local scratch goes with the thread; the caller's is
    // released below. A failure in either pass (bad_alloc) reaches the caller.
    common::parallel_invoke(2u, primal, dual);
    release();
  } else {
    if (want0) primal();
    if (want1) dual();
    release();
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
