// Lag cross-correlation, direct and FFT (see lag_correlation.hpp for the convention).
#include "forcescape/correlate/lag_correlation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "forcescape/common/cancel.hpp"
#include "forcescape/correlate/fft.hpp"
#include "forcescape/correlate/normal_quantile.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::correlate {

namespace {

using io::InputError;

// Demeaned copy of a series with missing values set to 0, and its present-value count.
struct Centered {
  std::vector<double> v;
  std::vector<double> mask;  // 1 where present (only filled when the series has gaps)
  std::size_t present = 0;
  double c0 = 0;  // (1/present) sum of squares: R's acf at lag 0
};

Centered center(std::span<const double> x, const char* name) {
  Centered c;
  // Correlation is scale-invariant: scale by a power of two (exact) so that the largest
  // magnitude is about 1 and products cannot overflow (series of 1e300 gave NaN).
  double maxabs = 0;
  for (double v : x)
    if (!std::isnan(v)) maxabs = std::max(maxabs, std::fabs(v));
  const int shift = maxabs > 0 && std::isfinite(maxabs) ? -std::ilogb(maxabs) : 0;
  long double sum = 0;
  for (double v : x)
    if (!std::isnan(v)) {
      sum += std::ldexp(v, shift);
      ++c.present;
    }
  if (c.present < 2)
    throw InputError(std::string("correlation undefined: ") + name + " has fewer than 2 values");
  const double mean = static_cast<double>(sum / static_cast<long double>(c.present));
  c.v.resize(x.size());
  const bool gaps = c.present != x.size();
  if (gaps) c.mask.assign(x.size(), 0.0);
  long double ss = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (std::isnan(x[i])) continue;
    c.v[i] = std::ldexp(x[i], shift) - mean;
    ss += static_cast<long double>(c.v[i]) * c.v[i];
    if (gaps) c.mask[i] = 1.0;
  }
  c.c0 = static_cast<double>(ss / static_cast<long double>(c.present));
  if (!(c.c0 > 0))
    throw InputError(std::string("correlation undefined: ") + name + " is constant");
  return c;
}

// sum_t a_t b_{t-k} over the overlap, four accumulators for speed and a little accuracy.
double lagged_dot(const std::vector<double>& a, const std::vector<double>& b, std::ptrdiff_t k) {
  const std::size_t n = a.size(), m = static_cast<std::size_t>(std::abs(k));
  if (m >= n) return 0.0;
  const double* pa = a.data() + (k > 0 ? m : 0);
  const double* pb = b.data() + (k > 0 ? 0 : m);
  const std::size_t len = n - m;
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  std::size_t i = 0;
  for (; i + 4 <= len; i += 4) {
    s0 += pa[i] * pb[i];
    s1 += pa[i + 1] * pb[i + 1];
    s2 += pa[i + 2] * pb[i + 2];
    s3 += pa[i + 3] * pb[i + 3];
  }
  for (; i < len; ++i) s0 += pa[i] * pb[i];
  return (s0 + s1) + (s2 + s3);
}

// Circular correlation sums sum_t a_t b_{t-k} for k = -K..K, through one complex FFT of
// a + i b (both real) and one inverse; N >= n + K keeps the wrap-around terms zero.
std::vector<double> fft_lagged_dots(const std::vector<double>& a, const std::vector<double>& b,
                                    std::ptrdiff_t K, const Fft& f) {
  const std::size_t N = f.size();
  std::vector<Complex> z(N);
  for (std::size_t i = 0; i < a.size(); ++i) z[i] = Complex(a[i], b[i]);
  f.forward(z);
  std::vector<Complex> p(N);
  for (std::size_t k = 0; k < N; ++k) {
    const Complex zk = z[k], zm = std::conj(z[(N - k) & (N - 1)]);
    const Complex A = 0.5 * (zk + zm);
    const Complex B = Complex(0, -0.5) * (zk - zm);
    p[k] = A * std::conj(B);
  }
  f.inverse(p);
  std::vector<double> out(static_cast<std::size_t>(2 * K + 1));
  for (std::ptrdiff_t k = -K; k <= K; ++k) {
    const std::size_t idx = k >= 0 ? static_cast<std::size_t>(k) : N - static_cast<std::size_t>(-k);
    out[static_cast<std::size_t>(k + K)] = p[idx].real();
  }
  return out;
}

}  // namespace

CorrelationMethod choose_method(std::size_t n, std::ptrdiff_t max_lag) {
  const double lags = 2.0 * static_cast<double>(max_lag) + 1.0;
  const double N = static_cast<double>(next_power_of_two(n + static_cast<std::size_t>(max_lag)));
  // Measured with bench_correlate (n = 300,000, K = 5,000): the direct sum costs ~0.7 ns
  // per term, the two FFTs ~30 ns per N log2 N, so the crossover is near 40 terms.
  const double direct_cost = static_cast<double>(n) * lags;
  const double fft_cost = 40.0 * N * std::log2(std::max(N, 2.0));
  return direct_cost <= fft_cost ? CorrelationMethod::direct : CorrelationMethod::fft;
}

LagCorrelation lag_correlation(std::span<const double> x, std::span<const double> y,
                               const LagCorrelationOptions& opt) {
  if (x.size() != y.size())
    throw InputError("series have unequal lengths (" + std::to_string(x.size()) + " and " +
                     std::to_string(y.size()) + ")");
  if (x.size() < 2) throw InputError("correlation undefined: fewer than 2 samples");
  if (opt.max_lag < 0) throw InputError("max lag must be >= 0");
  const std::size_t n = x.size();
  if (opt.nan == NanPolicy::refuse) {
    for (std::size_t i = 0; i < n; ++i)
      if (std::isnan(x[i]) || std::isnan(y[i]))
        throw InputError("missing value (NaN) in " + std::string(std::isnan(x[i]) ? "x" : "y") +
                         " at sample " + std::to_string(i) + " (skip gaps explicitly if intended)");
  }
  const Centered cx = center(x, "x"), cy = center(y, "y");
  const bool gaps = !cx.mask.empty() || !cy.mask.empty();

  LagCorrelation out;
  out.n = n;
  out.max_lag = std::min<std::ptrdiff_t>(opt.max_lag, static_cast<std::ptrdiff_t>(n) - 1);
  const std::ptrdiff_t K = out.max_lag;
  out.method_used = opt.method == CorrelationMethod::automatic ? choose_method(n, K) : opt.method;

  std::vector<double> sums, pairs;
  if (out.method_used == CorrelationMethod::direct) {
    sums.resize(static_cast<std::size_t>(2 * K + 1));
    for (std::ptrdiff_t k = -K; k <= K; ++k) {
      if ((k & 63) == 0) common::poll_cancel();  // 64 lagged dot products between polls
      sums[static_cast<std::size_t>(k + K)] = lagged_dot(cx.v, cy.v, k);
    }
    if (gaps) {
      const std::vector<double> ones(n, 1.0);
      const auto& mx = cx.mask.empty() ? ones : cx.mask;
      const auto& my = cy.mask.empty() ? ones : cy.mask;
      pairs.resize(sums.size());
      for (std::ptrdiff_t k = -K; k <= K; ++k) pairs[static_cast<std::size_t>(k + K)] = lagged_dot(mx, my, k);
    }
  } else {
    const Fft f(next_power_of_two(n + static_cast<std::size_t>(K)));
    sums = fft_lagged_dots(cx.v, cy.v, K, f);
    if (gaps) {
      const std::vector<double> ones(n, 1.0);
      pairs = fft_lagged_dots(cx.mask.empty() ? ones : cx.mask, cy.mask.empty() ? ones : cy.mask, K, f);
      for (double& p : pairs) p = std::round(p);  // exact integers up to FFT noise
    }
  }

  const double scale = std::sqrt(cx.c0) * std::sqrt(cy.c0);
  out.r.resize(sums.size());
  for (std::ptrdiff_t k = -K; k <= K; ++k) {
    const std::size_t i = static_cast<std::size_t>(k + K);
    // R divides by (complete pairs + |k|), which is n when nothing is missing.
    double denom = static_cast<double>(n);
    if (gaps) {
      if (pairs[i] < 0.5) {
        out.r[i] = std::nan("");
        continue;
      }
      denom = pairs[i] + static_cast<double>(std::abs(k));
    }
    const double r = sums[i] / denom / scale;
    out.r[i] = std::clamp(r, -1.0, 1.0);
  }
  return out;
}

CorrelationPeak correlation_peak(const LagCorrelation& c) {
  CorrelationPeak best;
  bool found = false;
  for (std::size_t i = 0; i < c.r.size(); ++i) {
    const double a = std::abs(c.r[i]);
    if (std::isnan(a)) continue;
    const std::ptrdiff_t k = c.lag(i);
    const double b = std::abs(best.r);
    if (!found || a > b || (a == b && (std::abs(k) < std::abs(best.lag)))) {
      best = {k, c.r[i]};
      found = true;
    }
  }
  if (!found) throw InputError("correlation undefined at every lag");
  return best;
}

double white_noise_band(std::size_t n, double level) {
  return normal_quantile((1 + level) / 2) / std::sqrt(static_cast<double>(n));
}

double white_noise_band_all_lags(std::size_t n, std::ptrdiff_t max_lag, double level) {
  const double lags = 2.0 * static_cast<double>(max_lag) + 1.0;
  return normal_quantile(1 - (1 - level) / (2 * lags)) / std::sqrt(static_cast<double>(n));
}

}  // namespace forcescape::correlate
