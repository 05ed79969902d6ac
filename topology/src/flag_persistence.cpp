// Superlevel flag-complex persistence of a weighted graph (see flag_persistence.hpp).
//
// The filtration is indexed by edge rank: edges sorted by weight desc, then (min id,
// max id) asc, and every simplex enters with its last edge (vertex: its first edge;
// triangle / tetrahedron: the highest-ranked of its edges). The diagram, cells included,
// is that of this rank-indexed filtration: which rank pairs with which is fixed by the
// ranks of the boundary submatrices over whole rank blocks, so the order among simplices
// entering with the same edge is free. We take triangles by (last edge, apex vertex) and
// tetrahedra by last edge, which makes them come out of one pass over the sorted edges.
//
//   1. validation (per-edge checks; duplicates by one counting sort of the larger ends
//      by the smaller) and one stable LSD radix sort of the weights' bits, after which
//      runs of equal weights are put in (a, b) order (the tie order). Vertex ids are
//      used as they are when they are small (typically 0..N-1), else compacted. With an
//      invalid graph, find_defect() names the defect (same message as ever).
//   2. dim 0: Kruskal union-find with the elder rule. Edges that merge are negative.
//      Only dims 1 and 2 need what follows.
//   3. one pass over the edges in rank order, the adjacency lists filled as it goes (so
//      they hold the earlier edges only). For edge r = (a, b), the common earlier
//      neighbours c of a and b (a's marked, b's scanned) are the apexes of the
//      triangles whose last edge is r, and pairs of them joined by an earlier edge give
//      the tetrahedra. The last edge of a triangle always closes a cycle (its other two
//      edges join its ends earlier), so it is positive (a negative edge is not searched
//      for triangles, only joined to the lists) and the first triangle of r
//      claims row r at once (an apparent, zero-persistence pair); only the others are
//      reduced. dim 1 columns hold the positive edges only and dim 2 columns the
//      triangles that reduced to zero only (Bauer-Kerber-Reininghaus "clear and
//      compress": rows of negative simplices never carry a pivot). The triangles of r
//      are reduced before its tetrahedra, so their signs are known when needed.
//      Reduced columns live in one pool indexed by their pivot row (no per-column heap).
//   3'. dense graphs without dim 2 (flag_is_dense): dim 1 by cohomology instead, with
//      implicit coboundaries and no triangle list (dim1_by_cohomology, below).
//   4. unpaired positive simplices are essential (death = floor). Points come out per
//      dim in (birth rank, death rank) order, which is the canonical order up to equal
//      weights; runs of equal birth values are then sorted (no full sort).
//   Buffers are kept per thread and reused by the next call (a series of frames).
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "forcescape/common/cancel.hpp"
#include "forcescape/common/huge_pages.hpp"
#include "forcescape/common/out_of_memory.hpp"
#include "forcescape/common/radix_sort.hpp"
#include "forcescape/common/union_find.hpp"
#include "forcescape/topology/flag_persistence.hpp"

namespace forcescape::topology {
namespace {

using Rank = std::uint32_t;
constexpr Rank kNone = 0xFFFFFFFFu;

// Allocator for the engine's buffers. (1) Trivial elements are left uninitialised on
// resize: every buffer is written before it is read. (2) Large blocks are mapped with
// MAP_POPULATE: on the virtual machines this runs on a page fault costs ~12 us, a
// populated page under 1 us, and a one-shot run (the CLI) touches every page once, so
// first-touch faults were most of its flag-complex time (50,000 disks: 49 ms cold
// against 7 ms warm). Buffers are kept per thread, so later calls fault nothing.
// Under AddressSanitizer every block goes through the ordinary allocator, so that
// overflows of these buffers are still caught.
constexpr std::size_t kMapBytes = std::size_t{1} << 16;
#if defined(__SANITIZE_ADDRESS__)
#define FORCESCAPE_FLAG_MMAP 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#define FORCESCAPE_FLAG_MMAP 0
#endif
#endif
#if !defined(FORCESCAPE_FLAG_MMAP) && defined(__linux__) && defined(MAP_POPULATE)
#define FORCESCAPE_FLAG_MMAP 1
#endif
#ifndef FORCESCAPE_FLAG_MMAP
#define FORCESCAPE_FLAG_MMAP 0
#endif

#if FORCESCAPE_FLAG_MMAP
// The large blocks of one thread's buffers, carved from one region on 2 MB pages. The
// buffers of a 90,000-edge graph are ~8 MB in ~25 blocks: mapped one by one with
// MAP_POPULATE they cost ~2,000 4 KB page faults in the kernel (2.5-2.7 ms) and as
// much again to unmap at exit (0.3-0.5 ms); on huge pages the same memory is faulted
// in 1.2-1.4 ms and unmapped in 0.03 ms (measured on this VM). The region is reserved
// once (address space only, kRegion) and a block is faulted in when it is allocated;
// blocks are bumped from the top, the top one freed pops, others leave a hole (their
// whole pages given back) until the region is empty again. Whatever does not fit goes
// through map_pages as before.
class HugeArena {
 public:
  static constexpr std::size_t kRegion = std::size_t{256} << 20;  // blocks above go to map_pages anyway
  static constexpr std::size_t kAlign = 64;
  ~HugeArena() {
    if (map_) common::unmap_pages(map_, kRegion + common::kHugePage);
  }
  void* allocate(std::size_t bytes) {
    if (!ready_ && !init()) return nullptr;
    if (base_ == nullptr) return nullptr;  // the region could not be mapped (an address-space limit): the caller maps its own
    const std::size_t size = (bytes + kAlign - 1) / kAlign * kAlign;
    if (size < bytes || size > kRegion - used_) return nullptr;
    char* p = base_ + used_;
    common::populate_pages(p, size);
    used_ += size;
    high_ = std::max(high_, used_);
    ++live_;
    return p;
  }
  bool owns(const void* p) const {
    return base_ != nullptr && static_cast<const char*>(p) >= base_ && static_cast<const char*>(p) < base_ + kRegion;
  }
  void deallocate(void* p, std::size_t bytes) noexcept {
    const std::size_t size = (bytes + kAlign - 1) / kAlign * kAlign;
    char* c = static_cast<char*>(p);
    if (--live_ == 0) {
      // Empty: the pages stay for the next call, unless more than kKeep are resident
      // (a very large graph's buffers, ReleaseIfLarge).
      used_ = 0;
      if (high_ > kKeep) {
        release(base_, high_);
        high_ = 0;
      }
      return;
    }
    if (c + size == base_ + used_) {
      used_ = static_cast<std::size_t>(c - base_);
      return;
    }
    release(c, size);  // a hole: its whole pages back to the system
  }

 private:
  static constexpr std::size_t kKeep = std::size_t{64} << 20;
  bool init() {
    ready_ = true;
    void* m = common::map_pages(kRegion + common::kHugePage, false);
    if (m == nullptr) return false;
    map_ = m;
    const auto a = reinterpret_cast<std::uintptr_t>(m);
    base_ = reinterpret_cast<char*>((a + common::kHugePage - 1) & ~(std::uintptr_t{common::kHugePage} - 1));
#if defined(MADV_HUGEPAGE)
    ::madvise(base_, kRegion, MADV_HUGEPAGE);
#endif
    return true;
  }
  static void release(char* p, std::size_t bytes) noexcept {
    constexpr std::uintptr_t kPage = 4096;
    const auto a = reinterpret_cast<std::uintptr_t>(p);
    const std::uintptr_t lo = (a + kPage - 1) & ~(kPage - 1), hi = (a + bytes) & ~(kPage - 1);
    if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_DONTNEED);
  }
  bool ready_ = false;
  void* map_ = nullptr;
  char* base_ = nullptr;
  std::size_t used_ = 0, live_ = 0, high_ = 0;
};

// The calling thread's arena; workspace() calls it first, so that it outlives the
// thread's Workspace (thread_local objects are destroyed in reverse order).
HugeArena& huge_arena() {
  thread_local HugeArena a;
  return a;
}
#endif

template <class T>
struct NoInit {
  using value_type = T;
  NoInit() = default;
  template <class U>
  NoInit(const NoInit<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (n > std::numeric_limits<std::size_t>::max() / sizeof(T)) throw std::bad_array_new_length();
#if FORCESCAPE_FLAG_MMAP
    if (n * sizeof(T) >= kMapBytes) {
      if (n * sizeof(T) <= (std::size_t{256} << 20))
        if (void* a = huge_arena().allocate(n * sizeof(T))) return static_cast<T*>(a);
      // (a huge block is left to fault lazily: populating a vector's spare capacity
      // would count in the resident size)
      void* p = common::map_pages(n * sizeof(T), n * sizeof(T) <= (std::size_t{256} << 20));
      if (p == nullptr) throw std::bad_alloc();
      return static_cast<T*>(p);
    }
#endif
    return std::allocator<T>{}.allocate(n);
  }
  void deallocate(T* p, std::size_t n) noexcept {
#if FORCESCAPE_FLAG_MMAP
    if (n * sizeof(T) >= kMapBytes) {
      HugeArena& a = huge_arena();
      if (a.owns(p)) a.deallocate(p, n * sizeof(T));
      else common::unmap_pages(p, n * sizeof(T));
      return;
    }
#endif
    std::allocator<T>{}.deallocate(p, n);
  }
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... A>
  void construct(U* p, A&&... a) {
    ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
  }
  friend bool operator==(const NoInit&, const NoInit&) { return true; }
};
template <class T>
using Buf = std::vector<T, NoInit<T>>;

// An edge's dense ends (a < b), in input order.
struct Ends {
  std::uint32_t a, b;
};

struct Nbr {
  std::uint32_t v;  // neighbour (dense id)
  Rank r;           // rank of the edge to it
};

// The first common neighbour c of two id-sorted lists [p, pe) and [q, qe) whose edges
// both rank below `bound` (the apex of a triangle whose last edge is `bound`): true with
// p and q on c, false at an end. The apparent pairs and the coboundary's phase 0 both
// walk this merge.
inline bool first_common_below(const Nbr*& p, const Nbr* pe, const Nbr*& q, const Nbr* qe, Rank bound) {
  while (p != pe && q != qe) {
    if (p->v < q->v) {
      ++p;
    } else if (q->v < p->v) {
      ++q;
    } else {
      if (p->r < bound && q->r < bound) return true;
      ++p, ++q;
    }
  }
  return false;
}

// A walk along one edge's coboundary in key order (dim1_by_cohomology).
struct Cursor {
  std::uint64_t key;  // current entry
  Rank f;             // the edge whose coboundary this walks
  std::uint32_t i, j; // phase 0: positions in the id-sorted lists of f's ends;
                      // phase 1: positions in their rank-sorted lists
  std::uint32_t phase;
};

// Everything a computation allocates, kept per thread so that a series of frames (or
// benchmark repetitions) reuses the memory instead of faulting it in again.
struct Workspace {
  Buf<Ends> ends;                    // the edges' dense ends, input order
  Buf<std::uint32_t> count;          // counting-sort buckets (n_vertices + 1)
  Buf<std::uint64_t> key, key2;      // radix sort keys
  Buf<std::uint32_t> val, val2;      // radix sort payloads
  Buf<std::uint64_t> tkey, tkey2;    // long runs of equal weights: (a, b) keys
  Buf<std::uint32_t> tval, tval2;
  std::vector<std::uint32_t> hist;   // radix sort histograms
  Buf<std::int64_t> ids;             // id compaction (large ids only)
  // rank order
  Buf<std::uint32_t> ra, rb, index;
  Buf<std::uint8_t> negative;
  Buf<std::uint32_t> parent;
  Buf<Rank> birth;
  // adjacency (CSR, neighbours ascending)
  Buf<std::uint32_t> adj_start;
  Buf<Nbr> adj;
  // reduction
  Buf<std::uint32_t> pool;           // reduced columns, ascending entries
  Buf<std::uint32_t> col1, len1;     // dim 1: row (edge rank) -> column in pool
  Buf<Rank> death1;                  // edge rank -> rank of the killing triangle's edge
  Buf<std::uint32_t> tri_start;      // edge rank -> first triangle id (dims 2)
  Buf<std::uint32_t> tri_apex;       // triangle id -> apex vertex
  Buf<std::uint8_t> tri_zero;        // triangle id -> reduced to zero (positive)
  Buf<std::uint32_t> col2, len2;     // dim 2: row (triangle id) -> column in pool
  Buf<Rank> death2;                  // triangle id -> rank of the killing tet's edge
  Buf<std::uint32_t> work, tmp;
  struct Apex {
    std::uint32_t c;
    Rank ra, rb;
  };
  Buf<Apex> apexes;
  struct Mark {
    std::uint32_t stamp, r;
  };
  Buf<Mark> mark, amark;
  Buf<Rank> death0;
  Buf<std::pair<Rank, Rank>> raw;
  // dim 1 by cohomology (dense graphs)
  Buf<Rank> by_ends;                 // the kept edges' ranks in (a, b) order
  Buf<std::uint32_t> rpos;           // edge rank -> its positions in its ends' rank lists
  Buf<std::uint32_t> cstart;         // CSR by neighbour id: vertex -> first entry
  Buf<Nbr> cadj;                     // neighbours ascending by id, with the edge's rank
  Buf<std::uint32_t> min_apex;       // edge rank -> smallest apex of its own triangles
  Buf<Rank> rank_mat;                // n x n edge ranks (small n only)
  Buf<Rank> vwork;                   // working reduction column (edge ranks)
  Buf<Cursor> cursors, same;         // working coboundary: a heap of cursors
  Buf<Rank> vpool;                   // stored reduction columns
  Buf<std::uint64_t> pkey;           // pivot table: triangle key (kNoKey: empty)
  Buf<std::uint32_t> pval;           // pivot table: column's offset in vpool
  Buf<std::uint32_t> plen;           // pivot table: column's length
  std::uint32_t steps = 0;           // reduction steps, for the cancellation polls
};

// common::poll_cancel() every 1024 reduction steps (a column addition or a pivot search:
// about 0.05-1 ms of work between polls). Every buffer is re-initialised by the next
// call, so a Cancelled unwinding from here leaves nothing behind.
inline void poll_every_1024(Workspace& ws) {
  if ((++ws.steps & 1023u) == 0) common::poll_cancel();
}

Workspace& workspace() {
#if FORCESCAPE_FLAG_MMAP
  (void)huge_arena();  // constructed before ws: destroyed after it
#endif
  thread_local Workspace ws;
  return ws;
}

template <class V>
void fit(V& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}

// Order-preserving key, ascending key = descending weight (weights are finite, >= 0,
// and -0 already folded into +0).
inline std::uint64_t desc_key(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return ~b;
}

inline double weight_of(std::uint64_t key) {
  const std::uint64_t b = ~key;
  double x;
  std::memcpy(&x, &b, sizeof x);
  return x;
}

// Stable LSD radix sort of (key, val) pairs by the kPasses low kBits-digits of
// sort_key(key), skipping digits on which all keys agree. Result in key/val.
template <int kBits, int kPasses, class SortKey>
void lsd_passes(Buf<std::uint64_t>& key, Buf<std::uint32_t>& val, Buf<std::uint64_t>& key2, Buf<std::uint32_t>& val2,
                std::vector<std::uint32_t>& hist, std::size_t n, SortKey sort_key) {
  constexpr std::uint64_t kMask = (std::uint64_t{1} << kBits) - 1;
  fit(key2, n);
  fit(val2, n);
  std::uint64_t *k = key.data(), *k2 = key2.data();
  std::uint32_t *v = val.data(), *v2 = val2.data();
  common::lsd_radix_sort<kBits, kPasses>(
      n, hist, [&](std::size_t i, int d) { return static_cast<std::size_t>((sort_key(k[i]) >> (kBits * d)) & kMask); },
      [&](std::size_t i, std::size_t j) {
        k2[j] = k[i];
        v2[j] = v[i];
      },
      [&] {
        std::swap(k, k2);
        std::swap(v, v2);
      });
  if (k != key.data()) {  // the result is in key2/val2
    key.swap(key2);
    val.swap(val2);
  }
}

// The whole 64-bit key: 8-bit digits for short inputs, 11-bit (6 passes) for long ones.
template <int kBits>
void radix_sort_bits(Buf<std::uint64_t>& key, Buf<std::uint32_t>& val, Buf<std::uint64_t>& key2,
                     Buf<std::uint32_t>& val2,
                     std::vector<std::uint32_t>& hist, std::size_t n) {
  lsd_passes<kBits, (64 + kBits - 1) / kBits>(key, val, key2, val2, hist, n, [](std::uint64_t k) { return k; });
}

void radix_sort(Buf<std::uint64_t>& key, Buf<std::uint32_t>& val, Buf<std::uint64_t>& key2,
                Buf<std::uint32_t>& val2,
                std::vector<std::uint32_t>& hist, std::size_t n) {
  if (n < 2) return;
  if (n < 8192) radix_sort_bits<8>(key, val, key2, val2, hist, n);
  else radix_sort_bits<11>(key, val, key2, val2, hist, n);
}

// The weights' sort (filtration_order): the same order as radix_sort, in half its
// passes on a wide range of keys. Force weights are doubles of a few binades, so their
// keys span ~57 bits (six 11-bit passes) while 90,000 of them are told apart by far
// fewer: the keys are sorted stably by the top 33 bits of key - min (three passes),
// then every run of equal prefixes is put in (key, input order) order, which is
// what the full sort gives (val holds the input order, ascending, when this is called).
// On the 50,000-disk packing (90,517 edges) the runs are a handful of pairs; a
// run is left alone when it is already in key order (equal keys keep input order), and
// a long unsorted one (keys crowded into one prefix) is std::sorted, O(L log L).
void sort_weight_keys(Buf<std::uint64_t>& key, Buf<std::uint32_t>& val, Buf<std::uint64_t>& key2,
                      Buf<std::uint32_t>& val2, std::vector<std::uint32_t>& hist, std::size_t n) {
  constexpr int kBits = 11, kPrefix = 33, kPasses = kPrefix / kBits;
  if (n < 8192) return radix_sort(key, val, key2, val2, hist, n);
  std::uint64_t lo = key[0], hi = key[0];
  for (std::size_t i = 1; i < n; ++i) lo = std::min(lo, key[i]), hi = std::max(hi, key[i]);
  const int width = static_cast<int>(std::bit_width(hi - lo));
  if (width <= kPrefix + kBits) return radix_sort(key, val, key2, val2, hist, n);
  const int shift = width - kPrefix;
  auto prefix = [&](std::uint64_t k) { return (k - lo) >> shift; };
  lsd_passes<kBits, kPasses>(key, val, key2, val2, hist, n, prefix);
  std::uint64_t* k = key.data();
  std::uint32_t* v = val.data();
  for (std::size_t from = 0; from + 1 < n;) {
    const std::uint64_t p = prefix(k[from]);
    std::size_t to = from + 1;
    bool sorted = true;
    for (; to < n && prefix(k[to]) == p; ++to) sorted &= k[to - 1] <= k[to];
    if (!sorted) {
      const std::size_t len = to - from;
      if (len <= 32) {
        for (std::size_t i = from + 1; i < to; ++i) {  // stable: moves past greater keys only
          const std::uint64_t ki = k[i];
          const std::uint32_t vi = v[i];
          std::size_t j = i;
          for (; j > from && k[j - 1] > ki; --j) k[j] = k[j - 1], v[j] = v[j - 1];
          k[j] = ki, v[j] = vi;
        }
      } else {
        std::vector<std::pair<std::uint64_t, std::uint32_t>> run(len);
        for (std::size_t i = 0; i < len; ++i) run[i] = {k[from + i], v[from + i]};
        std::sort(run.begin(), run.end());  // (key, input order): val is unique
        for (std::size_t i = 0; i < len; ++i) k[from + i] = run[i].first, v[from + i] = run[i].second;
      }
    }
    from = to;
  }
}

[[noreturn]] void throw_defect(const WeightedGraph& g) {
  auto defect = find_defect(g);
  if (!defect) throw std::logic_error("flag_persistence: defect detection disagrees with find_defect");
  throw std::invalid_argument("edge " + std::to_string(defect->edge) + ": " + defect->what);
}

// Symmetric difference of the ascending column `work` with pool[off, off + len).
void add_column(Buf<std::uint32_t>& work, const std::uint32_t* other, std::uint32_t len,
                Buf<std::uint32_t>& tmp) {
  tmp.resize(work.size() + len);
  std::uint32_t* out = tmp.data();
  const std::uint32_t *p = work.data(), *pe = p + work.size(), *q = other, *qe = other + len;
  while (p != pe && q != qe) {
    if (*p < *q) *out++ = *p++;
    else if (*q < *p) *out++ = *q++;
    else ++p, ++q;
  }
  while (p != pe) *out++ = *p++;
  while (q != qe) *out++ = *q++;
  tmp.resize(static_cast<std::size_t>(out - tmp.data()));
  work.swap(tmp);
}

// Reduces `work` (ascending) against the stored pivot columns col/len (indexed by pivot
// row). Returns the pivot row it claims (and stores it), or kNone if it reduced to zero.
template <class V>
Rank reduce_column(Workspace& ws, V& col, V& len) {
  auto& work = ws.work;
  while (!work.empty()) {
    poll_every_1024(ws);
    const Rank low = work.back();
    if (len[low] == 0) {
      col[low] = static_cast<std::uint32_t>(ws.pool.size());
      len[low] = static_cast<std::uint32_t>(work.size());
      ws.pool.insert(ws.pool.end(), work.begin(), work.end());
      return low;
    }
    add_column(work, ws.pool.data() + col[low], len[low], ws.tmp);
  }
  return kNone;
}

// ---- dim 1 by cohomology, for dense graphs ----
// Why: on a dense graph the triangles outnumber the edges by a factor of the degree and
// the boundary columns fill in (K200: 16.6 s), while the coboundaries of the few edges
// that are not paired at once reduce in a handful of steps (the duality of de Silva,
// Morozov and Vejdemo-Johansson: same pairs; ideas of Bauer's Ripser, written anew).
// A triangle is never stored: its key is (rank of its last edge) * n + apex (the vertex
// off that edge), which is its position in the filtration order (last edge, apex) that
// the boundary pass uses too. The columns are the positive edges (negative ones are
// cleared by dim 0), latest first. The smallest coboundary entry of an edge r is its
// own triangle with the smallest apex if it has one: an apparent pair of zero
// persistence, no work, and recognised from the triangle alone (min_apex[last] ==
// apex), so it needs no table. The other edges (those closing a cycle that bounds no
// triangle yet) are reduced; a column whose pivot is free on arrival is an emergent
// pair. Only the reduction matrix is kept (which edges were added), and a coboundary is
// never listed: each added edge is a cursor that yields its cofacets in key order
// (below), the working column a heap of cursors, so only the entries up to the pivot
// are ever generated.

// Offsets of the per-vertex neighbour lists of edges 0..m-1 (CSR: start[v] .. start[v+1]),
// and `fill` set to each list's first free slot, for the two adjacency builds below.
void csr_offsets(const std::uint32_t* ra, const std::uint32_t* rb, std::size_t m, std::size_t n_vert,
                 Buf<std::uint32_t>& start, Buf<std::uint32_t>& fill) {
  start.assign(n_vert + 1, 0);
  for (std::size_t r = 0; r < m; ++r) {
    ++start[ra[r] + 1];
    ++start[rb[r] + 1];
  }
  for (std::size_t v = 0; v < n_vert; ++v) start[v + 1] += start[v];
  fill.assign(start.begin(), start.end() - 1);
}

// The cohomology pass as a class: the neighbour lists, the apparent pairs, the cursors
// that walk a coboundary, the working column (a heap of cursors), the pivot table, and
// the reduction of one column; run() is the outline.
class CohomologyPass {
 public:
  CohomologyPass(Workspace& ws, std::size_t n_vert, std::size_t m, const std::uint32_t* ra, const std::uint32_t* rb,
                 const std::uint8_t* negative)
      : ws_(ws), n_vert_(n_vert), m_(m), n_(n_vert), ra_(ra), rb_(rb), negative_(negative) {}

  void run() {
    build_lists();
    build_rank_matrix();
    find_apparent_pairs();
    clear_pivot_table();
    std::uint32_t pivots = 0;
    for (Rank r = static_cast<Rank>(m_); r-- > 0;) {
      if ((r & 4095u) == 0) common::poll_cancel();
      if (negative_[r]) continue;
      if (ws_.min_apex[r] != kNone) {  // apparent pair (r, its own triangle): zero persistence
        ws_.len1[r] = 1;
        ws_.death1[r] = r;
        continue;
      }
      reduce(r, pivots);
    }
  }

 private:
  static constexpr std::uint64_t kEnd = ~std::uint64_t{0};
  static constexpr std::uint64_t kNoKey = ~std::uint64_t{0};

  // The kept edges in (a, b) order (two stable counting sorts of their ranks); neighbour
  // lists by id (ascending by construction: (a, b) order gives a's smaller neighbours
  // before its larger ones) and by rank.
  void build_lists() {
    auto& st = ws_.cstart;
    auto& fill = ws_.count;
    auto& by_ends = ws_.by_ends;
    fit(by_ends, m_);
    fit(ws_.val2, m_);
    Rank* tmp = ws_.val2.data();
    fill.assign(n_vert_ + 1, 0);
    for (Rank r = 0; r < m_; ++r) ++fill[rb_[r] + 1];
    for (std::size_t v = 0; v < n_vert_; ++v) fill[v + 1] += fill[v];
    for (Rank r = 0; r < m_; ++r) tmp[fill[rb_[r]]++] = r;
    fill.assign(n_vert_ + 1, 0);
    for (Rank r = 0; r < m_; ++r) ++fill[ra_[r] + 1];
    for (std::size_t v = 0; v < n_vert_; ++v) fill[v + 1] += fill[v];
    for (std::size_t i = 0; i < m_; ++i) by_ends[fill[ra_[tmp[i]]]++] = tmp[i];
    csr_offsets(ra_, rb_, m_, n_vert_, st, fill);
    fit(ws_.cadj, 2 * m_);
    adj_ = ws_.cadj.data();
    for (std::size_t i = 0; i < m_; ++i) {
      const Rank r = by_ends[i];
      adj_[fill[ra_[r]]++] = {rb_[r], r};
      adj_[fill[rb_[r]]++] = {ra_[r], r};
    }
    fill.assign(st.begin(), st.end() - 1);
    fit(ws_.adj, 2 * m_);
    radj_ = ws_.adj.data();
    fit(ws_.rpos, 2 * m_);
    pos_ = ws_.rpos.data();
    for (Rank r = 0; r < m_; ++r) {
      pos_[2 * r] = fill[ra_[r]];
      radj_[fill[ra_[r]]++] = {rb_[r], r};
      pos_[2 * r + 1] = fill[rb_[r]];
      radj_[fill[rb_[r]]++] = {ra_[r], r};
    }
    st_ = st.data();
  }

  // The rank of the edge u-c (kNone if none): a rank matrix when it is small against
  // the edges (n^2 <= 32 m: at most 128 bytes an edge), else a binary search by id.
  void build_rank_matrix() {
    matrix_ = n_ * n_ <= 32 * static_cast<std::uint64_t>(m_) + 4096;
    if (!matrix_) return;
    auto& mat = ws_.rank_mat;
    mat.assign(n_ * n_, kNone);
    for (Rank r = 0; r < m_; ++r) mat[ra_[r] * n_ + rb_[r]] = mat[rb_[r] * n_ + ra_[r]] = r;
    mat_ = mat.data();
  }
  Rank edge_rank(std::uint32_t u, std::uint32_t c) const {
    if (matrix_) return mat_[u * n_ + c];
    const Nbr *lo = adj_ + st_[u], *hi = adj_ + st_[u + 1];
    const Nbr* p = std::lower_bound(lo, hi, c, [](const Nbr& x, std::uint32_t v) { return x.v < v; });
    return p != hi && p->v == c ? p->r : kNone;
  }

  // Apparent pairs: the smallest apex among the triangles whose last edge is r (kNone if
  // r has none); the other positive edges are the columns to reduce.
  void find_apparent_pairs() {
    auto& min_apex = ws_.min_apex;
    fit(min_apex, m_);
    n_cols_ = 0;
    for (Rank r = 0; r < m_; ++r) {
      std::uint32_t found = kNone;
      if (!negative_[r]) {
        const Nbr *p = adj_ + st_[ra_[r]], *pe = adj_ + st_[ra_[r] + 1];
        const Nbr *q = adj_ + st_[rb_[r]], *qe = adj_ + st_[rb_[r] + 1];
        if (first_common_below(p, pe, q, qe, r)) found = p->v;
        n_cols_ += found == kNone;
      }
      min_apex[r] = found;
    }
    min_apex_ = min_apex.data();
  }

  // The coboundary of f = (a, b) in key order. Phase 0: its own triangles (both other
  // edges earlier), key f * n + c by apex c, from the id-sorted lists. Phase 1: the
  // triangles whose last edge is a-c (rank x > f, with b-c earlier than x: key x n + b)
  // or b-c (rank y > f, a-c earlier: key y n + a); walking a's and b's rank-sorted
  // lists from the first rank above f yields them in key order (x != y), each c
  // accepted from exactly one side.
  void next_a(Cursor& k) const {  // a's side: first accepted position >= k.i
    const std::uint32_t a = ra_[k.f], b = rb_[k.f];
    for (const std::uint32_t e = st_[a + 1]; k.i < e; ++k.i)
      if (edge_rank(b, radj_[k.i].v) < radj_[k.i].r) return;
  }
  void next_b(Cursor& k) const {
    const std::uint32_t a = ra_[k.f], b = rb_[k.f];
    for (const std::uint32_t e = st_[b + 1]; k.j < e; ++k.j)
      if (edge_rank(a, radj_[k.j].v) < radj_[k.j].r) return;
  }
  void phase1_key(Cursor& k) const {
    const std::uint32_t a = ra_[k.f], b = rb_[k.f];
    const std::uint64_t x = k.i < st_[a + 1] ? radj_[k.i].r * n_ + b : kEnd;
    const std::uint64_t y = k.j < st_[b + 1] ? radj_[k.j].r * n_ + a : kEnd;
    k.key = std::min(x, y);
  }
  void start_phase1(Cursor& k) const {
    k.phase = 1;  // from the first positions in a's and b's rank lists with rank > f
    k.i = pos_[2 * k.f] + 1;
    k.j = pos_[2 * k.f + 1] + 1;
    next_a(k);
    next_b(k);
    phase1_key(k);
  }
  void next0(Cursor& k) const {  // phase 0: the next common earlier neighbour from (i, j)
    if (matrix_) {  // k.i is the apex: the first c >= k.i with both edges to f's ends
      // earlier, read off two rows of the rank matrix (a dense graph's id-sorted lists
      // are nearly complete: merging them cost ~deg a cursor even when f, early, has few
      // triangles of its own; G(300, 1/2) 3.8 -> 1.8 s)
      const Rank* ea = mat_ + ra_[k.f] * n_;
      const Rank* eb = mat_ + rb_[k.f] * n_;
      for (std::uint32_t c = k.i; c < n_; ++c)
        if (std::max(ea[c], eb[c]) < k.f) {
          k.i = c;
          k.key = k.f * n_ + c;
          return;
        }
      start_phase1(k);
      return;
    }
    const Nbr *p = adj_ + k.i, *pe = adj_ + st_[ra_[k.f] + 1];
    const Nbr *q = adj_ + k.j, *qe = adj_ + st_[rb_[k.f] + 1];
    if (first_common_below(p, pe, q, qe, k.f)) {
      k.i = static_cast<std::uint32_t>(p - adj_);
      k.j = static_cast<std::uint32_t>(q - adj_);
      k.key = k.f * n_ + p->v;
      return;
    }
    start_phase1(k);
  }
  Cursor start(Rank f) const {
    Cursor k{0, f, st_[ra_[f]], st_[rb_[f]], 0};
    if (min_apex_[f] == kNone) {
      start_phase1(k);
    } else if (matrix_) {  // its first own triangle is known
      k.i = min_apex_[f];
      k.key = f * n_ + k.i;
    } else {
      next0(k);
    }
    return k;
  }
  void advance(Cursor& k) const {
    if (k.phase == 0) {
      ++k.i, ++k.j;  // past the common neighbour just yielded
      next0(k);
    } else if (k.i < st_[ra_[k.f] + 1] && k.key == radj_[k.i].r * n_ + rb_[k.f]) {
      ++k.i;
      next_a(k);
      phase1_key(k);
    } else {
      ++k.j;
      next_b(k);
      phase1_key(k);
    }
  }

  // The working column: a min-heap of cursors by key (a function object, inlined into
  // the heap operations; a function pointer is not).
  struct Later {
    bool operator()(const Cursor& x, const Cursor& y) const { return x.key > y.key; }
  };
  static constexpr Later later{};
  void push(const Cursor& k) {
    if (k.key == kEnd) return;
    auto& heap = ws_.cursors;
    heap.push_back(k);
    std::push_heap(heap.begin(), heap.end(), later);
  }
  // the smallest key held by an odd number of cursors (Z/2), or kNoKey; the cursors
  // holding smaller keys or an even number of this one are advanced past it, and one
  // cursor is left on the pivot
  std::uint64_t pivot() {
    auto& heap = ws_.cursors;
    auto& same = ws_.same;
    while (!heap.empty()) {
      const std::uint64_t key = heap.front().key;
      same.clear();
      while (!heap.empty() && heap.front().key == key) {
        std::pop_heap(heap.begin(), heap.end(), later);
        same.push_back(heap.back());
        heap.pop_back();
      }
      const bool odd = same.size() % 2 == 1;
      for (std::size_t s = odd ? 1 : 0; s < same.size(); ++s) {
        advance(same[s]);
        push(same[s]);
      }
      if (odd) {
        push(same[0]);
        return key;
      }
    }
    return kNoKey;
  }

  // The pivot table: triangle key -> stored reduction column (open addressing).
  void clear_pivot_table() {
    std::size_t cap = 16;
    while (cap < 2 * n_cols_ + 16) cap *= 2;
    ws_.pkey.assign(cap, kNoKey);
    fit(ws_.pval, cap);
    fit(ws_.plen, cap);
    mask_ = cap - 1;
    ws_.vpool.clear();
  }
  std::size_t slot(std::uint64_t k) const {
    std::uint64_t h = (k * 0x9E3779B97F4A7C15ull) >> 20;
    while (ws_.pkey[h & mask_] != k && ws_.pkey[h & mask_] != kNoKey) ++h;
    return static_cast<std::size_t>(h & mask_);
  }
  // (r, piv) is a pair: the reduction column V (Z/2: pairs of equal entries cancel) stored
  // under its pivot.
  void store_pair(Rank r, std::uint64_t piv, std::size_t s) {
    auto& V = ws_.vwork;
    std::sort(V.begin(), V.end());
    std::size_t o = 0;
    for (std::size_t i = 0; i < V.size();) {
      if (i + 1 < V.size() && V[i] == V[i + 1]) i += 2;
      else V[o++] = V[i++];
    }
    V.resize(o);
    if (ws_.vpool.size() + V.size() >= kNone) throw std::length_error("flag persistence: reduction too large");
    ws_.pkey[s] = piv;
    ws_.pval[s] = static_cast<std::uint32_t>(ws_.vpool.size());
    ws_.plen[s] = static_cast<std::uint32_t>(V.size());
    ws_.vpool.insert(ws_.vpool.end(), V.begin(), V.end());
    ws_.len1[r] = 1;
    ws_.death1[r] = static_cast<Rank>(piv / n_);
  }

  // The column of edge r: add the columns of the pivots it meets until its pivot is free
  // (an emergent pair when that happens at once) or it runs out (essential).
  void reduce(Rank r, std::uint32_t& pivots) {
    auto& V = ws_.vwork;
    ws_.cursors.clear();
    push(start(r));
    V.clear();
    V.push_back(r);
    ws_.len1[r] = 0;  // essential unless a pivot is found
    for (std::uint64_t piv; (piv = pivot()) != kNoKey;) {
      if ((++pivots & 1023u) == 0) common::poll_cancel();  // a local counter: kept in a register
      const Rank last = static_cast<Rank>(piv / n_);
      const std::uint32_t apex = static_cast<std::uint32_t>(piv % n_);
      if (apex == min_apex_[last]) {  // claimed by the apparent column of edge `last`
        push(start(last));
        V.push_back(last);
        continue;
      }
      const std::size_t s = slot(piv);
      if (ws_.pkey[s] == kNoKey) {
        store_pair(r, piv, s);
        return;
      }
      const std::uint32_t off = ws_.pval[s], len = ws_.plen[s];
      for (std::uint32_t i = 0; i < len; ++i) {
        const Rank f = ws_.vpool[off + i];
        push(start(f));
        V.push_back(f);
      }
    }
  }

  Workspace& ws_;
  const std::size_t n_vert_, m_;
  const std::uint64_t n_;  // a triangle's key is (rank of its last edge) * n + apex
  const std::uint32_t *ra_, *rb_;
  const std::uint8_t* negative_;
  const std::uint32_t* st_ = nullptr;  // CSR offsets of both neighbour lists
  Nbr* adj_ = nullptr;                 // neighbours ascending by id
  Nbr* radj_ = nullptr;                // neighbours ascending by rank
  std::uint32_t* pos_ = nullptr;       // rank r -> where r is in its ends' rank lists (2 r, 2 r + 1)
  bool matrix_ = false;
  const Rank* mat_ = nullptr;
  const std::uint32_t* min_apex_ = nullptr;
  std::size_t n_cols_ = 0;
  std::uint64_t mask_ = 0;
};

void dim1_by_cohomology(Workspace& ws, std::size_t n_vert, std::size_t m, const std::uint32_t* ra,
                        const std::uint32_t* rb, const std::uint8_t* negative) {
  CohomologyPass(ws, n_vert, m, ra, rb, negative).run();
}

// ---- the steps of flag_persistence, in the order the outline below calls them ----

// Points are gathered as (birth rank, death rank or kEssential) in ws.raw, dim by dim.
constexpr Rank kNoPoint = kNone, kEssential = kNone - 1;

// The kept edges in filtration order (rank 0 = strongest): what every step after the
// sort reads. The arrays live in the workspace.
struct Filtration {
  std::size_t m = 0;       // kept edges (weight >= floor)
  std::size_t n_vert = 0;  // dense vertex ids 0 .. n_vert - 1
  // rank -> weight, read off the sorted keys (no array of its own: 8 bytes an edge less
  // to fault in and write, on a one-shot run)
  struct Weights {
    const std::uint64_t* key = nullptr;
    double operator[](std::size_t r) const { return weight_of(key[r]); }
  } w;
  const std::uint32_t* ra = nullptr;     // rank -> smaller end
  const std::uint32_t* rb = nullptr;     // rank -> larger end
  const std::uint32_t* index = nullptr;  // rank -> index into g.edges
  double floor = 0;
};

// Step 1a. Per-edge checks (find_defect() names the first defect) and the largest id.
std::int64_t validate_edges(const WeightedGraph& g) {
  std::int64_t max_id = -1;
  bool bad = false;
  for (const WeightedEdge& e : g.edges) {
    // false for NaN, +-inf and negative weights (-0 passes, as in find_defect)
    bad |= !(e.weight >= 0 && e.weight <= std::numeric_limits<double>::max());
    bad |= (e.u < 0) | (e.v < 0) | (e.u == e.v);
    max_id = std::max(max_id, std::max(e.u, e.v));
  }
  if (bad) throw_defect(g);
  return max_id;
}

// Step 1b. The dense ends a < b of every edge into ws.ends (input order), with
// order-preserving dense vertex ids: the ids themselves when they are small. Returns the
// number of vertex ids.
std::size_t number_vertices(const WeightedGraph& g, std::int64_t max_id, Workspace& ws) {
  const std::size_t m_all = g.edges.size();
  fit(ws.ends, m_all);
  Ends* in = ws.ends.data();
  auto record = [&](std::size_t i, std::uint32_t u, std::uint32_t v) { in[i] = {std::min(u, v), std::max(u, v)}; };
  if (max_id < static_cast<std::int64_t>(std::min<std::size_t>(4 * m_all + 1024, kNone))) {
    for (std::size_t i = 0; i < m_all; ++i)
      record(i, static_cast<std::uint32_t>(g.edges[i].u), static_cast<std::uint32_t>(g.edges[i].v));
    return static_cast<std::size_t>(max_id + 1);
  }
  auto& ids = ws.ids;
  ids.clear();
  for (const WeightedEdge& e : g.edges) {
    ids.push_back(e.u);
    ids.push_back(e.v);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  if (ids.size() >= kNone) throw std::length_error("flag persistence: too many vertices");
  auto dense = [&](std::int64_t id) {
    return static_cast<std::uint32_t>(std::lower_bound(ids.begin(), ids.end(), id) - ids.begin());
  };
  for (std::size_t i = 0; i < m_all; ++i) record(i, dense(g.edges[i].u), dense(g.edges[i].v));
  return ids.size();
}

// Step 1c. Duplicate edges: the larger ends grouped by the smaller one (one counting
// sort of 4-byte ends), a vertex stamp per group.
void check_duplicates(const WeightedGraph& g, std::size_t n_vert, Workspace& ws) {
  const std::size_t m_all = g.edges.size();
  const Ends* in = ws.ends.data();
  auto& count = ws.count;
  count.assign(n_vert + 1, 0);
  for (std::size_t i = 0; i < m_all; ++i) ++count[in[i].a + 1];
  for (std::size_t v = 0; v < n_vert; ++v) count[v + 1] += count[v];
  fit(ws.val2, m_all);
  std::uint32_t* b_by_a = ws.val2.data();
  for (std::size_t i = 0; i < m_all; ++i) b_by_a[count[in[i].a]++] = in[i].b;
  auto& stamp = ws.parent;  // (dim 0 sets it again)
  stamp.assign(n_vert, kNone);
  for (std::size_t v = 0, i = 0; v < n_vert; ++v)  // group v ends at count[v] now
    for (const std::size_t e = count[v]; i < e; ++i) {
      if (stamp[b_by_a[i]] == v) throw_defect(g);
      stamp[b_by_a[i]] = static_cast<std::uint32_t>(v);
    }
}

// Step 1d. The options (after the graph: a defect is reported whatever the dims).
void check_options(const FlagOptions& opt) {
  if (opt.dims.max_dim() > 2) throw std::invalid_argument("flag persistence is computed up to dimension 2");
  if (!std::isfinite(opt.floor)) throw std::invalid_argument("the floor must be finite");
}

// The runs of equal keys in ws.key[0, m) put in (a, b) order of their edges (ws.val:
// edge indices): insertion sort for short runs (the usual case: none or a few), the
// radix sort of (a << 32 | b) for long ones (a force network with few force levels).
void order_ties_by_ends(Workspace& ws, std::size_t m) {
  const Ends* ends = ws.ends.data();
  std::uint64_t* key = ws.key.data();
  std::uint32_t* val = ws.val.data();
  auto ab = [&](std::uint32_t e) { return std::uint64_t{ends[e].a} << 32 | ends[e].b; };
  for (std::size_t from = 0; from < m;) {
    std::size_t to = from + 1;
    while (to < m && key[to] == key[from]) ++to;
    const std::size_t len = to - from;
    if (len <= 32) {
      for (std::size_t i = from + 1; i < to; ++i) {
        const std::uint32_t e = val[i];
        const std::uint64_t k = ab(e);
        std::size_t j = i;
        for (; j > from && ab(val[j - 1]) > k; --j) val[j] = val[j - 1];
        val[j] = e;
      }
    } else {
      fit(ws.tkey, len);
      fit(ws.tval, len);
      for (std::size_t i = 0; i < len; ++i) {
        ws.tkey[i] = ab(val[from + i]);
        ws.tval[i] = val[from + i];
      }
      radix_sort(ws.tkey, ws.tval, ws.tkey2, ws.tval2, ws.hist, len);
      std::copy(ws.tval.begin(), ws.tval.begin() + static_cast<std::ptrdiff_t>(len), val + from);
    }
    from = to;
  }
}

// Step 1e. The filtration order: the edges at or above the floor by (weight desc, a, b):
// a stable radix sort of the weights' bits (input order), then each run of equal
// weights put in (a, b) order (no two edges share both ends).
Filtration filtration_order(const WeightedGraph& g, Workspace& ws, std::size_t n_vert, double floor) {
  const std::size_t m_all = g.edges.size();
  fit(ws.key, m_all);
  fit(ws.val, m_all);
  std::size_t m = 0;
  for (std::size_t i = 0; i < m_all; ++i) {
    const double x = g.edges[i].weight + 0.0;  // -0 -> +0
    if (x < floor) continue;
    ws.key[m] = desc_key(x);
    ws.val[m] = static_cast<std::uint32_t>(i);
    ++m;
  }
  sort_weight_keys(ws.key, ws.val, ws.key2, ws.val2, ws.hist, m);
  order_ties_by_ends(ws, m);
  fit(ws.ra, m);
  fit(ws.rb, m);
  fit(ws.index, m);
  const Ends* ends = ws.ends.data();
  for (std::size_t r = 0; r < m; ++r) {
    const std::uint32_t e = ws.val[r];
    ws.ra[r] = ends[e].a;
    ws.rb[r] = ends[e].b;
    ws.index[r] = e;
  }
  return {m, n_vert, {ws.key.data()}, ws.ra.data(), ws.rb.data(), ws.index.data(), floor};
}

// Step 2. dim 0: Kruskal with the elder rule; marks the negative edges (those that
// merge) in ws.negative. A component is born with the edge that created it and no two
// share that edge, so the points of dim 0 are indexed by their birth rank:
// ws.death0[birth] (kNoPoint if none), filled only when `emit`.
void dim0_by_union_find(Workspace& ws, const Filtration& f, bool emit) {
  auto& parent = ws.parent;
  auto& birth = ws.birth;
  auto& death0 = ws.death0;
  parent.resize(f.n_vert);
  std::iota(parent.begin(), parent.end(), 0u);
  birth.assign(f.n_vert, kNone);
  ws.negative.assign(f.m, 0);
  if (emit) death0.assign(f.m, kNoPoint);
  for (Rank r = 0; r < f.m; ++r) {
    if ((r & 65535u) == 0) common::poll_cancel();
    const std::uint32_t a = f.ra[r], b = f.rb[r];
    if (birth[a] == kNone) birth[a] = r;
    if (birth[b] == kNone) birth[b] = r;
    const std::uint32_t xa = common::find_root(parent.data(), a), xb = common::find_root(parent.data(), b);
    if (xa == xb) continue;
    ws.negative[r] = 1;
    // Roots carry their component's birth edge; the younger (later) one dies.
    const std::uint32_t young = birth[xa] > birth[xb] || (birth[xa] == birth[xb] && xa > xb) ? xa : xb;
    const std::uint32_t old = young == xa ? xb : xa;
    if (emit && f.w[birth[young]] > f.w[r]) death0[birth[young]] = r;
    parent[young] = old;
  }
  if (emit)
    for (std::uint32_t v = 0; v < f.n_vert; ++v)
      if (parent[v] == v && birth[v] != kNone && f.w[birth[v]] > f.floor) death0[birth[v]] = kEssential;
}

void collect_dim0(Workspace& ws, const Filtration& f) {
  for (Rank r = 0; r < f.m; ++r)
    if (ws.death0[r] != kNoPoint) ws.raw.push_back({r, ws.death0[r]});
}

// Step 3, the choice: dim 1 by cohomology when forced, or automatically on a dense graph
// without dim 2 (flag_is_dense, counting the vertices that have an edge).
bool cohomology_chosen(Workspace& ws, const FlagOptions& opt, std::size_t m_all, std::size_t n_vert) {
  if (!opt.dims.has(1) || opt.dims.has(2)) return false;
  if (opt.algorithm != FlagAlgorithm::automatic) return opt.algorithm == FlagAlgorithm::cohomology;
  std::size_t with_edge = 0;  // vertices that have an edge
  auto& seen = ws.count;
  seen.assign(n_vert, 0);
  const Ends* ends = ws.ends.data();
  for (std::size_t i = 0; i < m_all; ++i) seen[ends[i].a] = seen[ends[i].b] = 1;
  for (std::size_t v = 0; v < n_vert; ++v) with_edge += seen[v];
  return flag_is_dense(static_cast<double>(m_all), static_cast<double>(with_edge));
}

// Step 3 (sparse graphs and every dim 2): the boundary pass. One pass over the edges in
// rank order, the adjacency lists filled as it goes (when edge r is reached, each
// vertex's list holds exactly its edges earlier than r, ascending by rank). The
// triangles of r are (r, apex c) for the common earlier neighbours c of its ends, the
// tetrahedra of r the pairs of those apexes joined by an earlier edge; both reduced as
// they come (file header, step 3).
class BoundaryPass {
 public:
  BoundaryPass(Workspace& ws, const Filtration& f, bool want2) : ws_(ws), f_(f), want2_(want2) {}

  void run() {
    prepare();
    for (Rank r = 0; r < f_.m; ++r) {
      if ((r & 1023u) == 0) common::poll_cancel();
      if (want2_) ws_.tri_start[r] = n_tri_;
      if (negative_[r]) {  // a merging edge closes no cycle: no triangle ends with it
        join(r);
        continue;
      }
      find_apexes(r);
      join(r);
      if (ws_.apexes.empty()) continue;
      if (want2_ && ws_.apexes.size() > 1) sort_apexes();
      reduce_triangles(r);
      const std::uint32_t first_tri = n_tri_;
      n_tri_ += static_cast<std::uint32_t>(ws_.apexes.size());
      if (want2_ && ws_.apexes.size() >= 2) reduce_tetrahedra(r, first_tri);
    }
    if (want2_) ws_.tri_start[f_.m] = n_tri_;
  }

 private:
  void prepare() {
    csr_offsets(f_.ra, f_.rb, f_.m, f_.n_vert, ws_.adj_start, ws_.count);
    fit(ws_.adj, 2 * f_.m);
    adj_ = ws_.adj.data();
    st_ = ws_.adj_start.data();
    fl_ = ws_.count.data();
    ws_.mark.assign(f_.n_vert, {0, 0});  // vertex -> (stamp r + 1, rank of its edge to a)
    if (want2_) ws_.amark.assign(f_.n_vert, {0, 0});  // vertex -> (stamp r + 1, index in apexes)
    negative_ = ws_.negative.data();
    ws_.pool.clear();
    ws_.len1.assign(f_.m, 0);
    fit(ws_.col1, f_.m);
    fit(ws_.death1, f_.m);
    if (want2_) {
      ws_.tri_start.resize(f_.m + 1);
      ws_.tri_apex.clear();
      ws_.tri_zero.clear();
      ws_.col2.clear();
      ws_.len2.clear();
      ws_.death2.clear();
    }
  }

  // Edge r joins the lists of its ends.
  void join(Rank r) {
    const std::uint32_t a = f_.ra[r], b = f_.rb[r];
    adj_[fl_[a]++] = {b, r};
    adj_[fl_[b]++] = {a, r};
  }

  // The common earlier neighbours c of r's ends a and b (a's marked, b's scanned) into
  // ws.apexes with the ranks of a-c and b-c.
  void find_apexes(Rank r) {
    const std::uint32_t a = f_.ra[r], b = f_.rb[r];
    const std::uint32_t stamp = r + 1;
    auto& mark = ws_.mark;
    auto& apexes = ws_.apexes;
    apexes.clear();
    for (const Nbr *p = adj_ + st_[a], *pe = adj_ + fl_[a]; p != pe; ++p) mark[p->v] = {stamp, p->r};
    for (const Nbr *q = adj_ + st_[b], *qe = adj_ + fl_[b]; q != qe; ++q)
      if (mark[q->v].stamp == stamp) apexes.push_back({q->v, mark[q->v].r, q->r});
  }

  // Triangle ids by apex (for tri_id()): insertion sort for the usual few.
  void sort_apexes() {
    auto& apexes = ws_.apexes;
    auto by_apex = [](const Workspace::Apex& x, const Workspace::Apex& y) { return x.c < y.c; };
    if (apexes.size() <= 16) {
      for (std::size_t i = 1; i < apexes.size(); ++i)
        for (std::size_t k = i; k > 0 && by_apex(apexes[k], apexes[k - 1]); --k) std::swap(apexes[k], apexes[k - 1]);
    } else {
      std::sort(apexes.begin(), apexes.end(), by_apex);
    }
  }

  // dim 1: the columns of r's triangles over the positive edges (r itself is positive).
  void reduce_triangles(Rank r) {
    auto& work = ws_.work;
    for (const auto& t : ws_.apexes) {
      work.clear();
      const bool pa = !negative_[t.ra], pb = !negative_[t.rb];
      if (pa && pb) {
        work.push_back(std::min(t.ra, t.rb));
        work.push_back(std::max(t.ra, t.rb));
      } else if (pa) {
        work.push_back(t.ra);
      } else if (pb) {
        work.push_back(t.rb);
      }
      work.push_back(r);
      const Rank low = reduce_column(ws_, ws_.col1, ws_.len1);
      if (low != kNone) ws_.death1[low] = r;
      if (want2_) {
        ws_.tri_apex.push_back(t.c);
        ws_.tri_zero.push_back(low == kNone);
        ws_.col2.push_back(0);
        ws_.len2.push_back(0);
        ws_.death2.push_back(kNone);
      }
    }
  }

  // triangle id of (last edge, apex), for a triangle known to exist
  std::uint32_t tri_id(Rank last, std::uint32_t apex) const {
    const auto first = ws_.tri_apex.begin() + ws_.tri_start[last];
    const auto lastp = ws_.tri_apex.begin() + ws_.tri_start[last + 1];
    return static_cast<std::uint32_t>(std::lower_bound(first, lastp, apex) - ws_.tri_apex.begin());
  }

  // dim 2: tetrahedra {a, b, zi, zj} with the edge zi-zj earlier than r, their columns
  // over the positive triangles (those that reduced to zero).
  void reduce_tetrahedra(Rank r, std::uint32_t first_tri) {
    const std::uint32_t a = f_.ra[r], b = f_.rb[r];
    const std::uint32_t stamp = r + 1;
    const auto& apexes = ws_.apexes;
    auto& amark = ws_.amark;
    auto& work = ws_.work;
    for (std::size_t i = 0; i < apexes.size(); ++i) amark[apexes[i].c] = {stamp, static_cast<std::uint32_t>(i)};
    for (std::size_t i = 0; i < apexes.size(); ++i) {
      const std::uint32_t zi = apexes[i].c;
      for (const Nbr *p = adj_ + st_[zi], *pe = adj_ + fl_[zi]; p != pe; ++p) {
        const Workspace::Mark mk = amark[p->v];
        if (mk.stamp != stamp || mk.r <= i) continue;
        const std::size_t j = mk.r;
        const std::uint32_t zj = p->v;
        const Rank rz = p->r;
        // faces {a, zi, zj} and {b, zi, zj}: last edge and apex
        auto face = [&](Rank ri, Rank rj, std::uint32_t x) {
          if (ri > rj && ri > rz) return tri_id(ri, zj);  // edge x-zi is last
          if (rj > rz) return tri_id(rj, zi);              // edge x-zj is last
          return tri_id(rz, x);                            // edge zi-zj is last
        };
        const std::uint32_t f3 = face(apexes[i].ra, apexes[j].ra, a);
        const std::uint32_t f4 = face(apexes[i].rb, apexes[j].rb, b);
        const std::uint32_t f1 = first_tri + static_cast<std::uint32_t>(i);
        const std::uint32_t f2 = first_tri + static_cast<std::uint32_t>(j);
        work.clear();
        for (std::uint32_t t : {std::min(f3, f4), std::max(f3, f4), f1, f2})
          if (ws_.tri_zero[t]) work.push_back(t);
        const Rank low = reduce_column(ws_, ws_.col2, ws_.len2);
        if (low != kNone) ws_.death2[low] = r;
      }
    }
  }

  Workspace& ws_;
  const Filtration& f_;
  const bool want2_;
  Nbr* adj_ = nullptr;
  const std::uint32_t* st_ = nullptr;
  std::uint32_t* fl_ = nullptr;
  const std::uint8_t* negative_ = nullptr;
  std::uint32_t n_tri_ = 0;
};

// Step 3' (dense graphs without dim 2): dim 1 by cohomology, same len1/death1 as the
// boundary pass gives.
void dim1_dense(Workspace& ws, const Filtration& f) {
  ws.len1.assign(f.m, 0);
  fit(ws.death1, f.m);
  dim1_by_cohomology(ws, f.n_vert, f.m, f.ra, f.rb, ws.negative.data());
}

// Step 4. Positive edges: unpaired ones are essential loops (if above the floor), paired
// ones give a point unless it has zero length. Same for both dim-1 passes.
void collect_dim1(Workspace& ws, const Filtration& f) {
  const std::uint8_t* negative = ws.negative.data();
  for (Rank r = 0; r < f.m; ++r) {
    if (negative[r]) continue;
    if (ws.len1[r] == 0) {
      if (f.w[r] > f.floor) ws.raw.push_back({r, kEssential});
    } else if (f.w[r] > f.w[ws.death1[r]]) {
      ws.raw.push_back({r, ws.death1[r]});
    }
  }
}

// The same for the triangles that reduced to zero, edge by edge (the triangles of one
// edge are sorted by death there).
void collect_dim2(Workspace& ws, const Filtration& f) {
  auto& raw = ws.raw;
  for (Rank r = 0; r < f.m; ++r) {
    const std::size_t from = raw.size();
    for (std::uint32_t t = ws.tri_start[r]; t < ws.tri_start[r + 1]; ++t) {
      if (!ws.tri_zero[t]) continue;
      if (ws.len2[t] == 0) {
        if (f.w[r] > f.floor) raw.push_back({r, kEssential});
      } else if (f.w[r] > f.w[ws.death2[t]]) {
        raw.push_back({r, ws.death2[t]});
      }
    }
    std::sort(raw.begin() + static_cast<std::ptrdiff_t>(from), raw.end());
  }
}

// Step 5. The diagram in canonical order (Diagram::canonicalize's, without its sort):
// raw is ordered by (dim, birth rank, death rank with essential last), which is the
// canonical order except among points of equal weight but different ranks, put in order
// run by run (runs of equal birth value). dim_end[d]: the end of dim d in raw.
void emit_points(Diagram& dg, const Workspace& ws, const Filtration& f, const std::array<std::size_t, 3>& dim_end) {
  const auto& raw = ws.raw;
  auto& pts = dg.points;
  pts.reserve(raw.size());
  // Fault the returned diagram's fresh storage (40 bytes a point) in at once.
  common::populate_pages(pts.data(), pts.capacity() * sizeof(PersistencePoint), kMapBytes);
  for (std::size_t k = 0, d = 0; k < raw.size(); ++k) {
    while (k >= dim_end[d]) ++d;
    const auto [br, dr] = raw[k];
    const bool ess = dr == kEssential;
    pts.push_back({f.w[br], ess ? f.floor : f.w[dr], static_cast<std::int64_t>(f.index[br]),
                   ess ? std::int64_t{-1} : static_cast<std::int64_t>(f.index[dr]), static_cast<std::int32_t>(d), ess});
  }
  for (std::size_t k = 0; k < pts.size();) {
    std::size_t e = k + 1;
    while (e < pts.size() && pts[e].dim == pts[k].dim && pts[e].birth == pts[k].birth) ++e;
    if (e - k > 1 && !std::is_sorted(pts.begin() + static_cast<std::ptrdiff_t>(k),
                                     pts.begin() + static_cast<std::ptrdiff_t>(e), canonical_less))
      std::sort(pts.begin() + static_cast<std::ptrdiff_t>(k), pts.begin() + static_cast<std::ptrdiff_t>(e),
                canonical_less);
    k = e;
  }
}

// A very large graph does not leave its buffers behind in the thread.
struct ReleaseIfLarge {
  Workspace& ws;
  std::size_t m;
  ~ReleaseIfLarge() {
    if (m > (std::size_t{1} << 21)) ws = Workspace{};
  }
};

}  // namespace

// The outline (the steps above; the file header says why each is done so).
static Diagram flag_persistence_unreported(const WeightedGraph& g, const FlagOptions& opt) {
  const std::size_t m_all = g.edges.size();
  if (m_all >= kNone) throw std::length_error("flag persistence: too many edges");
  const std::int64_t max_id = validate_edges(g);
  Workspace& ws = workspace();
  const ReleaseIfLarge release{ws, m_all};
  const std::size_t n_vert = number_vertices(g, max_id, ws);
  check_duplicates(g, n_vert, ws);
  check_options(opt);
  Diagram dg;
  dg.cell_kind = CellKind::graph_edge;
  dg.floor = opt.floor;
  if (opt.dims.empty()) return dg;

  const Filtration f = filtration_order(g, ws, n_vert, opt.floor);
  dim0_by_union_find(ws, f, opt.dims.has(0));
  ws.raw.clear();
  std::array<std::size_t, 3> dim_end{};
  if (opt.dims.has(0)) collect_dim0(ws, f);
  dim_end[0] = ws.raw.size();
  if (cohomology_chosen(ws, opt, m_all, n_vert)) dim1_dense(ws, f);
  else if (opt.dims.has(1) || opt.dims.has(2)) BoundaryPass(ws, f, opt.dims.has(2)).run();
  if (opt.dims.has(1)) collect_dim1(ws, f);
  dim_end[1] = ws.raw.size();
  if (opt.dims.has(2)) collect_dim2(ws, f);
  dim_end[2] = ws.raw.size();
  emit_points(dg, ws, f, dim_end);
  return dg;
}

// An out-of-memory failure said as one line: what was being built (the number of
// triangles and tetrahedra is not known before they are enumerated: no estimate).
Diagram flag_persistence(const WeightedGraph& g, const FlagOptions& opt) {
  try {
    return flag_persistence_unreported(g, opt);
  } catch (const std::bad_alloc& e) {
    std::string dims;
    for (int d = 0; d < 32; ++d)
      if (opt.dims.has(d)) dims += (dims.empty() ? "" : ",") + std::to_string(d);
    common::rethrow_out_of_memory(
        e, "the flag complex of " + std::to_string(g.edges.size()) + " edges (dims " + dims + ")", 0);
  }
}

}  // namespace forcescape::topology
