// Event-aligned (superposed-epoch) averages, the thesis' Ch. 4: any series averaged over
// a window of offsets [-A, B] samples around the event starts. An event is left out,
// and reported with the reason, when its window runs off either end of the series, runs
// back into the previous event (the window's pre-part overlaps that slip's samples), or
// holds a missing value. Derivatives are taken on the series first (central
// differences, one-sided at the ends), then averaged. Events can be split into groups
// by slip size, the previous-event rule still seeing every event.
#pragma once
#include <cstddef>
#include <span>
#include <vector>

namespace forcescape::correlate {

struct EventSpan {
  std::size_t start = 0, end = 0;  // samples [start, end) of the slip
};

struct EpochOptions {
  std::size_t before = 0, after = 0;  // A and B, in samples
  bool exclude_into_previous = true;
  bool exclude_into_next = false;  // also drop windows whose post-part reaches the next start
};

enum class ExclusionReason { off_start, off_end, into_previous, into_next, missing_values };
const char* to_string(ExclusionReason r);

struct EpochExclusion {
  std::size_t event = 0;  // index into the events given
  ExclusionReason reason = ExclusionReason::off_start;
};

struct EpochAverage {
  std::ptrdiff_t first_offset = 0;  // offset of element 0, = -A
  std::vector<double> mean, std, sem;  // std: sample (n - 1); NaN when fewer than 2 events
  std::size_t events_used = 0;
  std::vector<std::size_t> used;  // indices of the events averaged
  std::vector<EpochExclusion> excluded;
};

// events sorted by start. selected: which events to average (empty: all); exclusions
// are reported for selected events only.
EpochAverage epoch_average(std::span<const double> series, std::span<const EventSpan> events,
                           const EpochOptions& options,
                           std::span<const std::size_t> selected = {});

// Central-difference derivative d/dt with sample spacing dt (numpy.gradient's rule).
std::vector<double> derivative(std::span<const double> series, double dt);

// Group of each value by bin edges e_0 < e_1 < ... (group g: e_g <= v < e_{g+1}; the
// last edge is inclusive); values outside get group -1.
std::vector<int> bin_by_edges(std::span<const double> values, std::span<const double> edges);
// Edges splitting the values into `groups` equal-count groups (type-7 quantiles).
std::vector<double> quantile_edges(std::span<const double> values, std::size_t groups);

}  // namespace forcescape::correlate
