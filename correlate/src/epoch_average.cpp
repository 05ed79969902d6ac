// Superposed-epoch averages with reported exclusions (see epoch_average.hpp).
#include "forcescape/correlate/epoch_average.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "forcescape/io/error.hpp"

namespace forcescape::correlate {

const char* to_string(ExclusionReason r) {
  switch (r) {
    case ExclusionReason::off_start: return "off_start";
    case ExclusionReason::off_end: return "off_end";
    case ExclusionReason::into_previous: return "into_previous";
    case ExclusionReason::into_next: return "into_next";
    case ExclusionReason::missing_values: return "missing_values";
  }
  return "?";
}

EpochAverage epoch_average(std::span<const double> x, std::span<const EventSpan> ev,
                           const EpochOptions& o, std::span<const std::size_t> selected) {
  for (std::size_t i = 1; i < ev.size(); ++i)
    if (ev[i].start < ev[i - 1].start) throw io::InputError("events are not sorted by start");
  std::vector<std::size_t> all;
  if (selected.empty()) {
    for (std::size_t i = 0; i < ev.size(); ++i) all.push_back(i);
    selected = all;
  }
  const std::size_t len = o.before + o.after + 1;
  EpochAverage out;
  out.first_offset = -static_cast<std::ptrdiff_t>(o.before);
  for (std::size_t e : selected) {
    if (e >= ev.size()) throw io::InputError("event index out of range");
    const std::size_t s = ev[e].start;
    ExclusionReason why{};
    bool bad = true;
    if (s < o.before) {
      why = ExclusionReason::off_start;
    } else if (s + o.after >= x.size()) {
      why = ExclusionReason::off_end;
    } else if (o.exclude_into_previous && e > 0 && ev[e - 1].end > s - o.before) {
      why = ExclusionReason::into_previous;
    } else if (o.exclude_into_next && e + 1 < ev.size() && ev[e + 1].start <= s + o.after) {
      why = ExclusionReason::into_next;
    } else {
      bad = false;
      for (std::size_t j = 0; j < len && !bad; ++j) bad = std::isnan(x[s - o.before + j]);
      why = ExclusionReason::missing_values;
    }
    if (bad) {
      out.excluded.push_back({e, why});
      continue;
    }
    out.used.push_back(e);
  }
  // Two passes per offset (mean, then spread) keep the std accurate for large offsets.
  out.events_used = out.used.size();
  out.mean.assign(len, std::nan(""));
  out.std.assign(len, std::nan(""));
  out.sem.assign(len, std::nan(""));
  if (out.used.empty()) return out;
  const auto m = static_cast<double>(out.used.size());
  for (std::size_t j = 0; j < len; ++j) {
    long double s = 0;
    for (std::size_t e : out.used) s += x[ev[e].start - o.before + j];
    const double mean = static_cast<double>(s / static_cast<long double>(m));
    out.mean[j] = mean;
    if (out.used.size() < 2) continue;
    long double q = 0;
    for (std::size_t e : out.used) {
      const double d = x[ev[e].start - o.before + j] - mean;
      q += static_cast<long double>(d) * d;
    }
    out.std[j] = std::sqrt(static_cast<double>(q / static_cast<long double>(m - 1)));
    out.sem[j] = out.std[j] / std::sqrt(m);
  }
  return out;
}

std::vector<double> derivative(std::span<const double> x, double dt) {
  const std::size_t n = x.size();
  if (n < 2) throw io::InputError("derivative needs at least 2 samples");
  if (!(dt > 0)) throw io::InputError("sample spacing must be > 0");
  std::vector<double> d(n);
  d[0] = (x[1] - x[0]) / dt;
  d[n - 1] = (x[n - 1] - x[n - 2]) / dt;
  for (std::size_t i = 1; i + 1 < n; ++i) d[i] = (x[i + 1] - x[i - 1]) / (2 * dt);
  return d;
}

std::vector<int> bin_by_edges(std::span<const double> v, std::span<const double> edges) {
  if (edges.size() < 2) throw io::InputError("need at least two bin edges");
  for (std::size_t i = 1; i < edges.size(); ++i)
    if (!(edges[i] > edges[i - 1])) throw io::InputError("bin edges must increase");
  std::vector<int> g(v.size(), -1);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!(v[i] >= edges.front() && v[i] <= edges.back())) continue;
    auto it = std::upper_bound(edges.begin(), edges.end(), v[i]);
    auto k = static_cast<int>(it - edges.begin()) - 1;
    g[i] = std::min(k, static_cast<int>(edges.size()) - 2);
  }
  return g;
}

std::vector<double> quantile_edges(std::span<const double> v, std::size_t groups) {
  if (groups == 0 || v.empty()) throw io::InputError("need at least one group and one value");
  std::vector<double> s(v.begin(), v.end());
  std::sort(s.begin(), s.end());
  std::vector<double> e;
  for (std::size_t g = 0; g <= groups; ++g) {
    const double h = static_cast<double>(s.size() - 1) * static_cast<double>(g) / static_cast<double>(groups);
    const auto lo = static_cast<std::size_t>(std::floor(h));
    const std::size_t hi = std::min(lo + 1, s.size() - 1);
    e.push_back(s[lo] + (h - static_cast<double>(lo)) * (s[hi] - s[lo]));
  }
  // Ties can repeat an edge; nudge to keep them increasing so every value gets a group.
  for (std::size_t i = 1; i < e.size(); ++i)
    if (!(e[i] > e[i - 1])) e[i] = std::nextafter(e[i - 1], INFINITY);
  return e;
}

}  // namespace forcescape::correlate
