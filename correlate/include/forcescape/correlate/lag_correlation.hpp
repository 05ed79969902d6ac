// Lag cross-correlation of two equally sampled series, the thesis' Eq. 3.1-3.2 in the
// convention of R's ccf(x, y):
//   c_xy(k) = (1/n) sum_t (x_t - mean x)(y_{t-k} - mean y)   (terms with t-k outside
//   the series omitted),  r_xy(k) = c_xy(k) / (s_x s_y),  s = sqrt(c(0)).
// Positive k pairs x with earlier y: y leads x by k samples.
// Missing values (NaN) are refused, or skipped exactly as R's na.action = na.pass does:
// means over the present values, each lag sums the complete pairs and divides by
// (pairs + |k|), s from each series' own present values, r clamped to [-1, 1].
// Two paths: the direct sum (cheap for few lags) and an FFT (zero-padded to a power of
// two >= n + K, so nothing wraps); they agree to ~1e-14.
#pragma once
#include <cstddef>
#include <span>
#include <vector>

namespace forcescape::correlate {

enum class CorrelationMethod { automatic, direct, fft };
enum class NanPolicy { refuse, skip };

struct LagCorrelationOptions {
  std::ptrdiff_t max_lag = 0;  // lags -max_lag..max_lag (clamped to n-1)
  CorrelationMethod method = CorrelationMethod::automatic;
  NanPolicy nan = NanPolicy::refuse;
};

struct LagCorrelation {
  std::ptrdiff_t max_lag = 0;  // lag of r[i] is i - max_lag
  std::size_t n = 0;           // series length (R's n.used)
  std::vector<double> r;
  CorrelationMethod method_used = CorrelationMethod::direct;

  std::ptrdiff_t lag(std::size_t i) const { return static_cast<std::ptrdiff_t>(i) - max_lag; }
  double at(std::ptrdiff_t k) const { return r[static_cast<std::size_t>(k + max_lag)]; }
};

// Throws io::InputError on unequal lengths, fewer than 2 samples, a negative lag, NaN
// under NanPolicy::refuse, or a constant series ("correlation undefined").
LagCorrelation lag_correlation(std::span<const double> x, std::span<const double> y,
                               const LagCorrelationOptions& options);

// The method `automatic` would pick for these sizes.
CorrelationMethod choose_method(std::size_t n, std::ptrdiff_t max_lag);

// The lag of largest |r| (ties: smaller |lag|, then the negative one).
struct CorrelationPeak {
  std::ptrdiff_t lag = 0;
  double r = 0;
};
CorrelationPeak correlation_peak(const LagCorrelation& c);

// R's white-noise band for one lag: qnorm((1 + level) / 2) / sqrt(n) (plot.acf's ci).
double white_noise_band(std::size_t n, double level = 0.95);
// The same band Bonferroni-corrected for testing all 2K+1 lags at once.
double white_noise_band_all_lags(std::size_t n, std::ptrdiff_t max_lag, double level = 0.95);

}  // namespace forcescape::correlate
