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
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include "cubical_internal.hpp"

namespace forcescape::topology::detail {
namespace {

constexpr std::uint32_t kNoCell = 0xFFFFFFFFu;

struct Khalimsky {
  std::int64_t kx, ky, kz, kxy, size;
  bool top;  // pixels as top cells
};

inline std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

class Cells {
 public:
  Cells(const std::vector<std::uint32_t>& rank, const PaddedLayout& L, bool top)
      : rank_(rank), L_(L) {
    K_.top = top;
    K_.kx = top ? 2 * L.nx + 1 : 2 * L.nx - 1;
    K_.ky = top ? 2 * L.ny + 1 : 2 * L.ny - 1;
    K_.kz = top ? 2 * L.nz + 1 : 2 * L.nz - 1;
    K_.kxy = K_.kx * K_.ky;
    K_.size = K_.kxy * K_.kz;
  }
  const Khalimsky& K() const { return K_; }

  void coords(std::int64_t c, std::int64_t& i, std::int64_t& j, std::int64_t& k) const {
    i = c % K_.kx;
    j = (c / K_.kx) % K_.ky;
    k = c / K_.kxy;
  }
  int dim(std::int64_t c) const {
    std::int64_t i, j, k;
    coords(c, i, j, k);
    return int(i & 1) + int(j & 1) + int(k & 1);
  }

  // Entry rank of a cell: the position, in the voxel order, of the voxel it enters with.
  std::uint32_t entry(std::int64_t c) const {
    std::int64_t i, j, k;
    coords(c, i, j, k);
    std::int64_t xs[2], ys[2], zs[2];
    int nxs = span(i, xs), nys = span(j, ys), nzs = span(k, zs);
    std::uint32_t best = K_.top ? kSentinel : 0;
    for (int a = 0; a < nxs; ++a)
      for (int b = 0; b < nys; ++b)
        for (int d = 0; d < nzs; ++d) {
          std::uint32_t r = rank_[static_cast<std::size_t>(L_.pad(xs[a], ys[b], zs[d]))];
          if (K_.top) {
            best = std::min(best, r);  // sentinels are kSentinel: never the min
          } else {
            best = std::max(best, r);
          }
        }
    return best;
  }

 private:
  // Voxel coordinates adjacent to Khalimsky coordinate t along one axis.
  int span(std::int64_t t, std::int64_t out[2]) const {
    if (K_.top) {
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

  const std::vector<std::uint32_t>& rank_;
  const PaddedLayout& L_;
  Khalimsky K_;
};

// Cells of one dimension in filtration order (entry rank, then index), by counting sort.
std::vector<std::uint32_t> sorted_cells(const Cells& cells, int dim, std::size_t n_voxels,
                                        std::vector<std::uint32_t>& entry_out) {
  const Khalimsky& K = cells.K();
  std::vector<std::uint32_t> ids;
  for (std::int64_t k = 0; k < K.kz; ++k)
    for (std::int64_t j = 0; j < K.ky; ++j)
      for (std::int64_t i = 0; i < K.kx; ++i)
        if (int(i & 1) + int(j & 1) + int(k & 1) == dim)
          ids.push_back(static_cast<std::uint32_t>(i + K.kx * (j + K.ky * k)));
  entry_out.resize(ids.size());
  std::vector<std::uint32_t> start(n_voxels + 1, 0);
  for (std::size_t t = 0; t < ids.size(); ++t) {
    entry_out[t] = cells.entry(ids[t]);
    ++start[entry_out[t] + 1];
  }
  for (std::size_t r = 1; r <= n_voxels; ++r) start[r] += start[r - 1];
  std::vector<std::uint32_t> out(ids.size()), out_entry(ids.size());
  for (std::size_t t = 0; t < ids.size(); ++t) {
    std::uint32_t pos = start[entry_out[t]]++;
    out[pos] = ids[t];
    out_entry[pos] = entry_out[t];
  }
  entry_out.swap(out_entry);
  return out;
}

}  // namespace

void cubical_h1_3d(const std::vector<std::uint32_t>& order, const std::vector<std::uint32_t>& rank,
                   const PaddedLayout& L, const std::function<double(std::uint32_t)>& value,
                   bool top_cells, double floor, std::vector<PersistencePoint>& out) {
  const Cells cells(rank, L, top_cells);
  const Khalimsky& K = cells.K();
  if (K.kx <= 0 || K.ky <= 0 || K.kz <= 0) return;
  if (K.size >= static_cast<std::int64_t>(kNoCell))
    throw std::invalid_argument("3D grid too large for dimension 1 (more than 2^32 cells)");
  const std::size_t n_vox = order.size();

  // Filtration position of a cell among cells of its own dimension (for pivots).
  std::vector<std::uint32_t> edge_entry, square_entry;
  const std::vector<std::uint32_t> edges = sorted_cells(cells, 1, n_vox, edge_entry);
  const std::vector<std::uint32_t> squares = sorted_cells(cells, 2, n_vox, square_entry);

  // 1. Kruskal: negative edges.
  std::vector<bool> positive_edge(edges.size(), true);
  {
    std::vector<std::uint32_t> parent(static_cast<std::size_t>(K.size));
    for (std::size_t c = 0; c < parent.size(); ++c) parent[c] = static_cast<std::uint32_t>(c);
    for (std::size_t t = 0; t < edges.size(); ++t) {
      std::int64_t i, j, k;
      const std::int64_t e = edges[t];
      cells.coords(e, i, j, k);
      std::int64_t step = (i & 1) ? 1 : (j & 1) ? K.kx : K.kxy;
      std::uint32_t a = find_root(parent, static_cast<std::uint32_t>(e - step));
      std::uint32_t b = find_root(parent, static_cast<std::uint32_t>(e + step));
      if (a == b) continue;
      positive_edge[t] = false;
      parent[std::max(a, b)] = std::min(a, b);
    }
  }

  // 2. Coboundary union-find over cubes + exterior, squares in reverse: positive squares.
  std::vector<bool> positive_square(squares.size(), false);
  {
    const auto exterior = static_cast<std::uint32_t>(K.size);
    std::vector<std::uint32_t> parent(static_cast<std::size_t>(K.size) + 1);
    for (std::size_t c = 0; c < parent.size(); ++c) parent[c] = static_cast<std::uint32_t>(c);
    for (std::size_t t = squares.size(); t-- > 0;) {
      std::int64_t i, j, k;
      const std::int64_t s = squares[t];
      cells.coords(s, i, j, k);
      // The even coordinate is the axis across the square.
      std::int64_t coord = !(i & 1) ? i : !(j & 1) ? j : k;
      std::int64_t extent = !(i & 1) ? K.kx : !(j & 1) ? K.ky : K.kz;
      std::int64_t step = !(i & 1) ? 1 : !(j & 1) ? K.kx : K.kxy;
      std::uint32_t a = coord - 1 >= 0 ? find_root(parent, static_cast<std::uint32_t>(s - step))
                                       : find_root(parent, exterior);
      std::uint32_t b = coord + 1 < extent ? find_root(parent, static_cast<std::uint32_t>(s + step))
                                           : find_root(parent, exterior);
      if (a == b) continue;
      positive_square[t] = true;
      // Which root survives does not change which squares merge.
      if (b == exterior || (a != exterior && a > b)) std::swap(a, b);
      parent[a] = b;
    }
  }

  // 3. Cohomology: reduce the coboundaries of the positive edges, latest edge first,
  //    over the negative squares. The pivot of a column is its earliest square. Pairs
  //    equal those of the boundary reduction; the coboundary columns stay short where
  //    the boundary ones grow (measured: 1.1M additions and 13k-entry columns on a
  //    smoothed 128^3 grid with homology, far fewer with cohomology).
  std::vector<std::uint32_t> square_pos(static_cast<std::size_t>(K.size), kNoCell);
  for (std::size_t t = 0; t < squares.size(); ++t)
    if (!positive_square[t]) square_pos[squares[t]] = static_cast<std::uint32_t>(t);
  const std::int64_t steps[3] = {1, K.kx, K.kxy};
  const std::int64_t extents[3] = {K.kx, K.ky, K.kz};
  auto coboundary = [&](std::uint32_t e, std::vector<std::uint32_t>& col) {
    col.clear();
    std::int64_t c[3];
    cells.coords(e, c[0], c[1], c[2]);
    for (int ax = 0; ax < 3; ++ax) {
      if (c[ax] & 1) continue;  // the edge's own axis is odd; cofaces step along the others
      for (std::int64_t sgn : {-1, 1}) {
        const std::int64_t t = c[ax] + sgn;
        if (t < 0 || t >= extents[ax]) continue;
        const std::uint32_t pos = square_pos[static_cast<std::size_t>(e + sgn * steps[ax])];
        if (pos != kNoCell) col.push_back(pos);
      }
    }
    std::sort(col.begin(), col.end(), std::greater<>());  // pivot (earliest) at the back
  };
  std::vector<std::uint32_t> pivot_owner(squares.size(), kNoCell);  // square pos -> edge pos
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> stored;  // modified columns
  std::vector<std::uint32_t> col, other, tmp;
  auto emit = [&](std::uint32_t e_pos, std::uint32_t s_pos) {
    if (edge_entry[e_pos] == square_entry[s_pos]) return;  // zero lifespan
    const double b = value(order[edge_entry[e_pos]]);
    const double d = value(order[square_entry[s_pos]]);
    if (b > d && b >= floor) {
      const std::int64_t bc = L.unpad(order[edge_entry[e_pos]]);
      if (d >= floor)
        out.push_back({b, d, bc, L.unpad(order[square_entry[s_pos]]), 1, false});
      else if (b > floor)
        out.push_back({b, floor, bc, -1, 1, true});
    }
  };
  for (std::size_t t = edges.size(); t-- > 0;) {
    if (!positive_edge[t]) continue;
    coboundary(edges[t], col);
    bool modified = false;
    while (!col.empty()) {
      const std::uint32_t low = col.back();
      const std::uint32_t owner = pivot_owner[low];
      if (owner == kNoCell) break;
      auto it = stored.find(owner);
      if (it != stored.end())
        other = it->second;
      else
        coboundary(edges[owner], other);
      tmp.clear();
      std::set_symmetric_difference(col.begin(), col.end(), other.begin(), other.end(),
                                    std::back_inserter(tmp), std::greater<>());
      col.swap(tmp);
      modified = true;
    }
    if (col.empty()) {
      // A cocycle that never dies: essential (none for a full box, which is
      // contractible, but the floor may still cut it).
      const double b = value(order[edge_entry[t]]);
      if (b > floor) out.push_back({b, floor, L.unpad(order[edge_entry[t]]), -1, 1, true});
      continue;
    }
    const std::uint32_t low = col.back();
    pivot_owner[low] = static_cast<std::uint32_t>(t);
    if (modified) stored.emplace(static_cast<std::uint32_t>(t), col);
    emit(static_cast<std::uint32_t>(t), low);
  }
}

}  // namespace forcescape::topology::detail
