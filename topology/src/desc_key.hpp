// Order-preserving sort keys of finite floating-point values, inverted so that an
// ascending key is a descending value (the superlevel filtration order): the radix sorts
// of the cubical engines and of Diagram::canonicalize all use these. -0 and +0 get the
// same key (equal values must be ties). flag_persistence.cpp has its own key for its
// weights (non-negative, -0 folded by the caller), which it also inverts back.
#pragma once
#include <cstdint>
#include <cstring>

namespace forcescape::topology::detail {

inline std::uint32_t desc_key(float x) {
  std::uint32_t b;
  x += 0.0f;  // -0 -> +0
  std::memcpy(&b, &x, sizeof b);
  b = (b & 0x80000000u) ? ~b : (b | 0x80000000u);  // ascending in value
  return ~b;
}

inline std::uint64_t desc_key(double x) {
  std::uint64_t b;
  x += 0.0;
  std::memcpy(&b, &x, sizeof b);
  b = (b & 0x8000000000000000ull) ? ~b : (b | 0x8000000000000000ull);
  return ~b;
}

}  // namespace forcescape::topology::detail
