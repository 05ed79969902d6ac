// Resampling and alignment without extrapolation (see resample.hpp).
#include "forcescape/correlate/resample.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "forcescape/io/error.hpp"

namespace forcescape::correlate {

namespace {

void check_times(std::span<const double> t, std::span<const double> v, const char* what) {
  if (t.size() != v.size())
    throw io::InputError(std::string(what) + ": times and values have different lengths");
  if (t.empty()) throw io::InputError(std::string(what) + ": empty series");
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]))
      throw io::InputError(std::string(what) + ": time at sample " + std::to_string(i) + " is not finite");
    if (i > 0 && !(t[i] > t[i - 1]))
      throw io::InputError(std::string(what) + ": times not strictly increasing at sample " +
                           std::to_string(i));
  }
}

}  // namespace

Resampled resample(std::span<const double> st, std::span<const double> sv,
                   std::span<const double> tt, Interpolation how) {
  check_times(st, sv, "source");
  Resampled out;
  const double lo = st.front(), hi = st.back();
  std::size_t j = 0;  // st[j] <= t < st[j+1] for the current target
  for (std::size_t i = 0; i < tt.size(); ++i) {
    const double t = tt[i];
    if (i > 0 && t < tt[i - 1]) throw io::InputError("target times decrease at sample " + std::to_string(i));
    if (t < lo) {
      ++out.overlap.dropped_before;
      continue;
    }
    if (t > hi || std::isnan(t)) {
      ++out.overlap.dropped_after;
      continue;
    }
    while (j + 1 < st.size() && st[j + 1] <= t) ++j;
    double v = sv[j];
    if (j + 1 < st.size() && t > st[j]) {
      const double f = (t - st[j]) / (st[j + 1] - st[j]);
      switch (how) {
        case Interpolation::linear: v = sv[j] + f * (sv[j + 1] - sv[j]); break;
        case Interpolation::nearest: v = f <= 0.5 ? sv[j] : sv[j + 1]; break;
        case Interpolation::previous: break;
      }
    }
    out.t.push_back(t);
    out.v.push_back(v);
  }
  if (out.t.empty()) throw io::InputError("the series do not overlap in time");
  out.overlap.begin = out.t.front();
  out.overlap.end = out.t.back();
  return out;
}

Aligned align(std::span<const double> at, std::span<const double> av, std::span<const double> bt,
              std::span<const double> bv, const AlignOptions& o) {
  check_times(at, av, "a");
  std::vector<double> bts(bt.begin(), bt.end());
  for (double& t : bts) t += o.b_offset;
  check_times(bts, bv, "b");
  Aligned out;
  if (o.rate > 0) {
    const double lo = std::max(at.front(), bts.front()), hi = std::min(at.back(), bts.back());
    if (!(hi >= lo)) throw io::InputError("the series do not overlap in time");
    std::vector<double> grid;
    const double dt = 1.0 / o.rate;
    // i * dt from lo (not repeated addition) keeps the grid exact to the rounding level.
    // A grid past 10^9 points (times in the wrong unit, or one stray time) is refused before
    // the cast: a double past the size_t range is undefined behaviour, and the grid would
    // not fit in memory anyway.
    const double points = std::floor((hi - lo) * o.rate * (1 + 1e-12)) + 1;
    if (!(points <= 1e9))
      throw io::InputError("resampling at " + io::format_number(o.rate) + " Hz over the overlap [" +
                           io::format_number(lo) + ", " + io::format_number(hi) + "] gives " +
                           io::format_number(points) + " points, more than 10^9 (are the times in seconds?)");
    const auto count = static_cast<std::size_t>(points);
    for (std::size_t i = 0; i < count; ++i) grid.push_back(std::min(hi, lo + static_cast<double>(i) * dt));
    Resampled ra = resample(at, av, grid, o.how), rb = resample(bts, bv, grid, o.how);
    out.t = std::move(ra.t);
    out.a = std::move(ra.v);
    out.b = std::move(rb.v);
    out.overlap = {lo, out.t.back(), 0, 0};
    return out;
  }
  Resampled rb = resample(bts, bv, at, o.how);
  out.overlap = rb.overlap;
  out.t = std::move(rb.t);
  out.b = std::move(rb.v);
  const std::size_t first = rb.overlap.dropped_before;
  out.a.assign(av.begin() + static_cast<std::ptrdiff_t>(first),
               av.begin() + static_cast<std::ptrdiff_t>(first + out.t.size()));
  return out;
}

}  // namespace forcescape::correlate
