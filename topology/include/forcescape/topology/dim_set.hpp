// DimSet: which homology dimensions a computation must produce. The engine builds
// only what is asked for (beta0 alone needs no triangles and no dual pass).
#pragma once
#include <cstdint>
#include <initializer_list>

namespace forcescape::topology {

class DimSet {
 public:
  constexpr DimSet() = default;
  constexpr DimSet(std::initializer_list<int> dims) {
    for (int d : dims) add(d);
  }
  static constexpr DimSet from_mask(std::uint32_t m) {
    DimSet s;
    s.mask_ = m;
    return s;
  }
  constexpr void add(int d) { mask_ |= (1u << d); }
  constexpr bool has(int d) const { return d >= 0 && d < 32 && (mask_ >> d) & 1u; }
  constexpr bool empty() const { return mask_ == 0; }
  constexpr int max_dim() const {
    int m = -1;
    for (int d = 0; d < 32; ++d)
      if (has(d)) m = d;
    return m;
  }
  constexpr std::uint32_t mask() const { return mask_; }
  friend constexpr bool operator==(DimSet, DimSet) = default;

 private:
  std::uint32_t mask_ = 0;
};

}  // namespace forcescape::topology
