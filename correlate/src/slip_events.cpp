// Two-stage slip detection (see slip_events.hpp).
#include "forcescape/correlate/slip_events.hpp"

#include <cmath>
#include <string>

#include "forcescape/common/number_format.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::correlate {

SlipDetection detect_slip_events(std::span<const double> v, const SlipEventOptions& o,
                                 std::span<const double> time, double rate,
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

  SlipDetection d;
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

  auto t_of = [&](std::size_t i) { return time.empty() ? static_cast<double>(i) / rate : time[i]; };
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
    e.duration = t_of(e.end) - t_of(e.start);
    if (!position.empty()) {
      e.size = position[e.end] - position[e.start];
    } else {
      double s = 0;
      for (std::size_t k = e.start; k < e.end; ++k) s += 0.5 * (v[k] + v[k + 1]) * (t_of(k + 1) - t_of(k));
      e.size = s;
    }
    d.events.push_back(e);
  }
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
