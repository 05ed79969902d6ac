// Two-stage slip detection (see slip_events.hpp).
#include "forcescape/correlate/slip_events.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "forcescape/common/number_format.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::correlate {

namespace {

void check_slip_inputs(std::span<const double> v, std::span<const double> time, double rate,
                       std::span<const double> position) {
  const std::size_t n = v.size();
  if (n < 3) throw io::InputError("velocity series too short for slip detection");
  if (!time.empty() && time.size() != n) throw io::InputError("time and velocity lengths differ");
  if (!position.empty() && position.size() != n)
    throw io::InputError("position and velocity lengths differ");
  if (time.empty() && !(rate > 0)) throw io::InputError("sample rate must be > 0");
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i]))
      throw io::InputError("velocity at sample " + std::to_string(i) + " is missing or not finite");
}

// 1. The coarse threshold (given, or the mean velocity) and the stick samples below it:
// their mean and standard deviation, and the start threshold mean + std.
void stick_statistics(std::span<const double> v, const SlipEventOptions& o, SlipDetection& d) {
  const std::size_t n = v.size();
  if (o.coarse_threshold) {
    d.coarse_threshold = *o.coarse_threshold;
  } else {
    long double s = 0;
    for (double x : v) s += x;
    d.coarse_threshold = static_cast<double>(s / static_cast<long double>(n));
  }
  long double sum = 0;
  for (double x : v)
    if (x <= d.coarse_threshold) {
      sum += x;
      ++d.stick_samples;
    }
  if (d.stick_samples < 2)
    throw io::InputError("fewer than 2 stick samples below the coarse threshold");
  d.stick_mean = static_cast<double>(sum / static_cast<long double>(d.stick_samples));
  long double ss = 0;
  for (double x : v)
    if (x <= d.coarse_threshold) ss += static_cast<long double>(x - d.stick_mean) * (x - d.stick_mean);
  d.stick_std = std::sqrt(static_cast<double>(ss / static_cast<long double>(d.stick_samples - 1)));
  d.start_threshold = d.stick_mean + d.stick_std;
}

// The sample times and the wall's travel, and an event's duration, size and excess.
struct SlipClock {
  std::span<const double> v, time, position;
  double rate;
  double coarse_threshold;
  double t_of(std::size_t i) const { return time.empty() ? static_cast<double>(i) / rate : time[i]; }
  // Travel of the wall from sample a to b: the position column, or the trapezoidal
  // integral of v dt.
  double travel(std::size_t a, std::size_t b) const {
    if (!position.empty()) return position[b] - position[a];
    double s = 0;
    for (std::size_t k = a; k < b; ++k) s += 0.5 * (v[k] + v[k + 1]) * (t_of(k + 1) - t_of(k));
    return s;
  }
  void finish(SlipEvent& e) const {
    e.duration = t_of(e.end) - t_of(e.start);
    e.size = travel(e.start, e.end);
    e.excess = e.size - coarse_threshold * e.duration;
  }
};

// 2. Candidates: runs above the start threshold that cross the coarse one and last at
// least min_samples.
std::vector<SlipEvent> find_candidates(std::span<const double> v, const SlipEventOptions& o,
                                       const SlipDetection& d, const SlipClock& clock) {
  const std::size_t n = v.size();
  std::vector<SlipEvent> cand;
  std::size_t i = 0;
  while (i < n) {
    if (!(v[i] > d.start_threshold)) {
      ++i;
      continue;
    }
    SlipEvent e;
    e.start = i;
    e.peak = i;
    bool coarse = false;
    while (i < n && v[i] > d.start_threshold) {
      coarse = coarse || v[i] > d.coarse_threshold;
      if (v[i] > v[e.peak]) e.peak = i;
      ++i;
    }
    e.truncated = i == n || e.start == 0;
    e.end = i == n ? n - 1 : i;
    e.peak_velocity = v[e.peak];
    if (!coarse || e.end - e.start < o.min_samples) continue;
    clock.finish(e);
    cand.push_back(e);
  }
  return cand;
}

// 3. Merge a candidate into its predecessor when the drive regains little in the gap.
std::vector<SlipEvent> merge_candidates(const std::vector<SlipEvent>& cand, const SlipEventOptions& o,
                                        const SlipClock& clock, SlipDetection& d) {
  std::vector<SlipEvent> merged;
  for (const SlipEvent& e : cand) {
    if (!merged.empty() && o.merge_fraction > 0) {
      SlipEvent& p = merged.back();
      const double smaller = std::min(p.excess, e.excess);
      const double regained =
          d.coarse_threshold * (clock.t_of(e.start) - clock.t_of(p.end)) - clock.travel(p.end, e.start);
      if (smaller > 0 && regained < o.merge_fraction * smaller) {
        p.end = e.end;
        p.truncated = p.truncated || e.truncated;
        if (e.peak_velocity > p.peak_velocity) p.peak = e.peak, p.peak_velocity = e.peak_velocity;
        clock.finish(p);
        ++d.merged;
        continue;
      }
    }
    merged.push_back(e);
  }
  return merged;
}

// 4. and 5.: a slip unloads the drive, by at least a fraction of the largest slip.
void keep_unloading_slips(const std::vector<SlipEvent>& merged, const SlipEventOptions& o, SlipDetection& d) {
  double largest = 0;
  for (const SlipEvent& e : merged) largest = std::max(largest, e.excess);
  for (const SlipEvent& e : merged) {
    if (!(e.excess > 0)) {
      ++d.not_unloading;
    } else if (e.excess < o.min_size_fraction * largest) {
      ++d.too_small;
    } else {
      d.events.push_back(e);
    }
  }
}

}  // namespace

SlipDetection detect_slip_events(std::span<const double> v, const SlipEventOptions& o,
                                 std::span<const double> time, double rate,
                                 std::span<const double> position) {
  check_slip_inputs(v, time, rate, position);
  SlipDetection d;
  stick_statistics(v, o, d);
  const SlipClock clock{v, time, position, rate, d.coarse_threshold};
  std::vector<SlipEvent> cand = find_candidates(v, o, d, clock);
  d.candidates = cand.size();
  if (o.raw) {
    d.events = std::move(cand);
    return d;
  }
  keep_unloading_slips(merge_candidates(cand, o, clock, d), o, d);
  return d;
}

const char* slip_event_header() noexcept {
  return "event,start,end,peak,start_time,end_time,duration,size,peak_velocity,truncated";
}

void append_slip_event_row(std::string& out, std::size_t index, const SlipEvent& e, double start_time,
                           double end_time) {
  auto num = [&out](double x) {
    out += common::format_or_empty(x);
    out += ',';
  };
  auto count = [&out](std::size_t x) {
    common::append_int(out, static_cast<std::int64_t>(x));
    out += ',';
  };
  count(index);
  count(e.start);
  count(e.end);
  count(e.peak);
  num(start_time);
  num(end_time);
  num(e.duration);
  num(e.size);
  num(e.peak_velocity);
  out += e.truncated ? "1\n" : "0\n";
}

}  // namespace forcescape::correlate
