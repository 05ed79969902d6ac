// Moving-window correlation (see moving_correlation.hpp).
#include "forcescape/correlate/moving_correlation.hpp"

#include <cmath>
#include <string>

#include "forcescape/common/cancel.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::correlate {

const char* to_string(WindowStatus s) {
  switch (s) {
    case WindowStatus::ok: return "ok";
    case WindowStatus::off_series: return "off_series";
    case WindowStatus::missing_values: return "missing_values";
    case WindowStatus::constant: return "constant";
  }
  return "?";
}

double pearson(std::span<const double> x, std::span<const double> y) {
  const std::size_t n = x.size();
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = x[i] - mx, b = y[i] - my;
    sxy += a * b;
    sxx += a * a;
    syy += b * b;
  }
  if (!(sxx > 0) || !(syy > 0)) return std::nan("");
  const double r = sxy / (std::sqrt(sxx) * std::sqrt(syy));
  return r > 1 ? 1.0 : (r < -1 ? -1.0 : r);
}

std::vector<WindowCorrelation> moving_correlation(std::span<const double> x,
                                                  std::span<const double> y,
                                                  const MovingWindowOptions& o) {
  if (x.size() != y.size())
    throw io::InputError("series have unequal lengths (" + std::to_string(x.size()) + " and " +
                         std::to_string(y.size()) + ")");
  if (o.window < 2) throw io::InputError("window must be at least 2 samples");
  if (o.step == 0) throw io::InputError("step must be at least 1 sample");
  const auto n = static_cast<std::ptrdiff_t>(x.size());
  const auto w = static_cast<std::ptrdiff_t>(o.window);
  std::vector<WindowCorrelation> out;
  for (std::size_t c = o.first_center; c < x.size(); c += o.step) {
    common::poll_cancel();  // one window between polls
    WindowCorrelation wc;
    wc.center = c;
    wc.begin = static_cast<std::ptrdiff_t>(c) - w / 2;
    wc.end = wc.begin + w;
    wc.r = std::nan("");
    if (wc.begin < 0 || wc.end > n || wc.begin - o.lag < 0 || wc.end - o.lag > n) {
      wc.status = WindowStatus::off_series;
    } else {
      const auto xs = x.subspan(static_cast<std::size_t>(wc.begin), o.window);
      const auto ys = y.subspan(static_cast<std::size_t>(wc.begin - o.lag), o.window);
      bool gap = false;
      for (std::size_t i = 0; i < o.window && !gap; ++i) gap = std::isnan(xs[i]) || std::isnan(ys[i]);
      if (gap) {
        wc.status = WindowStatus::missing_values;
      } else {
        wc.r = pearson(xs, ys);
        if (std::isnan(wc.r)) wc.status = WindowStatus::constant;
      }
    }
    out.push_back(wc);
  }
  return out;
}

}  // namespace forcescape::correlate
