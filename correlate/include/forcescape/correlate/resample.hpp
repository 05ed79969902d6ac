// Putting two series on common times: camera frames and a force gauge run at different
// rates, start at different moments and sometimes skip a stamp. A series is resampled
// onto target times by interpolation (linear by default); target times outside the
// source's time range are dropped, never extrapolated, and the overlap actually used is
// reported so a caller can see how much of each record survived.
#pragma once
#include <cstddef>
#include <span>
#include <vector>

namespace forcescape::correlate {

enum class Interpolation { linear, nearest, previous };

struct Overlap {
  double begin = 0, end = 0;        // time range of the result
  std::size_t dropped_before = 0;   // target times before the source starts
  std::size_t dropped_after = 0;    // target times after it ends
};

struct Resampled {
  std::vector<double> t, v;
  Overlap overlap;
};

// src_t strictly increasing and finite (throws io::InputError naming the sample
// otherwise); target_t non-decreasing. NaN in src_v propagates to the samples it touches.
Resampled resample(std::span<const double> src_t, std::span<const double> src_v,
                   std::span<const double> target_t, Interpolation how = Interpolation::linear);

struct AlignOptions {
  double b_offset = 0;  // added to b's times first (a known clock offset)
  // rate > 0: both onto a uniform grid begin, begin + 1/rate, ... over the overlap;
  // rate == 0: b onto a's times inside the overlap.
  double rate = 0;
  Interpolation how = Interpolation::linear;
};

struct Aligned {
  std::vector<double> t, a, b;
  Overlap overlap;  // dropped_* count a's samples (or grid points) outside b's range
};

Aligned align(std::span<const double> a_t, std::span<const double> a_v,
              std::span<const double> b_t, std::span<const double> b_v,
              const AlignOptions& options = {});

}  // namespace forcescape::correlate
