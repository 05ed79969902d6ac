// 3D grids, voxels as top cells (the T-construction): dims 0, 1 and 2 in three sweeps
// over the voxels, with nothing per cell of the cubical complex but a few bits.
//
// Cells are named by padded voxel indices (the layout of cubical_internal.hpp, strides
// s = {1, W, WH}): vertex (i,j,k) is the voxel key P = pad(i,j,k) (i up to nx: a pad
// voxel), the edge from vertex P along axis a is id 3P+a, the square normal to axis c on
// the low side of voxel Q (between Q - s_c and Q) is id 3Q+c. A cell enters with its
// earliest voxel (smallest rank); the filtration orders cells by (entry rank, dimension,
// id), so every sweep sees the cells of a voxel in the same order.
//   1. the sort: counting sort of 8/16-bit values; LSD radix sort of order-preserving keys
//      for float/double, recomputing the keys from the input, with the rank array as the
//      scratch buffer (order + rank is all the memory a sort of N voxels takes).
//   2. forward sweep, Kruskal over vertices and edges: the union-find roots carry their
//      birth rank (the top bit tags a root), so the merges are the dim-0 pairs (elder
//      rule) and the merging edges are marked negative (cleared from dim 1).
//   3. backward sweep (a): union-find over voxels plus the exterior with the squares
//      entering at each voxel, latest first (Alexander duality): merges are the dim-2
//      pairs and the merging squares are marked positive (compressed out of dim 1).
//   4. backward sweep (b): persistent cohomology of the edges entering at each voxel,
//      latest first, non-negative only (the forward sweep's bits, read back in reverse),
//      over the non-positive squares. The pivot of a column is its earliest square. An
//      edge whose earlier square in the voxel's cube is non-positive and has no later
//      face entering with the voxel is an apparent pair of zero length: bit operations on
//      the cube (94% of the edges of a smooth field). Every square gets a 2-bit state as
//      it is decided (free, positive, pivot of an apparent pair, pivot of a record), so
//      the owner of a pivot is the latest face of an apparent pivot, a record in a small
//      hash table (probed only for record pivots), or none; reduced columns are kept in a
//      pool of fixed blocks, their entries 32-bit keys (entry rank * 8 + the square's
//      code among the voxel's six, decoded through the order array; 64-bit from 2^29
//      voxels).
// (a) and (b) were one sweep until 2026-12-18: apart, (a)'s union-find array is freed
// before (b) builds its pool (peak at 256^3: 373 -> 287 MiB smooth, 422 -> 335 MiB
// noisy, for 0-19% more time: docs/benchmarks-3d.md, "Memory").
// The sweeps prefetch the neighbourhood of the voxel a few ranks ahead: the filtration
// order is scattered in space and the sweeps are bound by memory latency; every
// per-voxel array is on transparent huge pages (13-27% of the 256^3 time was page walks).
// Memory, at most: order + rank + one union-find array (12 bytes per padded voxel) + 6
// bits per padded voxel of square states (from (a) on) + 3 bits per voxel of the forward
// sweep's bit run (returned as (b) reads it); in (b), without the union-find, the pool
// (4 bytes an entry, 8 a record's header) and table (4 bytes a slot) of the pairs that
// are not apparent.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "cubical_internal.hpp"
#include "desc_key.hpp"
#include "huge_pages.hpp"
#include "forcescape/common/cancel.hpp"
#include "forcescape/common/radix_sort.hpp"
#include "forcescape/common/union_find.hpp"

namespace forcescape::topology::detail {
namespace {

constexpr std::uint32_t kRoot = 0x80000000u;   // tags a root (low bits: its rank)
constexpr std::uint32_t kFresh = 0xFFFFFFFFu;  // forward sweep: vertex not entered yet
constexpr std::uint32_t kExterior = 0;         // backward sweep: padded cell 0 is a sentinel
constexpr std::uint32_t kPollMask = 4095;      // poll the cancel flag every 4096 voxels
constexpr std::uint32_t kAhead = 6;            // voxels prefetched ahead in the sweeps

class Bits {
 public:
  explicit Bits(std::size_t n) {
    reserve_huge(w_, (n + 63) / 64);
    w_.assign((n + 63) / 64, 0);
  }
  void set(std::uint64_t i) { w_[i >> 6] |= std::uint64_t(1) << (i & 63); }
  void set2(std::uint64_t i, unsigned v) { w_[i >> 6] |= std::uint64_t(v) << (i & 63); }  // i even
  unsigned get2(std::uint64_t i) const { return static_cast<unsigned>(w_[i >> 6] >> (i & 63)) & 3; }
  bool test(std::uint64_t i) const { return (w_[i >> 6] >> (i & 63)) & 1; }
  void prefetch(std::int64_t i) const {
    if (i >= 0 && static_cast<std::size_t>(i >> 6) < w_.size()) __builtin_prefetch(w_.data() + (i >> 6));
  }

 private:
  std::vector<std::uint64_t> w_;
};

// One bit per edge in the order the forward sweep meets them (negative or not), read
// back in reverse by the backward sweep: sequential where the bitset is random access.
// In blocks of 32 KB mapped each on its own, so that the backward sweep returns a block
// as soon as it has read it (the pool grows meanwhile; 190 blocks at 256^3).
class BitRun {
 public:
  BitRun() = default;
  BitRun(const BitRun&) = delete;
  BitRun& operator=(const BitRun&) = delete;
  ~BitRun() {
    while (!blocks_.empty()) drop_block();
  }
  void push(bool b) {
    if ((n_ & (kBits - 1)) == 0) {
      blocks_.reserve(blocks_.size() + 1);  // before the block: nothing to leak if it throws
      void* w = common::map_pages(kBytes, false);  // zero pages
      const bool mapped = w != nullptr;
      if (!mapped && (w = std::calloc(kBytes, 1)) == nullptr) throw std::bad_alloc();
      blocks_.push_back({static_cast<std::uint64_t*>(w), mapped});
    }
    std::uint64_t& w = blocks_.back().w[(n_ & (kBits - 1)) >> 6];
    w |= std::uint64_t(b) << (n_ & 63);
    ++n_;
  }
  bool pop() {
    --n_;
    const bool b = (blocks_.back().w[(n_ & (kBits - 1)) >> 6] >> (n_ & 63)) & 1;
    if ((n_ & (kBits - 1)) == 0) drop_block();
    return b;
  }

 private:
  static constexpr std::size_t kBytes = std::size_t(32) << 10, kBits = 8 * kBytes;
  void drop_block() noexcept {
    if (blocks_.back().mapped) common::unmap_pages(blocks_.back().w, kBytes);
    else std::free(blocks_.back().w);
    blocks_.pop_back();
  }
  struct Block {
    std::uint64_t* w;
    bool mapped;  // from map_pages, else from calloc
  };
  std::vector<Block> blocks_;
  std::size_t n_ = 0;
};

// The columns of the pairs that are not apparent, each as its pivot square, its length
// and its keys, or (length kCoboundary: the edge's coboundary as it is, an emergent pair)
// its pivot square, kCoboundary and its edge, in blocks of 2^20 words that never move (a
// growing vector would hold twice its size while it copies). A reference is
// block << 20 | offset.
template <class Key>
class ColumnPool {
 public:
  static constexpr Key kCoboundary = ~Key(0);
  std::uint32_t add(std::uint32_t pivot, std::uint32_t edge, const std::vector<Key>* col) {
    const std::size_t len = col ? col->size() : 1, need = len + 2;
    if (blocks_.empty() || used_ + need > kBlock) {
      if (blocks_.size() >= (std::size_t(1) << 12))
        throw std::length_error("dim-1 reduction: more stored columns than 2^32 words");
      fill_.reserve(blocks_.size() + 1);
      blocks_.emplace_back(std::max(need, kBlock));
      fill_.push_back(0);
      used_ = 0;
    }
    Key* w = blocks_.back().data() + used_;
    w[0] = pivot;
    w[1] = col ? static_cast<Key>(len) : kCoboundary;
    if (col) std::copy(col->begin(), col->end(), w + 2);
    else w[2] = edge;
    const auto ref = static_cast<std::uint32_t>(((blocks_.size() - 1) << 20) | used_);
    used_ += need;
    fill_.back() = used_;
    if (used_ > kBlock) used_ = kBlock;  // an outsized column has a block of its own
    words_ += need;
    return ref;
  }
  // f(ref, pivot) for every record, in the order they were added: a sequential read.
  template <class F>
  void for_each_record(F&& f) const {
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
      const Key* w = blocks_[b].data();
      for (std::size_t i = 0; i < fill_[b];) {
        f(static_cast<std::uint32_t>((b << 20) | i), static_cast<std::uint32_t>(w[i]));
        i += 2 + (w[i + 1] == kCoboundary ? 1 : static_cast<std::size_t>(w[i + 1]));
      }
    }
  }
  const Key* at(std::uint32_t ref) const { return blocks_[ref >> 20].data() + (ref & (kBlock - 1)); }
  std::uint32_t pivot(std::uint32_t ref) const { return static_cast<std::uint32_t>(at(ref)[0]); }
  std::size_t words() const { return words_; }

 private:
  static constexpr std::size_t kBlock = std::size_t(1) << 20;
  std::vector<std::vector<Key>> blocks_;
  std::vector<std::size_t> fill_;  // words used in each block
  std::size_t used_ = 0, words_ = 0;
};

// Pivot square id -> the pool record of the column with that pivot, open addressing
// over 4-byte slots holding the record alone: its key, the pivot, is the record's first
// word (a probe that passes another key reads that record: rare, as only squares whose
// state says "record" are looked up, 3% of the owner look-ups). Every record of the pool
// is in the table, so a larger table is filled from the pool, read in sequence (from
// the old slots, each key would cost a scattered read of its record: 1 s at 256^3).
template <class Key>
class PivotTable {
 public:
  explicit PivotTable(const ColumnPool<Key>& pool) : pool_(pool), slots_(1024, kEmpty) {}
  bool find(std::uint32_t key, std::uint32_t& value) const {
    for (std::size_t i = slot(key);; i = (i + 1) & (slots_.size() - 1)) {
      const std::uint32_t s = slots_[i];
      if (s == kEmpty) return false;
      if (pool_.pivot(s) == key) {
        value = s;
        return true;
      }
    }
  }
  // The pool's newest record, ref, with pivot key.
  void insert(std::uint32_t key, std::uint32_t ref) {
    ++used_;
    if (10 * used_ > 7 * slots_.size()) grow();  // load <= 0.7; the new record included
    else place(key, ref);
  }

 private:
  static constexpr std::uint32_t kEmpty = ~std::uint32_t(0);  // no record starts at the last word
  std::size_t slot(std::uint32_t key) const {
    return static_cast<std::size_t>((std::uint64_t(key) * 0x9E3779B97F4A7C15ull) >> 32) & (slots_.size() - 1);
  }
  void place(std::uint32_t key, std::uint32_t ref) {
    std::size_t i = slot(key);
    while (slots_[i] != kEmpty) i = (i + 1) & (slots_.size() - 1);
    slots_[i] = ref;
  }
  void grow() {
    const std::size_t size = slots_.size() * 2;
    std::vector<std::uint32_t>().swap(slots_);  // the old slots are not read
    reserve_huge(slots_, size);                 // a scattered write per insert: no page walks
    slots_.assign(size, kEmpty);
    pool_.for_each_record([this](std::uint32_t ref, std::uint32_t key) { place(key, ref); });
  }
  const ColumnPool<Key>& pool_;
  std::vector<std::uint32_t> slots_;
  std::size_t used_ = 0;
};

// ---- the sort ------------------------------------------------------------------------


// order[i] = padded index of the i-th voxel (value descending, index ascending);
// rank[padded] = i, kSentinel on the pad.
template <class T>
void sort_voxels(const T* data, const PaddedLayout& L, std::vector<std::uint32_t>& order,
                 std::vector<std::uint32_t>& rank) {
  const std::size_t n = static_cast<std::size_t>(L.nx * L.ny * L.nz);
  reserve_huge(order, n);
  reserve_huge(rank, static_cast<std::size_t>(L.size));
  order.resize(n);
  rank.assign(static_cast<std::size_t>(L.size), 0);
  if constexpr (std::is_integral_v<T>) {
    constexpr std::size_t K = std::size_t(1) << (8 * sizeof(T));
    std::vector<std::uint32_t> start(K + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++start[K - 1 - data[i]];
    std::uint32_t acc = 0;
    for (std::size_t k = 0; k < K; ++k) {
      const std::uint32_t c = start[k];
      start[k] = acc;
      acc += c;
    }
    std::size_t u = 0;
    for (std::int64_t z = 0; z < L.nz; ++z) {
      common::poll_cancel();
      for (std::int64_t y = 0; y < L.ny; ++y) {
        const auto base = static_cast<std::uint32_t>(L.pad(0, y, z));
        for (std::int64_t x = 0; x < L.nx; ++x, ++u)
          order[start[K - 1 - data[u]]++] = base + static_cast<std::uint32_t>(x);
      }
    }
  } else {
    // LSD radix sort of unpadded indices by 16-bit digits of the keys; stable, so equal
    // values keep ascending index order. Scratch: the rank array.
    std::uint32_t* src = order.data();
    std::uint32_t* dst = rank.data();
    for (std::size_t i = 0; i < n; ++i) src[i] = static_cast<std::uint32_t>(i);
    std::vector<std::uint32_t> hist;
    common::poll_cancel();
    common::lsd_radix_sort<16, sizeof(T) / 2>(
        n, hist, [&](std::size_t i, int d) { return static_cast<std::size_t>((desc_key(data[src[i]]) >> (16 * d)) & 0xFFFF); },
        [&](std::size_t i, std::size_t j) {
          if (i + 16 < n) __builtin_prefetch(data + src[i + 16]);
          dst[j] = src[i];
        },
        [&] {
          std::swap(src, dst);
          common::poll_cancel();
        });
    if (src != order.data()) std::memcpy(order.data(), src, n * sizeof(std::uint32_t));
    const std::size_t nx = static_cast<std::size_t>(L.nx), nxy = nx * static_cast<std::size_t>(L.ny);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t u = order[i];
      order[i] = static_cast<std::uint32_t>(L.pad(static_cast<std::int64_t>(u % nx),
                                                   static_cast<std::int64_t>((u / nx) % static_cast<std::size_t>(L.ny)),
                                                   static_cast<std::int64_t>(u / nxy)));
    }
  }
  std::fill(rank.begin(), rank.end(), kSentinel);
  for (std::size_t i = 0; i < n; ++i) rank[order[i]] = static_cast<std::uint32_t>(i);
}

// ---- the two sweeps ------------------------------------------------------------------

// Key: a square's position in the filtration, entry rank * 8 + code, code = its rank
// among the (up to 6) squares entering with that voxel in id order (-x, -y, -z, +x, +y,
// +z: codes 0-5), so keys order squares as (entry rank, id) does. 32-bit below 2^29
// voxels, else 64-bit.
template <class T, class Key>
class TopEngine {
 public:
  TopEngine(const T* data, const PaddedLayout& L, double floor) : data_(data), L_(L), floor_(floor) {
    s_[0] = 1;
    s_[1] = static_cast<std::uint32_t>(L.W);
    s_[2] = static_cast<std::uint32_t>(L.WH);
    make_tables();
  }

  void run(bool want0, bool want1, bool want2, std::vector<PersistencePoint>& p0,
           std::vector<PersistencePoint>& p1, std::vector<PersistencePoint>& p2) {
    sort_voxels(data_, L_, order_, rank_);
    rk_ = rank_.data();
    n_ = static_cast<std::uint32_t>(order_.size());
    reserve_huge(parent_, static_cast<std::size_t>(L_.size));
    parent_.assign(static_cast<std::size_t>(L_.size), kFresh);
    if (want0 || want1) forward(want0, want1, p0);
    if (want1) squares_ = Bits(6 * static_cast<std::size_t>(L_.size));  // 2 bits a square
    if (want1 || want2) backward_dim2(want1, want2, p2);
    std::vector<std::uint32_t>().swap(parent_);  // (b) needs no union-find
    if (want1) backward_dim1(p1);
  }

 private:
  double value(std::uint32_t p) const { return static_cast<double>(data_[L_.unpad(p)]) + 0.0; }

  // A pair (birth rank, death rank) of dimension dim, truncated at the floor.
  void emit(std::uint32_t rb, std::uint32_t rd, int dim, std::vector<PersistencePoint>& out) const {
    if (rb == rd) return;
    const std::uint32_t pb = order_[rb], pd = order_[rd];
    const double b = value(pb), d = value(pd);
    if (!(b > d) || b < floor_) return;
    if (d >= floor_)
      out.push_back({b, d, L_.unpad(pb), L_.unpad(pd), dim, false});
    else if (b > floor_)
      out.push_back({b, floor_, L_.unpad(pb), -1, dim, true});
  }

  // Bit o of the mask: neighbour o (offsets in {-1,0,1}^3, o = 13 the voxel) entered
  // before rank r. Only the 18 face and edge neighbours: no edge or square touches more.
  std::uint32_t earlier_mask(std::uint32_t p, std::uint32_t r) const {
    std::uint32_t m = 0;
    for (int k = 0; k < 18; ++k)
      if (rk_[p + nb18_[k].off] < r) m |= nb18_[k].bit;
    return m;
  }

  // Prefetch the rows (dy, dz in {-1, 0, 1}) of arr around voxel p: the sweeps visit the
  // voxels in filtration order, scattered in space, so every visit misses the cache.
  template <class U>
  void prefetch_block(const U* arr, std::uint32_t p, int dlo, int dhi) const {
    for (int dz = dlo; dz <= dhi; ++dz)
      for (int dy = dlo; dy <= dhi; ++dy) {
        const std::int64_t c = static_cast<std::int64_t>(p) + dy * static_cast<std::int64_t>(s_[1]) +
                               dz * static_cast<std::int64_t>(s_[2]);
        __builtin_prefetch(arr + c - 1);
        __builtin_prefetch(arr + c + 1);
      }
  }
  void prefetch_squares(const Bits& b, std::uint32_t p, int dlo, int dhi) const {
    for (int dz = dlo; dz <= dhi; ++dz)
      for (int dy = dlo; dy <= dhi; ++dy)
        b.prefetch(6 * (static_cast<std::int64_t>(p) + dy * static_cast<std::int64_t>(s_[1]) +
                        dz * static_cast<std::int64_t>(s_[2])));
  }

  // forward: Kruskal with births on the roots.
  std::uint32_t find_fwd(std::uint32_t x, std::uint32_t r) {
    std::uint32_t* par = parent_.data();
    const std::uint32_t px = par[x];
    if (px == kFresh) {
      par[x] = kRoot | r;  // a vertex first met enters with this voxel
      return x;
    }
    // A root's link holds kRoot | its birth rank.
    return common::find_root_marked(
        x, [par](std::uint32_t y) -> std::uint32_t& { return par[y]; },
        [](std::uint32_t link) { return (link & kRoot) != 0; });
  }

  void forward(bool want0, bool want1, std::vector<PersistencePoint>& p0) {
    std::uint32_t* par = parent_.data();
    for (std::uint32_t r = 0; r < n_; ++r) {
      if ((r & kPollMask) == 0) common::poll_cancel();
      if (r + kAhead < n_) {
        const std::uint32_t f = order_[r + kAhead];
        prefetch_block(rk_, f, -1, 1);
        prefetch_block(par, f, 0, 1);
      }
      const std::uint32_t p = order_[r];
      const std::uint32_t mask = earlier_mask(p, r);
      for (const Cell& e : edges_) {
        if (mask & e.touches) continue;
        const std::uint32_t P = p + e.key;
        const std::uint32_t a = find_fwd(P, r), b = find_fwd(P + s_[e.axis], r);
        if (want1) negative_run_.push(a != b);
        if (a == b) continue;
        const std::uint32_t ba = par[a] & ~kRoot, bb = par[b] & ~kRoot;
        const std::uint32_t young = ba > bb ? a : b, old = young == a ? b : a;
        const std::uint32_t by = std::max(ba, bb);
        par[young] = old;
        if (want0) emit(by, r, 0, p0);
      }
    }
    if (want0 && n_ > 0) {  // the box is connected: one class never dies
      const double b = value(order_[0]);
      if (b > floor_) p0.push_back({b, floor_, L_.unpad(order_[0]), -1, 0, true});
    }
  }

  std::uint32_t find_bwd(std::uint32_t x) {
    std::uint32_t* par = parent_.data();
    return common::find_root_marked(
        x, [par](std::uint32_t y) -> std::uint32_t& { return par[y]; },
        [](std::uint32_t link) { return (link & kRoot) != 0; });
  }

  std::uint32_t edge_entry(std::uint32_t P, unsigned a) const {
    const std::uint32_t sb = s_[a == 0 ? 1 : 0], sc = s_[a == 2 ? 1 : 2];
    return std::min(std::min(rk_[P], rk_[P - sb]), std::min(rk_[P - sc], rk_[P - sb - sc]));
  }
  std::uint32_t square_entry(std::uint32_t Q, unsigned c) const { return std::min(rk_[Q], rk_[Q - s_[c]]); }
  static std::uint64_t key(std::uint32_t entry, std::uint64_t id) { return (std::uint64_t(entry) << 32) | id; }
  static constexpr Key kNone = ~Key(0);
  // Two bits per square, its state once decided: free, positive (a dim-2 pair), the
  // pivot of an apparent pair, the pivot of a pool record (exclusive).
  enum : unsigned { kFree = 0, kPositive = 1, kApparent = 2, kRecord = 3 };
  unsigned state(std::uint32_t S) const { return squares_.get2(2 * std::uint64_t(S)); }
  bool positive(std::uint32_t S) const { return state(S) == kPositive; }
  void set_state(std::uint32_t S, unsigned v) { squares_.set2(2 * std::uint64_t(S), v); }
  void set_apparent(std::uint32_t S) { set_state(S, kApparent); }
  // The key of the square normal to c on the low side of Q, or kNone if it is no cell.
  Key square_key(std::uint32_t Q, unsigned c) const {
    const std::uint32_t hi = rk_[Q], lo = rk_[Q - s_[c]];
    if (hi < lo) return static_cast<Key>(Key(hi) * 8 + c);  // enters with Q: its -c square
    if (lo == kSentinel) return kNone;                       // both voxels are pad
    return static_cast<Key>(Key(lo) * 8 + 3 + c);            // enters with Q - s_c: its +c square
  }
  std::uint32_t square_of(Key k) const {
    const std::uint32_t p = order_[static_cast<std::size_t>(k >> 3)];
    const unsigned code = static_cast<unsigned>(k & 7);
    return code < 3 ? 3 * p + code : 3 * (p + s_[code - 3]) + (code - 3);
  }
  static std::uint32_t entry_of(Key k) { return static_cast<std::uint32_t>(k >> 3); }

  // f(key) for each non-positive square on edge E (the four squares of E: per other axis
  // b, the squares across c = 3 - a - b at voxels P and P - s_b); kNone where both voxels
  // are pad (not a cell).
  template <class F>
  void for_each_open_square(std::uint32_t E, F&& f) const {
    const std::uint32_t P = E / 3;
    const unsigned a = E % 3;
    for (unsigned b = 0; b < 3; ++b) {
      if (b == a) continue;
      const unsigned c = 3 - a - b;
      for (const std::uint32_t Q : {P, P - s_[b]}) {
        if (positive(3 * Q + c)) continue;
        f(square_key(Q, c));
      }
    }
  }
  // The coboundary of edge E over the non-positive squares, as keys, descending (the
  // pivot, the earliest square, at the back). Out of line, as the compiler kept it
  // before for_each_open_square: inlined into the sweep it cost ~3% on 128^3.
  [[gnu::noinline]] void coboundary(std::uint32_t E, std::vector<Key>& col) const {
    col.clear();
    for_each_open_square(E, [&col](Key k) {
      if (k != kNone) col.push_back(k);
    });
    std::sort(col.begin(), col.end(), std::greater<>());
  }
  // The earliest non-positive square on edge E (key), or kNone if none.
  Key pivot_of(std::uint32_t E) const {
    Key best = kNone;
    for_each_open_square(E, [&best](Key k) { best = std::min(best, k); });
    return best;
  }
  // The latest face (edge id) of square S.
  std::uint32_t latest_face(std::uint32_t S) const {
    const std::uint32_t Q = S / 3;
    const unsigned c = S % 3;
    const unsigned a = c == 0 ? 1 : 0, b = c == 2 ? 1 : 2;
    const std::uint32_t faces[4] = {3 * Q + a, 3 * (Q + s_[b]) + a, 3 * Q + b, 3 * (Q + s_[a]) + b};
    std::uint64_t best = 0;
    for (const std::uint32_t F : faces) best = std::max(best, key(edge_entry(F / 3, F % 3), F));
    return static_cast<std::uint32_t>(best);
  }
  // The column whose pivot is the square of key sk, if any: an apparent pair's edge
  // (its latest face; column = its coboundary) or a record of the pool.
  enum class Src { none, edge, record };
  Src owner(Key sk, std::uint32_t& v) const {
    const std::uint32_t S = square_of(sk);
    const unsigned st = state(S);
    if (st == kApparent) {
      v = latest_face(S);
      return Src::edge;
    }
    return st == kRecord && pivots_.find(S, v) ? Src::record : Src::none;
  }

  // The general case of an edge entering at rank r: its pivot is taken or it is not the
  // latest face of its pivot.
  void reduce(std::uint32_t E, std::uint32_t r, std::vector<PersistencePoint>& p1) {
    const Key first = pivot_of(E);
    if (first == kNone) {  // no square at all: an essential class
      const double b = value(order_[r]);
      if (b > floor_) p1.push_back({b, floor_, L_.unpad(order_[r]), -1, 1, true});
      return;
    }
    const std::uint32_t S0 = square_of(first);
    if (latest_face(S0) == E) {  // apparent: E is the square's latest face
      set_apparent(S0);
      emit(r, entry_of(first), 1, p1);
      return;
    }
    std::uint32_t v;
    Src src = owner(first, v);
    if (src == Src::none) {  // emergent: the pivot is free, the column stays as it is
      set_state(S0, kRecord);
      pivots_.insert(S0, pool_.add(S0, E, nullptr));
      emit(r, entry_of(first), 1, p1);
      return;
    }
    coboundary(E, col_);
    for (;;) {
      const Key *ob, *oe;
      const Key* rec = src == Src::record ? pool_.at(v) : nullptr;
      if (rec && rec[1] != ColumnPool<Key>::kCoboundary) {
        ob = rec + 2;
        oe = ob + rec[1];
      } else {
        coboundary(rec ? static_cast<std::uint32_t>(rec[2]) : v, other_);
        ob = other_.data();
        oe = ob + other_.size();
      }
      tmp_.clear();
      std::set_symmetric_difference(col_.begin(), col_.end(), ob, oe, std::back_inserter(tmp_), std::greater<>());
      col_.swap(tmp_);
      if (col_.empty()) break;
      src = owner(col_.back(), v);
      if (src == Src::none) break;
    }
    if (col_.empty()) {
      const double b = value(order_[r]);
      if (b > floor_) p1.push_back({b, floor_, L_.unpad(order_[r]), -1, 1, true});
      return;
    }
    const Key low = col_.back();
    const std::uint32_t S = square_of(low);
    set_state(S, kRecord);
    pivots_.insert(S, pool_.add(S, E, &col_));
    emit(r, entry_of(low), 1, p1);
  }

  // The backward sweep, (a): union-find over voxels plus the exterior with the squares
  // entering at each voxel, latest first (Alexander duality): the merges are the dim-2
  // pairs and the merging squares are marked positive (when mark: dim 1 needs them). A
  // sweep of its own, so that its union-find array is freed before (b) builds its pool.
  // A root's link holds kRoot | its rank (the exterior: n, older than every voxel), so
  // the elder rule reads no rank at the roots, which are scattered.
  void backward_dim2(bool mark, bool want2, std::vector<PersistencePoint>& p2) {
    std::uint32_t* par = parent_.data();
    par[kExterior] = kRoot | n_;
    for (std::uint32_t r = n_; r-- > 0;) {
      if ((r & kPollMask) == 0) common::poll_cancel();
      if (r >= kAhead) prefetch_faces(order_[r - kAhead], mark);
      const std::uint32_t p = order_[r];
      par[p] = kRoot | r;
      std::uint32_t root = p, root_rank = r;
      // The squares entering with p, latest (largest id) first: +z, +y, +x, -z, -y, -x.
      for (unsigned k = 0; k < 6; ++k) {
        const Face& f = faces_[k];
        const std::uint32_t q = p + f.off;
        const std::uint32_t rq = rk_[q];
        if (rq < r) continue;  // q enters later in this sweep: the square enters with q
        const std::uint32_t R = rq == kSentinel ? kExterior : find_bwd(q);
        if (R == root) continue;
        if (mark) set_state(3 * (p + f.key) + f.axis, kPositive);
        // Elder rule in the complement: the exterior is oldest, then the later voxel.
        const std::uint32_t R_rank = par[R] & ~kRoot;
        const bool r_older = R_rank > root_rank;
        const std::uint32_t young = r_older ? root : R, old = r_older ? R : root;
        root_rank = std::max(root_rank, R_rank);
        if (want2 && young != p) {  // p itself is the youngest: its own merge is zero-length
          const double b = value(p), d = value(young);
          if (b > d && b >= floor_) {
            if (d >= floor_)
              p2.push_back({b, d, L_.unpad(p), L_.unpad(young), 2, false});
            else if (b > floor_)
              p2.push_back({b, floor_, L_.unpad(p), -1, 2, true});
          }
        }
        par[young] = old;
        root = old;
      }
    }
  }
  // Prefetch what (a) reads around voxel f: the ranks and links of f and its 6 face
  // neighbours and the states of the 6 squares of its cube.
  void prefetch_faces(std::uint32_t f, bool mark) const {
    const std::uint32_t* par = parent_.data();
    for (const std::uint32_t d : {0u, s_[1], s_[2]}) {  // the +-1 neighbours share f's lines
      __builtin_prefetch(rk_ + f + d);
      __builtin_prefetch(rk_ + f - d);
      __builtin_prefetch(par + f + d);
      __builtin_prefetch(par + f - d);
    }
    if (mark)
      for (const std::uint32_t d : {0u, s_[1], s_[2]})
        squares_.prefetch(6 * (static_cast<std::int64_t>(f) + d));
  }

  // The backward sweep, (b): persistent cohomology of the edges entering at each voxel,
  // latest first, non-negative only (the forward sweep's bits, read back in reverse),
  // over the non-positive squares ((a)'s states).
  void backward_dim1(std::vector<PersistencePoint>& p1) {
    for (std::uint32_t r = n_; r-- > 0;) {
      if ((r & kPollMask) == 0) common::poll_cancel();
      if (r >= kAhead) {
        const std::uint32_t f = order_[r - kAhead];
        prefetch_block(rk_, f, -1, 1);
        prefetch_squares(squares_, f, -1, 1);
      }
      const std::uint32_t p = order_[r];
      // An edge entering here has its two squares of this cube entering here too: the
      // earlier (smaller id, larger k) non-positive one is its pivot, and the pair is
      // apparent (zero-length, nothing to store) when the edge is that square's latest
      // face, i.e. no edge of the square entering here has a larger id. Bit operations on
      // the cube alone; the rest take the general path.
      unsigned pos6 = 0;  // bit k: square faces_[k] is positive (read only where it enters here)
      for (unsigned k = 0; k < 6; ++k)
        if (positive(3 * (p + faces_[k].key) + faces_[k].axis)) pos6 |= 1u << k;
      const std::uint32_t mask = earlier_mask(p, r);
      unsigned here = 0;  // bit i: edges_[i] enters with p
      for (unsigned i = 0; i < 12; ++i)
        if (!(mask & edges_[i].touches)) here |= 1u << i;
      for (unsigned i = 12; i-- > 0;) {
        if (!(here >> i & 1)) continue;
        if (negative_run_.pop()) continue;  // the forward sweep's bits, in reverse
        const Cell& e = edges_[i];
        const unsigned k = (pos6 >> e.face[1] & 1) == 0 ? e.face[1] : (pos6 >> e.face[0] & 1) == 0 ? e.face[0] : 6u;
        if (k < 6) {
          const unsigned later = here & face_edges_[k] & ~((2u << i) - 1);  // edges of the square above i
          if (later == 0) {  // apparent pair (r, r)
            set_apparent(3 * (p + faces_[k].key) + faces_[k].axis);
            continue;
          }
        }
        reduce(3 * (p + e.key) + e.axis, r, p1);
      }
    }
  }

  struct Cell {
    std::uint32_t key;      // vertex key offset from the voxel
    std::uint32_t axis;
    std::uint32_t touches;  // neighbour bits
    unsigned face[2];       // the two squares of the cube (faces_ indices) holding the edge, face[0] < face[1]
    int d[3];               // the start vertex, relative to the voxel
  };
  struct Face {
    std::uint32_t off;  // the voxel across the square
    std::uint32_t key;  // square key offset (0 or the stride)
    std::uint32_t axis;
  };
  struct Neighbour {
    std::uint32_t off;
    std::uint32_t bit;
  };

  void make_tables() {
    auto nb_off = [&](int ox, int oy, int oz) {
      return static_cast<std::uint32_t>(static_cast<std::int64_t>(ox) + L_.W * oy + L_.WH * oz);
    };
    for (int o = 0, k = 0; o < 27; ++o) {
      const int ox = o % 3 - 1, oy = (o / 3) % 3 - 1, oz = o / 9 - 1;
      const int nz = (ox != 0) + (oy != 0) + (oz != 0);
      if (nz == 0 || nz == 3) continue;
      nb18_[static_cast<std::size_t>(k++)] = {nb_off(ox, oy, oz), 1u << o};
    }
    // The 12 edges of the voxel's cube: along axis a from vertex (x + d_x, y + d_y, z + d_z)
    // with d_a = 0 and d_b, d_c in {0, 1}; it touches the voxels (own + {0, d'} per axis)
    // with d' = d - 1 (the voxel's own coordinate or the one below).
    for (unsigned a = 0; a < 3; ++a)
      for (int db = 0; db < 2; ++db)
        for (int dc = 0; dc < 2; ++dc) {
          int d[3] = {0, 0, 0};
          const unsigned b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;
          d[b] = db;
          d[c] = dc;
          const std::uint32_t keyoff = nb_off(d[0], d[1], d[2]);
          std::uint32_t touches = 0;
          // The edge's voxels: coordinate along a is the voxel's; along b: d_b - 1 or d_b
          // relative to the voxel (i.e. {-1, 0} if d_b = 0, {0, 1} if d_b = 1).
          for (int o = 0; o < 27; ++o) {
            const int od[3] = {o % 3 - 1, (o / 3) % 3 - 1, o / 9 - 1};
            if (o == 13 || od[a] != 0) continue;
            const bool in_b = od[b] == 0 || od[b] == (d[b] == 1 ? 1 : -1);
            const bool in_c = od[c] == 0 || od[c] == (d[c] == 1 ? 1 : -1);
            if (in_b && in_c) touches |= 1u << o;
          }
          edges_.push_back({keyoff, a, touches, {0, 0}, {d[0], d[1], d[2]}});
        }
    // Ascending id 3 * (p + key) + axis (the same for every voxel).
    std::sort(edges_.begin(), edges_.end(), [](const Cell& x, const Cell& y) {
      return 3 * std::uint64_t(x.key) + x.axis < 3 * std::uint64_t(y.key) + y.axis;
    });
    // Squares around the voxel, descending id: across +z, +y, +x (key = the neighbour),
    // then -z, -y, -x (key = the voxel).
    faces_[0] = {s_[2], s_[2], 2};
    faces_[1] = {s_[1], s_[1], 1};
    faces_[2] = {s_[0], s_[0], 0};
    faces_[3] = {static_cast<std::uint32_t>(-static_cast<std::int64_t>(s_[2])), 0, 2};
    faces_[4] = {static_cast<std::uint32_t>(-static_cast<std::int64_t>(s_[1])), 0, 1};
    faces_[5] = {static_cast<std::uint32_t>(-static_cast<std::int64_t>(s_[0])), 0, 0};
    // Edge i lies in the cube's square normal to c (c != its axis) on the side d[c].
    for (unsigned i = 0; i < 12; ++i) {
      Cell& e = edges_[i];
      unsigned m = 0;
      for (unsigned k = 0; k < 6; ++k) {
        const unsigned c = faces_[k].axis;
        if (c == e.axis || e.d[c] != (k < 3 ? 1 : 0)) continue;
        e.face[m++] = k;
        face_edges_[k] |= 1u << i;
      }
    }
  }

  const T* data_;
  const PaddedLayout& L_;
  double floor_;
  std::uint32_t s_[3];
  std::vector<std::uint32_t> order_, rank_, parent_;
  const std::uint32_t* rk_ = nullptr;
  std::uint32_t n_ = 0;
  Bits squares_{0};
  BitRun negative_run_;
  ColumnPool<Key> pool_;
  PivotTable<Key> pivots_{pool_};  // square id -> pool record of the column with that pivot
  std::vector<Key> col_, other_, tmp_;
  std::array<Neighbour, 18> nb18_{};
  std::vector<Cell> edges_;
  std::array<Face, 6> faces_{};
  std::array<unsigned, 6> face_edges_{};  // bit i: edges_[i] is a face of faces_[k]
};

}  // namespace

template <class T>
void cubical_3d_top(const T* data, std::int64_t nx, std::int64_t ny, std::int64_t nz, bool want0, bool want1,
                    bool want2, double floor, std::vector<PersistencePoint>& p0, std::vector<PersistencePoint>& p1,
                    std::vector<PersistencePoint>& p2) {
  const PaddedLayout L(nx, ny, nz);
  // Ranks and union-find links are 31-bit, cell ids 3 * padded index: 32-bit.
  if (3 * L.size >= static_cast<std::int64_t>(kSentinel))
    throw std::invalid_argument("3D grid too large (more than 1.4e9 padded voxels)");
  if (static_cast<std::uint64_t>(nx * ny * nz) < (std::uint64_t(1) << 29)) {
    TopEngine<T, std::uint32_t> eng(data, L, floor);
    eng.run(want0, want1, want2, p0, p1, p2);
  } else {
    TopEngine<T, std::uint64_t> eng(data, L, floor);
    eng.run(want0, want1, want2, p0, p1, p2);
  }
}

#define FORCESCAPE_INSTANTIATE(T)                                                                          \
  template void cubical_3d_top<T>(const T*, std::int64_t, std::int64_t, std::int64_t, bool, bool, bool, \
                                  double, std::vector<PersistencePoint>&, std::vector<PersistencePoint>&, \
                                  std::vector<PersistencePoint>&);
FORCESCAPE_INSTANTIATE(std::uint8_t)
FORCESCAPE_INSTANTIATE(std::uint16_t)
FORCESCAPE_INSTANTIATE(float)
FORCESCAPE_INSTANTIATE(double)
#undef FORCESCAPE_INSTANTIATE

}  // namespace forcescape::topology::detail
