// Moving-window correlation (the thesis' Eq. 5.8-5.10): Pearson's r between x and y
// over a window of w samples, evaluated every s samples, reported at the window centre
// t0. Window of centre t0: samples [t0 - floor(w/2), t0 - floor(w/2) + w). With a lag k
// the window pairs x_t with y_{t-k} (the lag_correlation convention). Windows that do
// not fit inside the series are reported as missing, never padded or shortened, and so
// are windows holding a gap (NaN) or a constant stretch (r undefined).
#pragma once
#include <cstddef>
#include <span>
#include <vector>

namespace forcescape::correlate {

struct MovingWindowOptions {
  std::size_t window = 0;       // w >= 2
  std::size_t step = 1;         // s >= 1
  std::size_t first_center = 0; // centres first_center, first_center + s, ... < n
  std::ptrdiff_t lag = 0;
};

enum class WindowStatus { ok, off_series, missing_values, constant };
const char* to_string(WindowStatus s);

struct WindowCorrelation {
  std::size_t center = 0;
  std::ptrdiff_t begin = 0, end = 0;  // x samples [begin, end); may lie outside the series
  WindowStatus status = WindowStatus::ok;
  double r = 0;  // NaN unless status == ok
};

// Throws io::InputError on unequal lengths, w < 2 or s == 0.
std::vector<WindowCorrelation> moving_correlation(std::span<const double> x,
                                                  std::span<const double> y,
                                                  const MovingWindowOptions& options);

// Pearson's r of two equal-length spans (two-pass); NaN if either is constant.
double pearson(std::span<const double> x, std::span<const double> y);

}  // namespace forcescape::correlate
