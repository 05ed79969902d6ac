// Phase-randomised and block-shuffled surrogates, and the surrogate test of a peak.
#include "forcescape/correlate/surrogates.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "forcescape/common/cancel.hpp"
#include "forcescape/correlate/fft.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::correlate {

namespace {

double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

// Uniform integer in [0, m) by rejection (no modulo bias, platform independent).
std::size_t uniform_index(std::mt19937_64& g, std::size_t m) {
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % m;
  std::uint64_t v = 0;
  do v = g();
  while (v >= limit);
  return static_cast<std::size_t>(v % m);
}

void require_no_nan(std::span<const double> y) {
  for (std::size_t i = 0; i < y.size(); ++i)
    if (std::isnan(y[i]))
      throw io::InputError("surrogates need a series without gaps (NaN at sample " +
                           std::to_string(i) + ")");
}

}  // namespace

std::vector<double> phase_randomised_surrogate(std::span<const double> y, std::uint64_t seed) {
  require_no_nan(y);
  const std::size_t n = y.size();
  std::vector<Complex> z(y.begin(), y.end());
  std::vector<Complex> Y = dft(z);
  std::mt19937_64 g(seed);
  // Bins 1..ceil(n/2)-1 get random phases, their mirrors the conjugate; the mean (bin 0)
  // and, for even n, the Nyquist bin stay real and unchanged.
  for (std::size_t k = 1; 2 * k < n; ++k) {
    const double phi = 2 * std::numbers::pi * uniform01(g);
    const Complex v = std::polar(std::abs(Y[k]), phi);
    Y[k] = v;
    Y[n - k] = std::conj(v);
  }
  std::vector<Complex> t = dft(Y, true);
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = t[i].real();
  return out;
}

std::vector<double> block_shuffled_surrogate(std::span<const double> y, std::size_t block,
                                             std::uint64_t seed) {
  require_no_nan(y);
  if (block == 0) throw io::InputError("block length must be >= 1");
  const std::size_t n = y.size(), nb = (n + block - 1) / block;
  std::vector<std::size_t> order(nb);
  for (std::size_t i = 0; i < nb; ++i) order[i] = i;
  std::mt19937_64 g(seed);
  for (std::size_t i = nb; i > 1; --i) std::swap(order[i - 1], order[uniform_index(g, i)]);
  std::vector<double> out;
  out.reserve(n);
  for (std::size_t b : order) {
    const std::size_t lo = b * block, hi = std::min(n, lo + block);
    out.insert(out.end(), y.begin() + static_cast<std::ptrdiff_t>(lo),
               y.begin() + static_cast<std::ptrdiff_t>(hi));
  }
  return out;
}

namespace {
double max_abs_r(const LagCorrelation& c) {
  double m = 0;
  for (double r : c.r)
    if (!std::isnan(r)) m = std::max(m, std::abs(r));
  return m;
}
}  // namespace

SurrogateTest surrogate_test(std::span<const double> x, std::span<const double> y,
                             const LagCorrelationOptions& lags, const SurrogateOptions& opt) {
  if (opt.count == 0) throw io::InputError("surrogate count must be >= 1");
  SurrogateTest t;
  t.count = opt.count;
  t.observed = max_abs_r(lag_correlation(x, y, lags));
  const std::size_t block =
      opt.block > 0 ? opt.block
                    : std::max<std::size_t>(1, static_cast<std::size_t>(std::sqrt(static_cast<double>(y.size()))));
  std::vector<double> peaks(opt.count);
  std::size_t exceed = 0;
  for (std::size_t i = 0; i < opt.count; ++i) {
    common::poll_cancel();  // one surrogate's correlation between polls
    const std::uint64_t seed = opt.seed + i;
    const std::vector<double> s = opt.kind == SurrogateKind::phase
                                      ? phase_randomised_surrogate(y, seed)
                                      : block_shuffled_surrogate(y, block, seed);
    peaks[i] = max_abs_r(lag_correlation(x, s, lags));
    if (peaks[i] >= t.observed) ++exceed;
  }
  t.p_value = static_cast<double>(exceed + 1) / static_cast<double>(opt.count + 1);
  std::sort(peaks.begin(), peaks.end());
  // Type-1 (inverse empirical CDF) quantile: the smallest value with F >= level.
  const double pos = std::ceil(opt.level * static_cast<double>(opt.count));
  const std::size_t idx = std::min(opt.count - 1, static_cast<std::size_t>(std::max(1.0, pos)) - 1);
  t.band = peaks[idx];
  return t;
}

}  // namespace forcescape::correlate
