#include <wasserstein/wasserstein.h>

#include "hera_oracle.hpp"

namespace fstest {
double hera_wasserstein(const HeraPoints& a, const HeraPoints& b, double q, double delta) {
  HeraPoints A, B;
  for (auto [x, y] : a)
    if (x != y) A.emplace_back(y, x);
  for (auto [x, y] : b)
    if (x != y) B.emplace_back(y, x);
  hera::AuctionParams<double> p;
  p.wasserstein_power = q;
  p.delta = delta;
  p.internal_p = hera::get_infinity<double>();
  return hera::wasserstein_dist(A, B, p);
}
}  // namespace fstest
