// Standard normal CDF and quantile. Kept by hand (issue 15): against R's qnorm/pnorm on the
// test's points, Boost.Math 1.74 gives the quantile to 6.3e-16 relative like this one,
// but its CDF to 1.7e-13 in the lower tail (the rounding of z / sqrt 2 below), this one to
// 4.7e-16. The quantile is Acklam's rational approximation
// (relative error 1.15e-9) polished by two Halley steps on erfc, which brings it to
// the double rounding level.
#include "forcescape/correlate/normal_quantile.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace forcescape::correlate {

// Phi(z) = erfc(-z / sqrt 2) / 2, with the argument carried as x + x_lo: the rounding of
// z / sqrt 2 alone, times erfc's log-derivative (~2x), cost up to 1e-13 relative in the
// lower tail (z = -37; R's pnorm as the oracle, tests/correlate/test_r_oracle.cpp); one
// first-order step on the low part, erfc(x + d) = erfc(x) - 2/sqrt(pi) e^(-x^2) d, puts it
// back at erfc's own accuracy.
double normal_cdf(double z) {
  constexpr double inv_sqrt2_hi = 0.7071067811865476, inv_sqrt2_lo = -4.833646656726457e-17;
  constexpr double two_over_sqrt_pi = 1.1283791670955126;
  const double x = -z * inv_sqrt2_hi;
  const double x_lo = std::fma(-z, inv_sqrt2_hi, -x) - z * inv_sqrt2_lo;
  return 0.5 * (std::erfc(x) - two_over_sqrt_pi * std::exp(-x * x) * x_lo);
}

double normal_quantile(double p) {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("normal_quantile: p must be in (0, 1)");
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  const double plow = 0.02425;
  double x = 0;
  if (p < plow) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - plow) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * std::log1p(-p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  for (int it = 0; it < 2; ++it) {
        // Phi(x) - p, written so that the larger of the two tails cancels exactly.
    const double f = x > 0 ? (1 - p) - 0.5 * std::erfc(x / std::numbers::sqrt2)
                           : 0.5 * std::erfc(-x / std::numbers::sqrt2) - p;
    const double u = f * std::sqrt(2 * std::numbers::pi) * std::exp(x * x / 2);
    x = x - u / (1 + x * u / 2);
  }
  return x;
}

}  // namespace forcescape::correlate
