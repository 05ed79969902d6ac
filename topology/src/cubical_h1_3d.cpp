// dim 1 of 3D cubical grids: the middle dimension, which neither union-find nor duality
// gives directly.
//
// The cubical complex in Khalimsky coordinates: a cell (i,j,k) has dimension = number
// of odd coordinates. Pixels as top cells: voxel (x,y,z) is the cube (2x+1,2y+1,2z+1)
// and a lower cell enters with its earliest adjacent voxel. Pixels as vertices: voxel
// (x,y,z) is the vertex (2x,2y,2z) and a cell enters with its latest vertex. Cells are
// ordered by (entry rank, dimension, Khalimsky index): a valid filtration order.
//   1. Kruskal over vertices and edges: edges that merge are negative (paired in dim 0)
//      and are compressed away from the square columns.
//   2. Union-find over cubes (plus the exterior) with the squares in reverse order --
//      the reduction of the coboundary, whose pairs equal the boundary's: squares that
//      merge are positive (paired with cubes in dim 2) and are cleared.
//   3. Persistent cohomology with both facts: the coboundary columns of the positive
//      edges (cleared: negative edges are skipped), compressed to the negative squares,
//      reduced from the latest edge to the earliest. A column whose pivot is free on
//      arrival (the common, "apparent" case) is stored as nothing but its edge id.
#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include "cubical_internal.hpp"
#include "forcescape/common/cancel.hpp"
#include "forcescape/common/union_find.hpp"

namespace forcescape::topology::detail {
namespace {

constexpr std::uint32_t kNoCell = 0xFFFFFFFFu;

// A bit per Khalimsky cell (135M cells of a 256^3 grid: 17 MB).
class CellBits {
 public:
  explicit CellBits(std::int64_t n) : w_(static_cast<std::size_t>((n + 63) / 64), 0) {}
  void set(std::uint32_t c) { w_[c >> 6] |= std::uint64_t(1) << (c & 63); }
  bool test(std::uint32_t c) const { return (w_[c >> 6] >> (c & 63)) & 1; }

 private:
  std::vector<std::uint64_t> w_;
};

// The cubical complex, never materialised: cells are generated voxel by voxel in
// filtration order, and arrays exist only for the cells one step needs (vertices for
// Kruskal, cubes for the coboundary union-find, squares for the pivots).
class Complex {
 public:
  Complex(const std::vector<std::uint32_t>& order, const std::vector<std::uint32_t>& rank,
          const PaddedLayout& L, bool top)
      : order_(order), rank_(rank), L_(L), top_(top) {
    k_[0] = top ? 2 * L.nx + 1 : 2 * L.nx - 1;
    k_[1] = top ? 2 * L.ny + 1 : 2 * L.ny - 1;
    k_[2] = top ? 2 * L.nz + 1 : 2 * L.nz - 1;
    kxy_ = k_[0] * k_[1];
    size_ = kxy_ * k_[2];
    for (int a = 0; a < 3; ++a) {
      count_[a][0] = (k_[a] + 1) / 2;  // even coordinates
      count_[a][1] = k_[a] / 2;        // odd coordinates
    }
    steps_ = {1, k_[0], kxy_};
    make_offsets();
  }
  std::int64_t size() const { return size_; }
  std::int64_t extent(int axis) const { return k_[axis]; }
  std::int64_t step(int axis) const { return steps_[static_cast<std::size_t>(axis)]; }
  bool empty() const { return k_[0] <= 0 || k_[1] <= 0 || k_[2] <= 0; }

  void coords(std::int64_t c, std::int64_t out[3]) const {
    out[0] = c % k_[0];
    out[1] = (c / k_[0]) % k_[1];
    out[2] = c / kxy_;
  }
  // Index of a cell among the cells of its parity pattern (x fastest).
  std::int64_t dense_in_pattern(std::int64_t c) const {
    std::int64_t q[3];
    coords(c, q);
    return (q[0] >> 1) + count_[0][q[0] & 1] * ((q[1] >> 1) + count_[1][q[1] & 1] * (q[2] >> 1));
  }
  std::int64_t pattern_count(int px, int py, int pz) const {
    return count_[0][px] * count_[1][py] * count_[2][pz];
  }

  // Entry rank of a cell: the position, in the voxel order, of the voxel it enters with
  // (top cells: its earliest adjacent voxel; vertices: its latest vertex).
  std::uint32_t entry(std::int64_t c) const {
    std::int64_t q[3];
    coords(c, q);
    std::int64_t xs[2], ys[2], zs[2];
    const int nxs = span(q[0], xs), nys = span(q[1], ys), nzs = span(q[2], zs);
    std::uint32_t best = top_ ? kSentinel : 0;
    for (int a = 0; a < nxs; ++a)
      for (int b = 0; b < nys; ++b)
        for (int d = 0; d < nzs; ++d) {
          const std::uint32_t r = rank_[static_cast<std::size_t>(L_.pad(xs[a], ys[b], zs[d]))];
          best = top_ ? std::min(best, r) : std::max(best, r);  // sentinels never the min
        }
    return best;
  }

  // The cells of dimension `dim` that enter with the voxel of rank r, ascending index
  // (the filtration orders cells by entry rank, then dimension, then index). One look at
  // the voxel's 26 neighbours decides all of them: a cell around the voxel enters with it
  // unless one of the voxels it touches comes earlier (top cells) or later (vertices).
  void entering(std::uint32_t r, int dim, std::vector<std::uint32_t>& out) const {
    out.clear();
    const std::int64_t p = order_[r];
    const std::int64_t x = p % L_.W - 1, y = (p / L_.W) % L_.H - 1, z = p / L_.WH - 1;
    std::uint32_t blocking = 0;  // bit o: neighbour o (offsets in {-1,0,1}^3) blocks
    for (int o = 0; o < 27; ++o) {
      if (o == 13) continue;
      const std::uint32_t q = rank_[static_cast<std::size_t>(p + neighbour_[o])];
      if (top_ ? q < r : (q > r && q != kSentinel)) blocking |= 1u << o;
    }
    const std::int64_t b[3] = {top_ ? 2 * x + 1 : 2 * x, top_ ? 2 * y + 1 : 2 * y, top_ ? 2 * z + 1 : 2 * z};
    const std::int64_t base = b[0] + k_[0] * b[1] + kxy_ * b[2];
    const bool interior = top_ || (x > 0 && y > 0 && z > 0 && b[0] + 1 < k_[0] && b[1] + 1 < k_[1] &&
                                   b[2] + 1 < k_[2]);
    for (const Offset& off : offsets_[static_cast<std::size_t>(dim)]) {
      if (blocking & off.touches) continue;
      if (!interior) {
        const std::int64_t i = b[0] + off.d[0], j = b[1] + off.d[1], k = b[2] + off.d[2];
        if (i < 0 || j < 0 || k < 0 || i >= k_[0] || j >= k_[1] || k >= k_[2]) continue;
      }
      out.push_back(static_cast<std::uint32_t>(base + off.d[0] + k_[0] * off.d[1] + kxy_ * off.d[2]));
    }
  }

  std::uint32_t voxel_count() const { return static_cast<std::uint32_t>(order_.size()); }

 private:
  // Voxel coordinates adjacent to Khalimsky coordinate t along one axis.
  int span(std::int64_t t, std::int64_t out[2]) const {
    if (top_) {
      if (t & 1) {
        out[0] = t / 2;
        return 1;
      }
      out[0] = t / 2 - 1;  // may be -1 or n: a sentinel in the padded layout
      out[1] = t / 2;
      return 2;
    }
    if (t & 1) {
      out[0] = t / 2;
      out[1] = t / 2 + 1;
      return 2;
    }
    out[0] = t / 2;
    return 1;
  }

  // A cell around the voxel, as its offset d in {-1,0,1}^3 from the voxel's own
  // Khalimsky cell, and the neighbour voxels it touches besides the voxel itself.
  struct Offset {
    std::int64_t d[3];
    std::uint32_t touches;
  };
  void make_offsets() {
    for (int o = 0; o < 27; ++o) {
      const int ox = o % 3 - 1, oy = (o / 3) % 3 - 1, oz = o / 9 - 1;
      neighbour_[o] = ox + L_.W * (oy + L_.H * oz);
    }
    // Ascending Khalimsky index: dz outermost, dx innermost.
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int d[3] = {dx, dy, dz};
          const int nonzero = (dx != 0) + (dy != 0) + (dz != 0);
          // Top cells: the voxel is the cube; a zero offset keeps an odd coordinate.
          // Vertices: the voxel is the vertex; a non-zero offset makes it odd.
          const int dim = top_ ? 3 - nonzero : nonzero;
          std::uint32_t touches = 0;
          // The voxels a cell touches: per axis, offset 0 -> the voxel's own coordinate;
          // offset +-1 -> the own one or the neighbour on that side.
          for (int o = 0; o < 27; ++o) {
            const int od[3] = {o % 3 - 1, (o / 3) % 3 - 1, o / 9 - 1};
            bool in = o != 13;
            for (int a = 0; a < 3 && in; ++a) in = od[a] == 0 || od[a] == d[a];
            if (in) touches |= 1u << o;
          }
          offsets_[static_cast<std::size_t>(dim)].push_back({{dx, dy, dz}, touches});
        }
  }

  const std::vector<std::uint32_t>& order_;
  const std::vector<std::uint32_t>& rank_;
  const PaddedLayout& L_;
  bool top_;
  std::int64_t neighbour_[27];
  std::array<std::vector<Offset>, 4> offsets_;
  std::int64_t k_[3], kxy_, size_;
  std::int64_t count_[3][2];
  std::array<std::int64_t, 3> steps_;
};

// Squares, densely: the three parity patterns with two odd coordinates, one after the other.
class SquareIndex {
 public:
  explicit SquareIndex(const Complex& C) : C_(C) {
    // Pattern bits: 1 = x odd, 2 = y odd, 4 = z odd.
    offset_[0b110] = 0;
    offset_[0b101] = C.pattern_count(0, 1, 1);
    offset_[0b011] = offset_[0b101] + C.pattern_count(1, 0, 1);
    total_ = offset_[0b011] + C.pattern_count(1, 1, 0);
  }
  std::int64_t total() const { return total_; }
  std::size_t operator()(std::int64_t s) const {
    std::int64_t q[3];
    C_.coords(s, q);
    const int pat = int((q[0] & 1) << 0) | int((q[1] & 1) << 1) | int((q[2] & 1) << 2);
    return static_cast<std::size_t>(offset_[pat] + C_.dense_in_pattern(s));
  }

 private:
  const Complex& C_;
  std::int64_t offset_[8] = {};
  std::int64_t total_ = 0;
};

// 1. Kruskal over the vertices, edges in filtration order: edges that merge are negative
//    (paired in dim 0).
CellBits negative_edges(const Complex& C) {
  const std::uint32_t n_vox = C.voxel_count();
  std::vector<std::uint32_t> cells;
  CellBits negative_edge(C.size());
  std::vector<std::uint32_t> parent(static_cast<std::size_t>(C.pattern_count(0, 0, 0)));
  for (std::size_t v = 0; v < parent.size(); ++v) parent[v] = static_cast<std::uint32_t>(v);
  std::int64_t q[3];
  for (std::uint32_t r = 0; r < n_vox; ++r) {
    if ((r & 4095) == 0) common::poll_cancel();
    C.entering(r, 1, cells);
    for (std::uint32_t e : cells) {
      C.coords(e, q);
      const std::int64_t step = (q[0] & 1) ? C.step(0) : (q[1] & 1) ? C.step(1) : C.step(2);
      const std::uint32_t a = common::find_root(parent.data(), static_cast<std::uint32_t>(C.dense_in_pattern(e - step)));
      const std::uint32_t b = common::find_root(parent.data(), static_cast<std::uint32_t>(C.dense_in_pattern(e + step)));
      if (a == b) continue;
      negative_edge.set(e);
      parent[std::max(a, b)] = std::min(a, b);
    }
  }
  return negative_edge;
}

// 2. Union-find over the cubes plus the exterior, squares in reverse filtration order
//    (the reduction of the coboundary): squares that merge are positive (paired with
//    cubes in dim 2) and are cleared from the columns below.
CellBits positive_squares(const Complex& C) {
  const std::uint32_t n_vox = C.voxel_count();
  std::vector<std::uint32_t> cells;
  CellBits positive_square(C.size());
  const auto exterior = static_cast<std::uint32_t>(C.pattern_count(1, 1, 1));
  std::vector<std::uint32_t> parent(static_cast<std::size_t>(exterior) + 1);
  for (std::size_t c = 0; c < parent.size(); ++c) parent[c] = static_cast<std::uint32_t>(c);
  std::int64_t q[3];
  for (std::uint32_t r = n_vox; r-- > 0;) {
    if ((r & 4095) == 0) common::poll_cancel();
    C.entering(r, 2, cells);
    for (std::size_t t = cells.size(); t-- > 0;) {
      const std::uint32_t s = cells[t];
      C.coords(s, q);
      const int ax = !(q[0] & 1) ? 0 : !(q[1] & 1) ? 1 : 2;  // the axis across the square
      const std::int64_t step = C.step(ax);
      std::uint32_t a = q[ax] - 1 >= 0
                            ? common::find_root(parent.data(), static_cast<std::uint32_t>(C.dense_in_pattern(s - step)))
                            : common::find_root(parent.data(), exterior);
      std::uint32_t b = q[ax] + 1 < C.extent(ax)
                            ? common::find_root(parent.data(), static_cast<std::uint32_t>(C.dense_in_pattern(s + step)))
                            : common::find_root(parent.data(), exterior);
      if (a == b) continue;
      positive_square.set(s);
      // Which root survives does not change which squares merge.
      if (b == exterior || (a != exterior && a > b)) std::swap(a, b);
      parent[a] = b;
    }
  }
  return positive_square;
}

// 3. Cohomology: reduce the coboundaries of the positive edges, latest edge first,
//    over the negative squares. A column holds keys (entry rank << 32 | square), so
//    its pivot, the earliest square, is the smallest key. Pairs equal those of the
//    boundary reduction; the coboundary columns stay short where the boundary ones
//    grow (measured: 1.1M additions and 13k-entry columns on a smoothed 128^3 grid
//    with homology, far fewer with cohomology). Columns are stored only when modified.
void reduce_positive_edges(const Complex& C, const CellBits& negative_edge, const CellBits& positive_square,
                           const std::vector<std::uint32_t>& order, const PaddedLayout& L,
                           const std::function<double(std::uint32_t)>& value, double floor,
                           std::vector<PersistencePoint>& out) {
  const std::uint32_t n_vox = C.voxel_count();
  std::vector<std::uint32_t> cells;
  const SquareIndex square_index(C);
  std::vector<std::uint32_t> pivot_owner(static_cast<std::size_t>(square_index.total()), kNoCell);
  std::unordered_map<std::uint32_t, std::vector<std::uint64_t>> stored;
  auto coboundary = [&](std::uint32_t e, std::vector<std::uint64_t>& col) {
    col.clear();
    std::int64_t q[3];
    C.coords(e, q);
    for (int ax = 0; ax < 3; ++ax) {
      if (q[ax] & 1) continue;  // the edge's own axis is odd; cofaces step along the others
      for (std::int64_t sgn : {-1, 1}) {
        const std::int64_t t = q[ax] + sgn;
        if (t < 0 || t >= C.extent(ax)) continue;
        const auto s = static_cast<std::uint32_t>(e + sgn * C.step(ax));
        if (!positive_square.test(s)) col.push_back((std::uint64_t(C.entry(s)) << 32) | s);
      }
    }
    std::sort(col.begin(), col.end(), std::greater<>());  // pivot (earliest) at the back
  };
  auto emit = [&](std::uint32_t re, std::uint32_t rs) {
    if (re == rs) return;  // zero lifespan
    const double b = value(order[re]);
    const double d = value(order[rs]);
    if (b > d && b >= floor) {
      const std::int64_t bc = L.unpad(order[re]);
      if (d >= floor)
        out.push_back({b, d, bc, L.unpad(order[rs]), 1, false});
      else if (b > floor)
        out.push_back({b, floor, bc, -1, 1, true});
    }
  };
  std::vector<std::uint64_t> col, other, tmp;
  for (std::uint32_t r = n_vox; r-- > 0;) {
    if ((r & 1023) == 0) common::poll_cancel();  // columns here can take long to reduce
    C.entering(r, 1, cells);
    for (std::size_t t = cells.size(); t-- > 0;) {
      const std::uint32_t e = cells[t];
      if (negative_edge.test(e)) continue;
      coboundary(e, col);
      bool modified = false;
      while (!col.empty()) {
        const auto low = static_cast<std::uint32_t>(col.back() & 0xFFFFFFFFu);
        const std::uint32_t owner = pivot_owner[square_index(low)];
        if (owner == kNoCell) break;
        auto it = stored.find(owner);
        if (it != stored.end())
          other = it->second;
        else
          coboundary(owner, other);
        tmp.clear();
        std::set_symmetric_difference(col.begin(), col.end(), other.begin(), other.end(),
                                      std::back_inserter(tmp), std::greater<>());
        col.swap(tmp);
        modified = true;
      }
      if (col.empty()) {
        // A cocycle that never dies: essential (none for a full box, which is
        // contractible, but the floor may still cut it).
        const double b = value(order[r]);
        if (b > floor) out.push_back({b, floor, L.unpad(order[r]), -1, 1, true});
        continue;
      }
      const std::uint64_t low = col.back();
      pivot_owner[square_index(static_cast<std::int64_t>(low & 0xFFFFFFFFu))] = e;
      if (modified) stored.emplace(e, col);
      emit(r, static_cast<std::uint32_t>(low >> 32));
    }
  }
}

}  // namespace

void cubical_h1_3d(const std::vector<std::uint32_t>& order, const std::vector<std::uint32_t>& rank,
                   const PaddedLayout& L, const std::function<double(std::uint32_t)>& value,
                   bool top_cells, double floor, std::vector<PersistencePoint>& out) {
  const Complex C(order, rank, L, top_cells);
  if (C.empty()) return;
  if (C.size() >= static_cast<std::int64_t>(kNoCell))
    throw std::invalid_argument("3D grid too large for dimension 1 (more than 2^32 cells)");
  const CellBits negative_edge = negative_edges(C);
  const CellBits positive_square = positive_squares(C);
  reduce_positive_edges(C, negative_edge, positive_square, order, L, value, floor, out);
}

}  // namespace forcescape::topology::detail
