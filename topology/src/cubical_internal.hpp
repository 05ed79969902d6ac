// Internal to the cubical engine: the padded layout shared by the union-find passes and
// the 3D middle-dimension reduction.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "forcescape/topology/diagram.hpp"

namespace forcescape::topology::detail {

inline constexpr std::uint32_t kSentinel = 0xFFFFFFFFu;

// The grid padded by one sentinel cell on each side (in z only for 3D grids), so that
// neighbour loops need no bounds checks.
struct PaddedLayout {
  PaddedLayout(std::int64_t nx, std::int64_t ny, std::int64_t nz);
  std::int64_t nx, ny, nz;
  bool three_d;
  std::int64_t W, H, D, WH, size;
  std::int64_t pad(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return (x + 1) + W * ((y + 1) + H * (three_d ? z + 1 : 0));
  }
  std::int64_t unpad(std::int64_t p) const {
    std::int64_t x = p % W - 1, y = (p / W) % H - 1, z = three_d ? p / WH - 1 : 0;
    return x + nx * (y + ny * z);
  }
};

// 2D fast path (cubical_2d.cpp): dims 0 and 1 of a 2D grid, appended to `out` (dim 0
// first), on min(threads, ny) horizontal strips (same bytes for any count). Returns true
// if the points are in canonical order (integral values), false if they need sorting.
template <class T>
bool cubical_2d_fast(const T* values, std::int64_t nx, std::int64_t ny, bool top_cells,
                     bool want0, bool want1, double floor, unsigned threads,
                     std::vector<PersistencePoint>& out);

// dim-1 pairs of a 3D grid (pixels as top cells or as vertices) from the filtration order
// of its voxels (order[i] = padded voxel index, rank = inverse, sentinels kSentinel).
// value(padded voxel) gives the voxel's value; points are appended to out (floor applied).
void cubical_h1_3d(const std::vector<std::uint32_t>& order, const std::vector<std::uint32_t>& rank,
                   const PaddedLayout& L, const std::function<double(std::uint32_t)>& value,
                   bool top_cells, double floor, std::vector<PersistencePoint>& out);

}  // namespace forcescape::topology::detail
