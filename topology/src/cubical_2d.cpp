// Fast path for 2D grids: dims 0 and 1 without sorting the pixels, on horizontal strips.
//
// Every question the union-find asks about a pixel's neighbourhood ("which neighbours
// entered before me, and are they already connected around me?") depends only on the
// total order (value desc, index asc), not on the processing order. So one raster
// scan -- sequential, cache friendly -- classifies each pixel by the mask of its 8
// neighbours that come earlier, using 256-entry tables:
//   * no earlier neighbour: a local maximum (a dim-0 birth), a root;
//   * one local component of earlier neighbours: regular, no topological event; its
//     label is copied from an earlier neighbour the scan has visited, or points to one
//     it has not (an ascending forest);
//   * two or more: a saddle candidate, queued.
// Only the queued saddles (a few per cent of the pixels) are then sorted and run through
// union-find with the elder rule, over root ids (in cache), never over the frame.
// The dual pass (top dimension, Alexander duality) is the same scan read the other way:
// a neighbour is earlier in the complement filtration iff it is later in the primal one,
// pixels outside the image are the exterior, and the adjacency is the dual one.
// This gives exactly the pairs of the plain union-find over the sorted pixels (the
// reference path in cubical_persistence.cpp, which the tests compare against).
//
// Strips. The rows are cut into S strips (S = threads). Each strip builds its own
// forest as if the rows beyond it did not exist (a pixel whose only earlier neighbours
// lie across the cut becomes a root of its strip). The cuts are then merged exactly: a
// pixel p on either side of a cut gets a "cross record" at p holding its own root and
// the roots of its earlier neighbours across the cut. At time p the union-find then
// merges everything p touches, as the unsplit scan would (merges at one pixel may come in
// any grouping: all but the oldest root die at p); a strip root made by the cut is born at
// p and dies at p, a zero-length pair that is dropped. Root ids are numbered strip after
// strip in scan order, i.e. in the filtration's tie order, and the records are sorted
// stably in that order, so the points and their cells are the same bytes for every S.
//
// Work per pass: one vectorised mask sweep (shared by both passes; AVX2 when the CPU has
// it, chosen at run time), one scan, a flatten sweep over the labels that were not final
// at scan time only, one sweep over the candidates. The points come out in canonical
// order from two stable counting sorts (integral values), so no comparison sort is needed.
#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

#include "cubical_internal.hpp"
#include "desc_key.hpp"
#include "forcescape/common/cancel.hpp"
#include "forcescape/common/parallel.hpp"
#include "forcescape/common/radix_sort.hpp"
#include "forcescape/common/union_find.hpp"
#include "huge_pages.hpp"

namespace forcescape::topology::detail {
namespace {

// Ring positions: 0 N, 1 NE, 2 E, 3 SE, 4 S, 5 SW, 6 W, 7 NW.
constexpr int kDx[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr int kDy[8] = {-1, -1, 0, 1, 1, 1, 0, -1};
constexpr std::uint8_t kUpBits = 0x83;    // N, NE, NW
constexpr std::uint8_t kDownBits = 0x38;  // SE, S, SW
constexpr std::uint8_t kLeftBits = 0xE0;  // SW, W, NW
constexpr std::uint8_t kRightBits = 0x0E; // NE, E, SE

// What the scan does with a pixel whose set of earlier ring neighbours is `mask`.
struct RingClass {
  std::uint8_t count = 0;            // local components touching the centre
  std::array<std::uint8_t, 4> rep{}; // one member of each
  std::uint8_t eligible = 0;         // the members of all of them
  // Interior pixels (no neighbour outside the strip): kind 0 root, 1 copy the label of
  // the visited neighbour `dir`, 2 point to the unvisited neighbour `dir`.
  std::uint8_t kind = 0;
  std::uint8_t dir = 0;
  std::uint8_t read_dir = 0;  // `dir` for kind 1, else a visited neighbour (an initialised read)
};

// adjacency8: ring neighbours i, j are adjacent if they are 8-adjacent pixels
// (consecutive on the ring, or two edge neighbours around a corner); otherwise
// 4-adjacent (consecutive only). A component under 4-adjacency that holds no edge
// neighbour does not touch the centre pixel and is not counted. backward: the scan
// runs from the last pixel to the first, so S, SW, SE, E are the visited neighbours.
std::array<RingClass, 256> make_table(bool adjacency8, bool backward) {
  std::array<RingClass, 256> table{};
  // Visited neighbours, rows before the current one first (their labels are not on the
  // scan's store-to-load chain).
  const std::array<int, 4> visited = backward ? std::array<int, 4>{4, 5, 3, 2} : std::array<int, 4>{0, 1, 7, 6};
  const std::array<int, 4> unvisited = backward ? std::array<int, 4>{0, 1, 7, 6} : std::array<int, 4>{4, 5, 3, 2};
  for (int mask = 0; mask < 256; ++mask) {
    int label[8];
    for (int& l : label) l = -1;
    RingClass rc;
    int n_labels = 0;
    for (int s = 0; s < 8; ++s) {
      if (!((mask >> s) & 1) || label[s] >= 0) continue;
      int stack[8], top = 0, comp = n_labels++;
      bool touches = adjacency8;
      int rep = adjacency8 ? s : -1;
      std::uint8_t members = 0;
      stack[top++] = s;
      label[s] = comp;
      while (top > 0) {
        int i = stack[--top];
        members |= static_cast<std::uint8_t>(1u << i);
        if (i % 2 == 0) {
          touches = true;
          if (rep < 0) rep = i;
        }
        for (int j = 0; j < 8; ++j) {
          if (!((mask >> j) & 1) || label[j] >= 0) continue;
          int diff = (i - j + 8) % 8;
          bool adj = diff == 1 || diff == 7 || (adjacency8 && diff == 2 && i % 2 == 0 && j % 2 == 0);
          if (adj) {
            label[j] = comp;
            stack[top++] = j;
          }
        }
      }
      if (touches) {
        rc.rep[rc.count++] = static_cast<std::uint8_t>(rep);
        rc.eligible |= members;
      }
    }
    rc.kind = 0;
    rc.dir = static_cast<std::uint8_t>(visited[0]);
    if (rc.count > 0) {
      rc.kind = 2;
      for (int d : unvisited)
        if ((rc.eligible >> d) & 1) {
          rc.dir = static_cast<std::uint8_t>(d);
          break;
        }
      for (int d : visited)
        if ((rc.eligible >> d) & 1) {
          rc.kind = 1;
          rc.dir = static_cast<std::uint8_t>(d);
          break;
        }
    }
    rc.read_dir = rc.kind == 1 ? rc.dir : static_cast<std::uint8_t>(visited[0]);
    table[static_cast<std::size_t>(mask)] = rc;
  }
  return table;
}

const std::array<RingClass, 256>& table(bool adjacency8, bool backward) {
  static const std::array<std::array<RingClass, 256>, 4> t = {
      make_table(false, false), make_table(false, true), make_table(true, false), make_table(true, true)};
  return t[std::size_t(adjacency8) * 2 + std::size_t(backward)];
}

// ---- earlier-neighbour masks -------------------------------------------------------

// Bit i: ring neighbour i is inside the image and earlier than the pixel in the primal
// order (value desc, index asc). Neighbours before p in index order win ties (>=).
template <class T>
inline std::uint8_t mask_interior(const T* r0, const T* r1, const T* r2, std::int64_t x) {
  const T vp = r1[x];
  return static_cast<std::uint8_t>(
      std::uint8_t(r0[x] >= vp) | std::uint8_t((r0[x + 1] >= vp) << 1) | std::uint8_t((r1[x + 1] > vp) << 2) |
      std::uint8_t((r2[x + 1] > vp) << 3) | std::uint8_t((r2[x] > vp) << 4) | std::uint8_t((r2[x - 1] > vp) << 5) |
      std::uint8_t((r1[x - 1] >= vp) << 6) | std::uint8_t((r0[x - 1] >= vp) << 7));
}

template <class T>
std::uint8_t mask_checked(const T* v, std::int64_t nx, std::int64_t ny, std::int64_t x, std::int64_t y) {
  const std::int64_t p = x + nx * y;
  std::uint8_t m = 0;
  for (int i = 0; i < 8; ++i) {
    const std::int64_t qx = x + kDx[i], qy = y + kDy[i];
    if (qx < 0 || qy < 0 || qx >= nx || qy >= ny) continue;
    const std::int64_t q = qx + nx * qy;
    if (v[q] > v[p] || (v[q] == v[p] && q < p)) m |= static_cast<std::uint8_t>(1u << i);
  }
  return m;
}

// One interior row segment x in [1, nx-1): a plain loop the compiler vectorises; the
// AVX2 clone is chosen at run time.
template <class T>
inline __attribute__((always_inline)) void mask_row_body(const T* r0, const T* r1, const T* r2, std::int64_t nx,
                                                         std::uint8_t* out) {
  for (std::int64_t x = 1; x + 1 < nx; ++x) out[x] = mask_interior(r0, r1, r2, x);
}
template <class T>
void mask_row_generic(const T* r0, const T* r1, const T* r2, std::int64_t nx, std::uint8_t* out) {
  mask_row_body(r0, r1, r2, nx, out);
}
#if defined(__x86_64__) && defined(__GNUC__)
template <class T>
__attribute__((target("avx2"))) void mask_row_avx2(const T* r0, const T* r1, const T* r2, std::int64_t nx,
                                                   std::uint8_t* out) {
  mask_row_body(r0, r1, r2, nx, out);
}
bool have_avx2() {
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
}
#endif

// Masks of rows [y0, y1).
template <class T>
void compute_masks(const T* v, std::int64_t nx, std::int64_t ny, std::int64_t y0, std::int64_t y1,
                   std::uint8_t* masks) {
  auto row = &mask_row_generic<T>;
#if defined(__x86_64__) && defined(__GNUC__)
  if (have_avx2()) row = &mask_row_avx2<T>;
#endif
  for (std::int64_t y = y0; y < y1; ++y) {
    if ((y & 63) == 0) common::poll_cancel();
    std::uint8_t* out = masks + nx * y;
    if (y == 0 || y + 1 == ny || nx < 3) {
      for (std::int64_t x = 0; x < nx; ++x) out[x] = mask_checked(v, nx, ny, x, y);
      continue;
    }
    row(v + nx * (y - 1), v + nx * y, v + nx * (y + 1), nx, out);
    out[0] = mask_checked(v, nx, ny, 0, y);
    out[nx - 1] = mask_checked(v, nx, ny, nx - 1, y);
  }
}

// ---- buffers -------------------------------------------------------------------------

// Labels of the scan forest. After the flatten sweep every pixel of a strip holds
// kTag | id: it is on the tree of root `id` (local to the strip; in the dual pass id 0
// is the exterior). Before it, a label may be the index of an earlier pixel.
constexpr std::uint32_t kTag = 0x80000000u;
constexpr std::uint32_t kNoLabel = 0xFFFFFFFFu;

// A buffer that is written before it is read: no zero fill, and on Linux transparent
// huge pages when the kernel offers them (a 4096^2 frame's labels are 64 MB: 16k page
// faults with 4 KB pages, 32 with 2 MB pages). Grows, never shrinks until released.
template <class U>
class RawBuffer {
 public:
  RawBuffer() = default;
  RawBuffer(const RawBuffer&) = delete;
  RawBuffer& operator=(const RawBuffer&) = delete;
  ~RawBuffer() { release(); }
  U* ensure(std::size_t n) {
    if (n <= capacity_ && data_) return data_;
    release();
    constexpr std::size_t kHuge = std::size_t(2) << 20;
    const std::size_t bytes = std::max<std::size_t>(n * sizeof(U), 1);
    if (bytes >= kHuge) {
      const std::size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
      data_ = static_cast<U*>(std::aligned_alloc(kHuge, rounded));
      if (data_) advise_huge_pages(data_, rounded);
    } else {
      data_ = static_cast<U*>(std::malloc(bytes));
    }
    if (!data_) throw std::bad_alloc();
    capacity_ = n;
    return data_;
  }
  U* data() const { return data_; }
  void release() {
    std::free(data_);
    data_ = nullptr;
    capacity_ = 0;
  }

 private:
  U* data_ = nullptr;
  std::size_t capacity_ = 0;
};

// Sizes a reused vector without a fill (the contents are overwritten).
template <class V>
void resize_for_overwrite(V& v, std::size_t n) {
  reserve_huge(v, n);
  v.resize(n);
}

// A saddle candidate (or a pixel by a cut) that touches at least two different roots:
// its pixel and the distinct global root ids it joins (kNoLabel-padded). A pixel that
// joins more than three ids gets several records, consecutive, each with its first id.
struct SaddleRecord {
  std::uint32_t p;
  std::uint32_t lab[3];
};

// One strip of one pass.
struct StripWork {
  std::int64_t y0 = 0, y1 = 0;
  RawBuffer<std::uint32_t> candidates, pending, roots, leftover;
  RawBuffer<SaddleRecord> records;
  std::vector<std::uint32_t> hist;  // records per value (8/16-bit input)
  std::size_t n_candidates = 0, n_roots = 0, n_records = 0;
  std::uint32_t id_base = 0;  // global id of this strip's first root
};

// Per calling thread, kept between calls: a sequence of frames reuses the same memory
// instead of faulting in fresh pages per frame (which cost as much as the computation).
// Released after frames above 2^25 pixels (33.5 MP), so that one huge frame does not pin
// them; kept up to that size, which holds the 21 MP frames of real cameras: their scratch
// (~700 MB a thread) faulted in afresh cost 8-10% of each frame (AMD EPYC, THP madvise).
struct Scratch {
  RawBuffer<std::uint8_t> masks;
  RawBuffer<std::uint32_t> labels;
  std::vector<StripWork> strips[2];
  std::vector<SaddleRecord> sorted[2];
  void release() {
    masks.release();
    labels.release();
    for (auto& s : strips) std::vector<StripWork>().swap(s);
    for (auto& s : sorted) std::vector<SaddleRecord>().swap(s);
  }
};
Scratch& scratch() {
  thread_local Scratch s;
  return s;
}
constexpr std::size_t kKeepScratchPixels = std::size_t(1) << 25;

// ---- one pass over the strips --------------------------------------------------------

template <class T>
struct Pass {
  const T* v;
  std::int64_t nx, ny;
  bool dual;
  bool adjacency8;
  const std::array<RingClass, 256>& tab;
  const std::uint8_t* masks;
  std::uint32_t* par;
  std::int64_t off[8];

  Pass(const T* v_, std::int64_t nx_, std::int64_t ny_, bool dual_, bool adj8, const std::uint8_t* m,
       std::uint32_t* labels)
      : v(v_), nx(nx_), ny(ny_), dual(dual_), adjacency8(adj8), tab(table(adj8, dual_)), masks(m), par(labels) {
    for (int i = 0; i < 8; ++i) off[i] = kDx[i] + nx * kDy[i];
  }

  // Earlier in this pass's order (primal: value desc, index asc; dual: the reverse).
  bool earlier(std::uint32_t a, std::uint32_t b) const {
    return dual ? (v[a] < v[b] || (v[a] == v[b] && a > b)) : (v[a] > v[b] || (v[a] == v[b] && a < b));
  }

  // The pass's mask of pixel (x, y) in strip [y0, y1): neighbours across a cut are
  // absent; `outside` gets the neighbours outside the image (the exterior of the dual).
  std::uint8_t strip_mask(std::int64_t x, std::int64_t y, std::int64_t y0, std::int64_t y1,
                          std::uint8_t& outside) const {
    std::uint8_t inimg = 0xFF;
    if (x == 0) inimg &= static_cast<std::uint8_t>(~kLeftBits);
    if (x + 1 == nx) inimg &= static_cast<std::uint8_t>(~kRightBits);
    if (y == 0) inimg &= static_cast<std::uint8_t>(~kUpBits);
    if (y + 1 == ny) inimg &= static_cast<std::uint8_t>(~kDownBits);
    std::uint8_t instrip = inimg;
    if (y == y0) instrip &= static_cast<std::uint8_t>(~kUpBits);
    if (y + 1 == y1) instrip &= static_cast<std::uint8_t>(~kDownBits);
    const std::uint8_t em = masks[x + nx * y];
    outside = dual ? static_cast<std::uint8_t>(~inimg) : 0;
    return dual ? static_cast<std::uint8_t>((~em & instrip) | outside) : static_cast<std::uint8_t>(em & instrip);
  }

  // Scan + flatten of one strip. Root ids are local: primal from 0, dual from 1.
  // Long function: one hot loop in named lambdas (visit_checked, fast_scan, row, flatten,
  // after_row) that share the strip's eleven cursors and buffers (nr, nc, np, nl, done,
  // mark, L, cand, pend, roots, left); the branch-free interior keeps them in registers.
  void scan(StripWork& w) const {
    const std::int64_t y0 = w.y0, y1 = w.y1;
    const std::size_t sn = static_cast<std::size_t>((y1 - y0) * nx);
    std::uint32_t* cand = w.candidates.ensure(sn);
    std::uint32_t* pend = w.pending.ensure(sn);
    std::uint32_t* roots = w.roots.ensure(sn);
    std::size_t nc = 0, np = 0;
    std::uint32_t nr = 0;
    const std::uint32_t first_id = dual ? 1u : 0u;
    const std::uint8_t flip = dual ? 0xFF : 0x00;
    std::uint32_t* const L = par;
    const RingClass* const tb = tab.data();
    // Any pixel: neighbours across the cut absent, the image border handled.
    auto visit_checked = [&](std::int64_t x, std::int64_t y) {
      const auto p = static_cast<std::uint32_t>(x + nx * y);
      std::uint8_t outside;
      const std::uint8_t m = strip_mask(x, y, y0, y1, outside);
      const RingClass& rc = tb[m];
      std::uint32_t lab;
      if (rc.count == 0) {
        lab = kTag | (first_id + nr);
        roots[nr++] = p;
      } else {
        const std::array<int, 4> visited = dual ? std::array<int, 4>{4, 5, 3, 2} : std::array<int, 4>{0, 1, 7, 6};
        int d = -1;
        for (int k : visited)
          if (((rc.eligible & ~outside) >> k) & 1) {
            d = k;
            break;
          }
        if (d >= 0) {
          lab = L[p + off[d]];
        } else if (rc.eligible & outside) {
          lab = kTag | 0u;  // the exterior
        } else {
          for (int k = 0; k < 8; ++k)
            if ((rc.eligible >> k) & 1) {
              d = k;
              break;
            }
          lab = static_cast<std::uint32_t>(p + off[d]);
        }
      }
      L[p] = lab;
      if (rc.count >= 2) cand[nc++] = p;
      if (!(lab & kTag)) pend[np++] = p;
    };
    // Interior: every neighbour inside the strip and the image. Branch-free, with the
    // counters in registers (no aliasing with the label stores) and the neighbour
    // offsets resolved into one table per call.
    struct Fast {
      std::int32_t read_off, ptr_off;
      std::uint8_t root, pointer, candidate;
    };
    std::array<Fast, 256> ft{};
    for (int m = 0; m < 256; ++m) {
      const RingClass& rc = tb[static_cast<std::size_t>(m) ^ flip];
      ft[static_cast<std::size_t>(m)] = {static_cast<std::int32_t>(off[rc.read_dir]),
                                         static_cast<std::int32_t>(off[rc.dir]), std::uint8_t(rc.kind == 0),
                                         std::uint8_t(rc.kind == 2), std::uint8_t(rc.count >= 2)};
    }
    // [from, to) in scan order; the dual pass scans backward (kBack): there the pixel
    // visited just before p is p + 1, and a pointer to a pixel already visited points
    // above p. One loop for both directions, instantiated for each.
    auto fast_scan = [&](std::uint32_t from, std::uint32_t to, auto back) {
      constexpr bool kBack = decltype(back)::value;
      std::uint32_t* __restrict lab_out = L;
      // Output cursors, not base + index: three registers fewer in the loop, which then
      // keeps them all out of the stack.
      std::uint32_t* __restrict roots_at = roots + nr;
      std::uint32_t* __restrict cand_at = cand + nc;
      std::uint32_t* __restrict pend_at = pend + np;
      const std::uint8_t* __restrict mk = masks;
      const Fast* __restrict fe = ft.data();
      std::uint32_t next_root = kTag | (first_id + nr);  // the label of the next root
      for (std::uint32_t p = from; kBack ? p-- > to : p < to; p += kBack ? 0 : 1) {
        const Fast e = fe[mk[p]];
        std::uint32_t copied = lab_out[static_cast<std::int64_t>(p) + e.read_off];
        // A copied pointer to a pixel already visited: take that pixel's label (one
        // more load, mostly in L1; fewer labels left for the flatten sweep).
        const bool jump = !(copied & kTag) && (kBack ? copied > p : copied < p);
        const std::uint32_t further = lab_out[jump ? copied : kBack ? p + 1 : p - 1];
        copied = jump ? further : copied;
        const std::uint32_t pointed = static_cast<std::uint32_t>(static_cast<std::int64_t>(p) + e.ptr_off);
        std::uint32_t lab = e.pointer ? pointed : copied;
        lab = e.root ? next_root : lab;
        lab_out[p] = lab;
        *roots_at = p;
        roots_at += e.root;
        next_root += e.root;
        *cand_at = p;
        cand_at += e.candidate;
        *pend_at = p;
        pend_at += !(lab & kTag);
      }
      nr = static_cast<std::uint32_t>(roots_at - roots);
      nc = static_cast<std::size_t>(cand_at - cand);
      np = static_cast<std::size_t>(pend_at - pend);
    };
    auto fast_run = [&](std::uint32_t from, std::uint32_t to) {
      if (!dual) fast_scan(from, to, std::false_type{});
      else fast_scan(from, to, std::true_type{});
    };
    const std::int64_t fy0 = std::max<std::int64_t>(y0 + 1, 1), fy1 = std::min<std::int64_t>(y1 - 1, ny - 1);
    auto row = [&](std::int64_t y) {
      if ((y & 63) == 0) common::poll_cancel();
      const bool fast = y >= fy0 && y < fy1 && nx >= 3;
      const auto base = static_cast<std::uint32_t>(nx * y);
      if (!dual) {
        if (!fast) {
          for (std::int64_t x = 0; x < nx; ++x) visit_checked(x, y);
          return;
        }
        visit_checked(0, y);
        fast_run(base + 1, base + static_cast<std::uint32_t>(nx - 1));
        visit_checked(nx - 1, y);
      } else {
        if (!fast) {
          for (std::int64_t x = nx; x-- > 0;) visit_checked(x, y);
          return;
        }
        visit_checked(nx - 1, y);
        fast_run(base + static_cast<std::uint32_t>(nx - 1), base + 1);
        visit_checked(0, y);
      }
    };
    // The dual pass scans backward: on the plateaus of a thresholded frame, the pixels
    // that come first in the complement order are the later ones in index order, so a
    // backward scan has already visited them and copies their labels.
    // Flatten the labels that were not final at scan time, in bands that trail the scan
    // by 16-32 rows (still in cache), each band last pixel first: a pointer to a pixel
    // the scan had not reached then mostly finds it flattened. A chain that runs ahead
    // of the scan is left for the end.
    std::uint32_t* left = w.leftover.ensure(sn);
    std::size_t nl = 0, done = 0;
    auto flatten = [&](std::size_t upto, bool bounded, std::uint32_t limit) {
      for (std::size_t i = upto; i-- > done;) {
        const std::uint32_t p = pend[i];
        std::uint32_t q = L[p];
        if (q & kTag) continue;
        bool ok = true;
        for (;;) {
          if (bounded && (dual ? q < limit : q >= limit)) {
            ok = false;
            break;
          }
          const std::uint32_t next = L[q];
          if (next & kTag) break;
          q = next;
        }
        if (!ok) {
          left[nl++] = p;
          continue;
        }
        const std::uint32_t label = L[q];
        for (std::uint32_t s = p; !(L[s] & kTag);) {
          const std::uint32_t next = L[s];
          L[s] = label;
          s = next;
        }
      }
      done = upto;
    };
    std::size_t mark = 0;
    auto after_row = [&](std::int64_t y, std::int64_t k) {
      if ((k & 15) != 15) return;
      flatten(mark, true, static_cast<std::uint32_t>(dual ? nx * y : nx * (y + 1)));
      mark = np;
    };
    if (!dual)
      for (std::int64_t y = y0; y < y1; ++y) {
        row(y);
        after_row(y, y - y0);
      }
    else
      for (std::int64_t y = y1; y-- > y0;) {
        row(y);
        after_row(y, y1 - 1 - y);
      }
    flatten(np, false, 0);
    for (std::size_t i = nl; i-- > 0;) {
      if ((i & 0xFFFF) == 0) common::poll_cancel();
      const std::uint32_t p = left[i];
      std::uint32_t q = L[p];
      if (q & kTag) continue;
      while (!(L[q] & kTag)) q = L[q];
      const std::uint32_t label = L[q];
      for (std::uint32_t s = p; !(L[s] & kTag);) {
        const std::uint32_t next = L[s];
        L[s] = label;
        s = next;
      }
    }
    w.n_candidates = nc;
    w.n_roots = nr;
  }

  // Global id of a flattened label of strip s.
  static std::uint32_t global_id(bool dual, std::uint32_t label, std::uint32_t base) {
    const std::uint32_t id = label & ~kTag;
    return dual ? (id == 0 ? 0u : base + id - 1) : base + id;
  }

  // The records of strip `s` in this pass's order, with global ids: its saddle
  // candidates, and on the rows by a cut, the cross records.
  // Long function: named lambdas (push, add, local_record, cross_record, row_by_cut) over
  // one output cursor, histogram and row cache (nr, hist, cur_y, row_lo, row_hi, k).
  void records(std::vector<StripWork>& strips, std::size_t s) const {
    StripWork& w = strips[s];
    const std::int64_t y0 = w.y0, y1 = w.y1;
    const std::uint32_t* cand = w.candidates.data();
    const std::size_t nc = w.n_candidates;
    const std::size_t rows_by_cut = std::size_t(y0 > 0) + std::size_t(y1 < ny);
    SaddleRecord* out = w.records.ensure(2 * nc + rows_by_cut * 3 * static_cast<std::size_t>(nx) + 1);
    constexpr std::size_t K = std::is_integral_v<T> ? std::size_t(1) << (8 * sizeof(T)) : 1;
    w.hist.assign(K, 0);
    std::uint32_t* hist = w.hist.data();
    std::size_t nr = 0;
    const std::uint32_t* L = par;
    const RingClass* const tb = tab.data();
    auto push = [&](std::uint32_t p, const std::uint32_t* lab, int k) {
      // k >= 2 distinct ids; more than 3 go as several records at the same pixel, each
      // with the first id (merges at one pixel may come in any grouping).
      int i = 1;
      do {
        SaddleRecord& r = out[nr++];
        r.p = p;
        r.lab[0] = lab[0];
        r.lab[1] = lab[i++];
        r.lab[2] = i < k ? lab[i++] : kNoLabel;
        if constexpr (std::is_integral_v<T>) ++hist[static_cast<std::size_t>(v[p])];
      } while (i < k);
    };
    auto add = [](std::uint32_t* lab, int& k, std::uint32_t id) {
      for (int j = 0; j < k; ++j)
        if (lab[j] == id) return;
      lab[k++] = id;
    };
    // The row of a candidate: one division per row, not per candidate.
    std::int64_t cur_y = 0;
    std::uint32_t row_lo = 1, row_hi = 0;
    auto local_record = [&](std::uint32_t p) __attribute__((always_inline)) {
      if (p < row_lo || p >= row_hi) {
        cur_y = p / nx;
        row_lo = static_cast<std::uint32_t>(cur_y * nx);
        row_hi = static_cast<std::uint32_t>(row_lo + nx);
      }
      const std::int64_t x = p - row_lo, y = cur_y;
      std::uint8_t outside = 0;
      const bool interior = x > 0 && x + 1 < nx && y > y0 && y + 1 < y1 && y > 0 && y + 1 < ny;
      const std::uint8_t m = interior ? static_cast<std::uint8_t>(masks[p] ^ (dual ? 0xFF : 0))
                                      : strip_mask(x, y, y0, y1, outside);
      const RingClass& rc = tb[m];
      if (interior && rc.count == 2) {
        // The common case (most candidates of a noisy frame): two local components, one
        // comparison of their labels (ids are one-to-one with labels within a strip).
        const std::uint32_t a = L[p + off[rc.rep[0]]], b = L[p + off[rc.rep[1]]];
        if (a == b) return;
        SaddleRecord& r = out[nr++];
        r.p = p;
        r.lab[0] = global_id(dual, a, w.id_base);
        r.lab[1] = global_id(dual, b, w.id_base);
        r.lab[2] = kNoLabel;
        if constexpr (std::is_integral_v<T>) ++hist[static_cast<std::size_t>(v[p])];
        return;
      }
      std::uint32_t lab[8];
      int k = 0;
      for (int i = 0; i < rc.count; ++i) {
        const int r = rc.rep[i];
        const std::uint32_t id = ((outside >> r) & 1) ? 0u : global_id(dual, L[p + off[r]], w.id_base);
        add(lab, k, id);
      }
      if (k >= 2) push(p, lab, k);
    };
    // Pixel p of a row by a cut: its own id and those of its earlier neighbours across.
    auto cross_record = [&](std::int64_t x, std::int64_t y) {
      const auto p = static_cast<std::uint32_t>(x + nx * y);
      std::uint32_t lab[8];
      int k = 0;
      lab[k++] = global_id(dual, L[p], w.id_base);
      for (int side = 0; side < 2; ++side) {
        const std::int64_t qy = side == 0 ? y - 1 : y + 1;
        if (side == 0 ? (y != y0 || y0 == 0) : (y + 1 != y1 || y1 == ny)) continue;
        const StripWork& o = strips[side == 0 ? s - 1 : s + 1];
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          if (!adjacency8 && dx != 0) continue;
          const std::int64_t qx = x + dx;
          if (qx < 0 || qx >= nx) continue;
          const auto q = static_cast<std::uint32_t>(qx + nx * qy);
          if (earlier(q, p)) add(lab, k, global_id(dual, L[q], o.id_base));
        }
      }
      if (k >= 2) push(p, lab, k);
    };
    std::size_t k = 0;
    auto row_by_cut = [&](std::int64_t y) {
      auto at = [&](std::int64_t x) {
        const auto p = static_cast<std::uint32_t>(x + nx * y);
        if (k < nc && cand[k] == p) {
          local_record(p);
          ++k;
        }
        cross_record(x, y);
      };
      if (!dual)
        for (std::int64_t x = 0; x < nx; ++x) at(x);
      else
        for (std::int64_t x = nx; x-- > 0;) at(x);
    };
    const std::int64_t first_row = dual ? y1 - 1 : y0, last_row = dual ? y0 : y1 - 1;
    auto by_cut = [&](std::int64_t y) { return (y == y0 && y0 > 0) || (y + 1 == y1 && y1 < ny); };
    if (by_cut(first_row)) row_by_cut(first_row);
    const bool tail = last_row != first_row && by_cut(last_row);
    const auto tail_begin = static_cast<std::uint32_t>(nx * last_row);
    for (; k < nc; ++k) {
      if ((k & 0xFFFF) == 0) common::poll_cancel();
      const std::uint32_t p = cand[k];
      if (tail && (dual ? p < tail_begin + nx : p >= tail_begin)) break;
      local_record(p);
    }
    if (tail) row_by_cut(last_row);
    w.n_records = nr;
  }
};

// ---- sorting records, union-find, points ----------------------------------------------

// All strips' records in filtration order (value desc, index asc; dual: the reverse),
// and their values. Records are collected in index order (dual: reverse index order), so
// a stable bucket sort by value suffices for 8/16-bit input.
template <class T>
void sort_records(const T* v, bool ascending, const std::vector<StripWork>& strips, std::vector<SaddleRecord>& out,
                  std::vector<T>& values) {
  std::size_t total = 0;
  for (const StripWork& w : strips) total += w.n_records;
  resize_for_overwrite(out, total);
  resize_for_overwrite(values, total);
  // Strips in order (dual: last strip first).
  auto for_each = [&](auto&& f) {
    for (std::size_t i = 0; i < strips.size(); ++i) {
      const StripWork& w = strips[ascending ? strips.size() - 1 - i : i];
      const SaddleRecord* r = w.records.data();
      for (std::size_t j = 0; j < w.n_records; ++j) {
        if ((j & 0xFFFF) == 0) common::poll_cancel();
        f(r[j]);
      }
    }
  };
  if constexpr (std::is_integral_v<T>) {
    // The records phase counted them per value: one scatter pass.
    constexpr std::size_t K = std::size_t(1) << (8 * sizeof(T));
    std::vector<std::uint32_t> start(K, 0);  // by value
    std::uint32_t acc = 0;
    for (std::size_t b = 0; b < K; ++b) {
      const std::size_t x = ascending ? b : K - 1 - b;
      start[x] = acc;
      for (const StripWork& w : strips) acc += w.hist[x];
    }
    SaddleRecord* o = out.data();
    T* ov = values.data();
    for_each([&](const SaddleRecord& r) {
      const T x = v[r.p];
      const std::uint32_t at = start[static_cast<std::size_t>(x)]++;
      o[at] = r;
      ov[at] = x;
    });
  } else {
    // A stable radix sort of order-preserving keys (desc_key: ascending key = descending
    // value, -0 = +0; inverted for the dual's ascending order), so equal values keep the
    // records' order, as a stable comparison sort would (float frames: G^2 fields).
    std::vector<SaddleRecord> in;
    in.reserve(total);
    for_each([&](const SaddleRecord& r) { in.push_back(r); });
    using Key = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
    std::vector<Key> key(total);
    std::vector<std::uint32_t> idx(total);
    for (std::size_t i = 0; i < total; ++i) {
      const Key k = desc_key(v[in[i].p]);
      key[i] = ascending ? static_cast<Key>(~k) : k;
      idx[i] = static_cast<std::uint32_t>(i);
    }
    common::sort_keys_with_index(key, idx);
    for (std::size_t i = 0; i < total; ++i) {
      out[i] = in[idx[i]];
      values[i] = v[out[i].p];
    }
  }
}

// Union-find over root ids (common::find_root: path halving), over nodes that carry the
// root's value beside the parent (both passes: the elder rule compares them).
template <class T>
struct Node {
  std::uint32_t parent;
  T value;
};
// The loops over the sorted records prefetch the nodes of the record kNodeAhead ahead
// once the nodes outgrow the L2 cache: a 21 MP noisy frame's dual pass has 2.3M roots
// (18 MB of nodes), and the whole frame took 12% less time with it (AMD EPYC, Zen 5;
// 2048^2 noisy: 2-4%). Below kPrefetchNodes roots they stay cached and the prefetch
// would be pure cost (2048^2 smooth: 3% slower).
constexpr std::size_t kNodeAhead = 24;
constexpr std::size_t kPrefetchNodes = std::size_t(1) << 17;
template <class T>
inline void prefetch_nodes(const Node<T>* uf, const std::vector<SaddleRecord>& rec, std::size_t ri) {
  if (ri + kNodeAhead >= rec.size()) return;
  const SaddleRecord& r = rec[ri + kNodeAhead];
  __builtin_prefetch(uf + r.lab[0]);
  __builtin_prefetch(uf + r.lab[1]);
}
template <class T>
inline std::uint32_t find_id(Node<T>* uf, std::uint32_t x) {
  return common::find_root(x, [uf](std::uint32_t y) -> std::uint32_t& { return uf[y].parent; });
}

// The distinct current roots of a record's ids; returns how many.
template <class U>
inline int current_roots(U* uf, const SaddleRecord& rec, std::uint32_t roots[4]) {
  int k = 0;
  for (int i = 0; i < 3 && rec.lab[i] != kNoLabel; ++i) {
    const std::uint32_t r = find_id(uf, rec.lab[i]);
    bool seen = false;
    for (int j = 0; j < k; ++j) seen |= roots[j] == r;
    if (!seen) roots[k++] = r;
  }
  return k;
}

// A point before the canonical sort: values as T, death cell kNoLabel = essential.
template <class T>
struct Item {
  T birth, death;
  std::uint32_t birth_cell, death_cell;
};

// Items, already in (birth cell, death cell) order among equal births, into canonical
// order (birth desc, death desc, essential last, then that order), in place: two stable
// counting passes, death then birth (8/16-bit values; float items are left for the
// caller's sort).
template <class T>
void canonical_order(std::vector<Item<T>>& items, std::vector<Item<T>>& tmp) {
  if constexpr (std::is_integral_v<T>) {
    const std::size_t n = items.size();
    constexpr std::size_t K = std::size_t(1) << (8 * sizeof(T));
    resize_for_overwrite(tmp, n);
    std::vector<std::uint32_t> count(K + 2, 0);
    auto dkey = [](const Item<T>& it) { return it.death_cell == kNoLabel ? K : K - 1 - std::size_t(it.death); };
    for (const Item<T>& it : items) ++count[dkey(it) + 1];
    for (std::size_t k = 1; k <= K + 1; ++k) count[k] += count[k - 1];
    common::poll_cancel();
    for (const Item<T>& it : items) tmp[count[dkey(it)]++] = it;
    common::poll_cancel();
    count.assign(K + 1, 0);
    auto bkey = [](const Item<T>& it) { return K - 1 - std::size_t(it.birth); };
    for (const Item<T>& it : tmp) ++count[bkey(it) + 1];
    for (std::size_t k = 1; k <= K; ++k) count[k] += count[k - 1];
    for (const Item<T>& it : tmp) items[count[bkey(it)]++] = it;
  } else {
    (void)items;
    (void)tmp;
  }
}

// The items as points, appended in order: one sequential write of each point into the
// diagram's reserved storage (a resize first would write every point twice).
template <class T>
void append_points(const std::vector<Item<T>>& items, double floor, int dim, std::vector<PersistencePoint>& out) {
  for (std::size_t i = 0; i < items.size(); ++i) {
    if ((i & 0xFFFF) == 0) common::poll_cancel();
    const Item<T>& it = items[i];
    const bool ess = it.death_cell == kNoLabel;
    out.push_back({static_cast<double>(it.birth) + 0.0, ess ? floor : static_cast<double>(it.death) + 0.0,
                   it.birth_cell, ess ? -1 : static_cast<std::int64_t>(it.death_cell), dim, ess});
  }
}

// Per calling thread and value type, kept between calls like Scratch.
template <class T>
struct TypedScratch {
  std::vector<SaddleRecord> recs[2];
  std::vector<T> recv[2];
  std::vector<std::uint32_t> root_pixel[2];
  std::vector<std::uint32_t> death_at;
  std::vector<Node<T>> node[2];
  std::vector<Item<T>> items[2], tmp[2];
  void release() { *this = TypedScratch(); }
};
template <class T>
TypedScratch<T>& typed_scratch() {
  thread_local TypedScratch<T> s;
  return s;
}


// A pass's records sorted into filtration order (the dual, pass 1, in the complement order).
template <class T>
void sort_pass(int pass, const T* values, Scratch& sc, TypedScratch<T>& ts) {
  sort_records(values, pass == 1, sc.strips[pass], ts.recs[pass], ts.recv[pass]);
}

// The elder rule on root ids, which are numbered in scan order (the filtration's tie order
// among equal values): primal, the higher birth value is older, then the smaller id;
// dual (complement order), the exterior (id 0) before every root, then the lower value,
// then the smaller id. Comparing (value, id) here costs less than renumbering the roots
// in elder order first (a sort of the roots and a renaming of every record's ids).
template <class T>
inline bool older_primal(const Node<T>* n, std::uint32_t a, std::uint32_t b) {
  return n[a].value > n[b].value || (n[a].value == n[b].value && a < b);
}
template <class T>
inline bool older_dual(const Node<T>* n, std::uint32_t a, std::uint32_t b) {
  if (a == 0 || b == 0) return a == 0;
  return n[a].value < n[b].value || (n[a].value == n[b].value && a < b);
}

// The primal pass's union-find over its sorted records (elder rule: older_primal), into
// its items: finite pairs above the floor and the essential class.
template <class T>
void primal_union_find(const T* values, double floor, Scratch& sc, TypedScratch<T>& ts) {
  sort_pass(0, values, sc, ts);
  const std::vector<std::uint32_t>& rp = ts.root_pixel[0];
  const std::vector<SaddleRecord>& rec = ts.recs[0];
  const std::vector<T>& val = ts.recv[0];
  const std::size_t R = rp.size();
  // Parent and birth value side by side: a root's value comes with its find.
  std::vector<Node<T>>& node = ts.node[0];
  std::vector<std::uint32_t>& death_at = ts.death_at;  // record index of the death
  resize_for_overwrite(node, R);
  resize_for_overwrite(death_at, R);
  for (std::uint32_t i = 0; i < R; ++i) {
    node[i] = {i, values[rp[i]]};
    death_at[i] = kNoLabel;
  }
  Node<T>* const nd = node.data();
  const bool ahead = R > kPrefetchNodes;
  for (std::size_t ri = 0; ri < rec.size(); ++ri) {
    if ((ri & 0xFFFF) == 0) common::poll_cancel();
    if (static_cast<double>(val[ri]) + 0.0 < floor) break;  // sorted by value: the rest never enter
    if (ahead) prefetch_nodes(nd, rec, ri);
    std::uint32_t roots[4];
    const int k = current_roots(nd, rec[ri], roots);
    if (k < 2) continue;
    std::uint32_t oldest = roots[0];
    for (int j = 1; j < k; ++j)
      if (older_primal(nd, roots[j], oldest)) oldest = roots[j];
    for (int j = 0; j < k; ++j) {
      const std::uint32_t young = roots[j];
      if (young == oldest) continue;
      death_at[young] = static_cast<std::uint32_t>(ri);
      nd[young].parent = oldest;
    }
  }
  // Points in root order, which is scan order: birth cell ascending; canonical_order's
  // stable sorts put them in canonical order (the caller's, for float input).
  std::vector<Item<T>>& items = ts.items[0];
  items.clear();
  reserve_huge(items, R);
  for (std::uint32_t i = 0; i < R; ++i) {
    const T birth = nd[i].value;
    const double b = static_cast<double>(birth) + 0.0;
    if (death_at[i] != kNoLabel) {
      const T d = val[death_at[i]];
      if (b > static_cast<double>(d) + 0.0) items.push_back({birth, d, rp[i], rec[death_at[i]].p});
    } else if (b > floor) {
      items.push_back({birth, T{}, rp[i], kNoLabel});
    }
  }
}

// The dual pass's union-find over its sorted records (the complement order), into its
// items in (birth desc, birth cell, death cell) order.
template <class T>
void dual_union_find(const T* values, double floor, Scratch& sc, TypedScratch<T>& ts) {
  sort_pass(1, values, sc, ts);
  const std::vector<std::uint32_t>& rp = ts.root_pixel[1];
  const std::vector<SaddleRecord>& rec = ts.recs[1];
  const std::vector<T>& val = ts.recv[1];
  const std::size_t R = rp.size();
  // Parent and death value side by side: a root's value comes with its find.
  std::vector<Node<T>>& node = ts.node[1];
  resize_for_overwrite(node, R);
  for (std::uint32_t i = 0; i < R; ++i) node[i] = {i, i == 0 ? T{} : values[rp[i]]};
  // Complement order: the reverse of the primal one; the exterior (id 0) is oldest
  // (older_dual).
  std::vector<Item<T>>& items = ts.items[1];
  items.clear();
  reserve_huge(items, R);
  const bool ahead = R > kPrefetchNodes;
  for (std::size_t ri = 0; ri < rec.size(); ++ri) {
    if ((ri & 0xFFFF) == 0) common::poll_cancel();
    if (ahead) prefetch_nodes(node.data(), rec, ri);
    std::uint32_t roots[4];
    const int k = current_roots(node.data(), rec[ri], roots);
    if (k < 2) continue;
    std::uint32_t oldest = roots[0];
    for (int j = 1; j < k; ++j)
      if (older_dual(node.data(), roots[j], oldest)) oldest = roots[j];
    const T bv = val[ri];
    const double b = static_cast<double>(bv) + 0.0;
    for (int j = 0; j < k; ++j) {
      const std::uint32_t young = roots[j];
      if (young == oldest) continue;
      const T dv = node[young].value;
      const double d = static_cast<double>(dv) + 0.0;
      if (b > d && b >= floor) {
        if (d >= floor)
          items.push_back({bv, dv, rec[ri].p, rp[young]});
        else if (b > floor)
          items.push_back({bv, T{}, rec[ri].p, kNoLabel});
      }
      node[young].parent = oldest;
    }
  }
  // Record order reversed = (birth desc, birth cell asc); deaths of one record by cell.
  std::reverse(items.begin(), items.end());
  for (std::size_t i = 0; i < items.size();) {
    std::size_t j = i + 1;
    while (j < items.size() && items[j].birth_cell == items[i].birth_cell) ++j;
    if (j - i > 1)
      std::sort(items.begin() + static_cast<std::ptrdiff_t>(i), items.begin() + static_cast<std::ptrdiff_t>(j),
                [](const Item<T>& a, const Item<T>& b) { return a.death_cell < b.death_cell; });
    i = j;
  }
}

// Masks, then each wanted pass's scan, root ids and records, strip by strip on S threads.
template <class T>
void scan_passes(const T* values, std::int64_t nx, std::int64_t ny, bool top_cells, bool want0, bool want1,
                 unsigned S, Scratch& sc, TypedScratch<T>& ts) {
  const auto n = static_cast<std::size_t>(nx * ny);
  std::uint8_t* masks = sc.masks.ensure(n);
  std::uint32_t* labels = sc.labels.ensure(n);
  auto strip_rows = [&](unsigned s) { return ny * static_cast<std::int64_t>(s) / static_cast<std::int64_t>(S); };
  common::parallel_for(S, S, [&](std::size_t s) {
    compute_masks(values, nx, ny, strip_rows(static_cast<unsigned>(s)), strip_rows(static_cast<unsigned>(s + 1)),
                  masks);
  });
  auto& recs = ts.recs;
  auto& recv = ts.recv;
  auto& root_pixel = ts.root_pixel;
  // Primal adjacency: 8 for pixels as top cells, 4 for pixels as vertices; dual: the other.
  for (int pass = 0; pass < 2; ++pass) {
    recs[pass].clear();
    recv[pass].clear();
    root_pixel[pass].clear();
    ts.items[pass].clear();
    if (pass == 0 ? !want0 : !want1) continue;
    const bool dual = pass == 1;
    const Pass<T> ps(values, nx, ny, dual, dual ? !top_cells : top_cells, masks, labels);
    std::vector<StripWork>& strips = sc.strips[pass];
    if (strips.size() != S) strips = std::vector<StripWork>(S);
    for (unsigned s = 0; s < S; ++s) {
      strips[s].y0 = strip_rows(s);
      strips[s].y1 = strip_rows(s + 1);
    }
    common::parallel_for(S, S, [&](std::size_t s) { ps.scan(strips[s]); });
    // Global ids: strips in scan order (the dual's id 0 is the exterior).
    std::uint32_t base = dual ? 1u : 0u;
    std::vector<std::uint32_t>& rp = root_pixel[pass];
    std::size_t total_roots = base;
    for (const StripWork& w : strips) total_roots += w.n_roots;
    reserve_huge(rp, total_roots);
    rp.resize(total_roots);
    if (dual) rp[0] = static_cast<std::uint32_t>(n);
    for (unsigned i = 0; i < S; ++i) {
      StripWork& w = strips[dual ? S - 1 - i : i];
      w.id_base = base;
      std::memcpy(rp.data() + base, w.roots.data(), w.n_roots * sizeof(std::uint32_t));
      base += static_cast<std::uint32_t>(w.n_roots);
    }
    common::parallel_for(S, S, [&](std::size_t s) { ps.records(strips, s); });
  }
}

}  // namespace

template <class T>
bool cubical_2d_fast(const T* values, std::int64_t nx, std::int64_t ny, bool top_cells, bool want0, bool want1,
                     double floor, unsigned threads, std::vector<PersistencePoint>& out) {
  const auto n = static_cast<std::size_t>(nx * ny);
  if (n >= kTag) throw std::invalid_argument("grid too large for the 2D path (2^31 pixels or more)");
  if (n == 0 || (!want0 && !want1)) return true;
  const unsigned S = static_cast<unsigned>(std::min<std::int64_t>(std::max(1u, threads), ny));
  Scratch& sc = scratch();
  TypedScratch<T>& ts = typed_scratch<T>();
  scan_passes(values, nx, ny, top_cells, want0, want1, S, sc, ts);
  // Each pass sorts its records and runs its union-find; the two passes side by side.
  auto primal = [&] {
    if (want0) primal_union_find(values, floor, sc, ts);
  };
  auto dual = [&] {
    if (want1) dual_union_find(values, floor, sc, ts);
  };
  // Two tasks, one per pass, each putting its items in canonical order. The primal one
  // (the shorter) reserves the diagram, with an upper bound of its dim-1 part (a dual
  // root dies at most once), and appends its points; the dual one appends its own once
  // that is done.
  const unsigned pass_threads = want0 && want1 && S > 1 ? 2u : 1u;
  const std::size_t at = out.size();
  const std::size_t bound1 = ts.root_pixel[1].size();
  std::atomic<int> out_ready{0};  // 1: dim 0 appended; -1: the primal task failed (its error reaches the caller)
  auto task0 = [&] {
    try {
      primal();
      reserve_huge(out, at + ts.items[0].size() + bound1);
      canonical_order(ts.items[0], ts.tmp[0]);
      append_points(ts.items[0], floor, 0, out);
    } catch (...) {
      out_ready.store(-1);
      out_ready.notify_all();
      throw;
    }
    out_ready.store(1);
    out_ready.notify_all();
  };
  auto task1 = [&] {
    dual();
    canonical_order(ts.items[1], ts.tmp[1]);
    out_ready.wait(0);  // the dim-0 points first
    if (out_ready.load() < 0) return;
    append_points(ts.items[1], floor, 1, out);
  };
  common::parallel_invoke(pass_threads, task0, task1);
  if (n > kKeepScratchPixels) {
    sc.release();
    ts.release();
  }
  return std::is_integral_v<T>;
}

template bool cubical_2d_fast<std::uint8_t>(const std::uint8_t*, std::int64_t, std::int64_t, bool, bool, bool,
                                            double, unsigned, std::vector<PersistencePoint>&);
template bool cubical_2d_fast<std::uint16_t>(const std::uint16_t*, std::int64_t, std::int64_t, bool, bool, bool,
                                             double, unsigned, std::vector<PersistencePoint>&);
template bool cubical_2d_fast<float>(const float*, std::int64_t, std::int64_t, bool, bool, bool, double, unsigned,
                                     std::vector<PersistencePoint>&);
template bool cubical_2d_fast<double>(const double*, std::int64_t, std::int64_t, bool, bool, bool, double, unsigned,
                                      std::vector<PersistencePoint>&);

}  // namespace forcescape::topology::detail
