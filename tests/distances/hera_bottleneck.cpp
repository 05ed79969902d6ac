#include <bottleneck/bottleneck.h>

#include "hera_oracle.hpp"

namespace fstest {
namespace {
HeraPoints swapped(const HeraPoints& v) {
  HeraPoints o;
  for (auto [b, d] : v)
    if (b != d) o.emplace_back(d, b);
  return o;
}
}  // namespace
double hera_bottleneck_exact(const HeraPoints& a, const HeraPoints& b) {
  auto A = swapped(a), B = swapped(b);
  return hera::bottleneckDistExact(A, B);
}
double hera_bottleneck_approx(const HeraPoints& a, const HeraPoints& b, double delta) {
  auto A = swapped(a), B = swapped(b);
  return hera::bottleneckDistApprox(A, B, delta);
}
}  // namespace fstest
