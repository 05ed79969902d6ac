// Minimal SVG charts for docs/performance (svg_chart.hpp).
#include "forcescape/plot/svg_chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "forcescape/plot/svg_plot.hpp"

namespace forcescape::plot {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string f2(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

struct Axis {
  bool log = false;
  double lo = 0, hi = 1;  // in data units
  double t(double v) const { return log ? std::log10(v) : v; }
  double frac(double v) const { return (t(v) - t(lo)) / (t(hi) - t(lo)); }
};

// Data range -> padded axis range.
Axis make_axis(bool log, double lo, double hi) {
  Axis a;
  a.log = log;
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = log ? 0.1 : 0, hi = log ? 10 : 1;
  if (log) {
    double l = std::log10(lo), h = std::log10(hi);
    if (h - l < 1) {  // at least one decade, centred
      const double m = 0.5 * (l + h);
      l = m - 0.5, h = m + 0.5;
    }
    const double pad = 0.04 * (h - l);
    a.lo = std::pow(10.0, l - pad);
    a.hi = std::pow(10.0, h + pad);
  } else {
    if (hi <= lo) lo -= 0.5, hi += 0.5;
    const double pad = 0.05 * (hi - lo);
    a.lo = lo - pad;
    a.hi = hi + pad;
  }
  return a;
}

// Ticks and their labels (SVG text content).
std::vector<std::pair<double, std::string>> ticks(const Axis& a) {
  std::vector<std::pair<double, std::string>> out;
  if (a.log) {
    const int l = static_cast<int>(std::ceil(std::log10(a.lo) - 1e-9));
    const int h = static_cast<int>(std::floor(std::log10(a.hi) + 1e-9));
    const int step = std::max(1, (h - l + 7) / 8);
    for (int k = l; k <= h; k += step) {
      const double v = std::pow(10.0, k);
      std::string s;
      if (k >= -2 && k <= 3) s = tick_label(v);
      else s = "10<tspan dy='-5' font-size='9'>" + std::to_string(k) + "</tspan>";
      out.emplace_back(v, s);
    }
    if (h - l < 2)  // few decades: 2 and 5 in between, plain labels
      for (int k = l - 1; k <= h; ++k)
        for (double m : {2.0, 5.0}) {
          const double v = m * std::pow(10.0, k);
          if (v >= a.lo && v <= a.hi) out.emplace_back(v, tick_label(v));
        }
    return out;
  }
  const double raw = (a.hi - a.lo) / 6;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if ((step = m * mag) >= raw) break;
  for (auto k = static_cast<long long>(std::ceil(a.lo / step)); static_cast<double>(k) * step <= a.hi; ++k)
    out.emplace_back(static_cast<double>(k) * step, tick_label(static_cast<double>(k) * step));
  return out;
}

void marker(std::ostringstream& s, char m, double x, double y, const std::string& color, bool hollow) {
  const std::string fill = hollow ? "fill='white' stroke='" + color + "' stroke-width='1.5'"
                                  : "fill='" + color + "' stroke='" + color + "' stroke-width='1'";
  const double r = 3.6;
  switch (m) {
    case 's':
      s << "<rect x='" << f2(x - r) << "' y='" << f2(y - r) << "' width='" << f2(2 * r) << "' height='"
        << f2(2 * r) << "' " << fill << "/>";
      break;
    case '^':
      s << "<polygon points='" << f2(x) << ',' << f2(y - r * 1.2) << ' ' << f2(x - r * 1.1) << ','
        << f2(y + r * 0.8) << ' ' << f2(x + r * 1.1) << ',' << f2(y + r * 0.8) << "' " << fill << "/>";
      break;
    case 'd':
      s << "<polygon points='" << f2(x) << ',' << f2(y - r * 1.3) << ' ' << f2(x + r) << ',' << f2(y) << ' '
        << f2(x) << ',' << f2(y + r * 1.3) << ' ' << f2(x - r) << ',' << f2(y) << "' " << fill << "/>";
      break;
    default:
      s << "<circle cx='" << f2(x) << "' cy='" << f2(y) << "' r='" << f2(r) << "' " << fill << "/>";
  }
}

// The plot area and its two axes.
struct ChartArea {
  double left = 74, top = 34, w = 0, h = 0;
  Axis ax, ay;
  double px(double x) const { return left + ax.frac(x) * w; }
  double py(double y) const { return top + h - ay.frac(y) * h; }
};

// Data ranges (finite points; a log x takes x > 0; vertical lines), and for a log y with
// zeros the floor they are drawn at (0 when there is none): the axes of the plot area.
ChartArea fit_area(const Chart& c, double& floor) {
  const double legend_w = 250, bottom = 52;
  ChartArea a;
  a.w = c.width - a.left - legend_w - 14, a.h = c.height - a.top - bottom;
  double xlo = kInf, xhi = -kInf, ylo = kInf, yhi = -kInf;
  bool zeros = false;
  for (const auto& s : c.series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      const double x = s.x[i], y = s.y[i];
      if (!std::isfinite(x) || !std::isfinite(y) || (c.logx && x <= 0)) continue;
      xlo = std::min(xlo, x), xhi = std::max(xhi, x);
      if (c.logy && y <= 0) {
        zeros = true;
        continue;
      }
      ylo = std::min(ylo, y), yhi = std::max(yhi, y);
    }
  for (const auto& v : c.vlines)
    if (std::isfinite(v.x) && (!c.logx || v.x > 0)) xlo = std::min(xlo, v.x), xhi = std::max(xhi, v.x);
  floor = 0;
  if (c.logy && zeros) {
    floor = c.zero_floor > 0 ? c.zero_floor
                             : (std::isfinite(ylo) ? std::pow(10.0, std::floor(std::log10(ylo)) - 1) : 1e-6);
    ylo = std::min(ylo, floor);
    yhi = std::max(yhi, floor);
  }
  a.ax = make_axis(c.logx, xlo, xhi), a.ay = make_axis(c.logy, ylo, yhi);
  return a;
}

// The title, the frame, the grid and tick labels, the axis labels.
void draw_chart_axes(std::ostringstream& s, const Chart& c, const ChartArea& a) {
  const double left = a.left, top = a.top, w = a.w, h = a.h;
  s << "<text x='" << f2(left + w / 2) << "' y='20' font-size='13' font-weight='bold' text-anchor='middle'>"
    << xml_escape(c.title) << "</text>\n";
  s << "<rect x='" << f2(left) << "' y='" << f2(top) << "' width='" << f2(w) << "' height='" << f2(h)
    << "' fill='white' stroke='#444'/>\n";
  for (const auto& [v, lab] : ticks(a.ax)) {
    const double x = a.px(v);
    s << "<line x1='" << f2(x) << "' y1='" << f2(top) << "' x2='" << f2(x) << "' y2='" << f2(top + h)
      << "' stroke='#e6e6e6'/><text x='" << f2(x) << "' y='" << f2(top + h + 15)
      << "' text-anchor='middle'>" << lab << "</text>\n";
  }
  for (const auto& [v, lab] : ticks(a.ay)) {
    const double y = a.py(v);
    s << "<line x1='" << f2(left) << "' y1='" << f2(y) << "' x2='" << f2(left + w) << "' y2='" << f2(y)
      << "' stroke='#e6e6e6'/><text x='" << f2(left - 6) << "' y='" << f2(y + 4)
      << "' text-anchor='end'>" << lab << "</text>\n";
  }
  s << "<text x='" << f2(left + w / 2) << "' y='" << c.height - 12 << "' font-size='12' text-anchor='middle'>"
    << xml_escape(c.xlabel) << (c.logx ? " (log scale)" : "") << "</text>\n";
  s << "<text x='16' y='" << f2(top + h / 2) << "' font-size='12' text-anchor='middle' transform='rotate(-90 16 "
    << f2(top + h / 2) << ")'>" << xml_escape(c.ylabel) << (c.logy ? " (log scale)" : "") << "</text>\n";
}

// Inside the clip: the zero floor's line, the vertical lines, each series (a polyline,
// then its markers; zeros of a log y hollow at the floor).
void draw_chart_data(std::ostringstream& s, const Chart& c, const ChartArea& a, double floor) {
  const double left = a.left, top = a.top, w = a.w, h = a.h;
  s << "<clipPath id='plotarea'><rect x='" << f2(left - 6) << "' y='" << f2(top - 6) << "' width='"
    << f2(w + 12) << "' height='" << f2(h + 12) << "'/></clipPath>\n<g clip-path='url(#plotarea)'>\n";
  if (floor > 0) {
    const double y = a.py(floor);
    s << "<line x1='" << f2(left) << "' y1='" << f2(y) << "' x2='" << f2(left + w) << "' y2='" << f2(y)
      << "' stroke='#999' stroke-dasharray='2,3'/><text x='" << f2(left + 4) << "' y='" << f2(y - 4)
      << "' fill='#666' font-size='10'>error 0 (drawn hollow at " << tick_label(floor) << ")</text>\n";
  }
  for (const auto& v : c.vlines) {
    if (!std::isfinite(v.x) || (c.logx && v.x <= 0)) continue;
    const double x = a.px(v.x);
    s << "<line x1='" << f2(x) << "' y1='" << f2(top) << "' x2='" << f2(x) << "' y2='" << f2(top + h)
      << "' stroke='" << v.color << "' stroke-dasharray='6,4' stroke-width='1.3'/>\n";
  }
  for (const auto& se : c.series) {
    std::vector<std::pair<double, double>> pts;
    std::vector<bool> hollow;
    for (std::size_t i = 0; i < se.x.size() && i < se.y.size(); ++i) {
      double x = se.x[i], y = se.y[i];
      if (!std::isfinite(x) || !std::isfinite(y) || (c.logx && x <= 0)) continue;
      const bool z = c.logy && y <= 0;
      if (z) y = floor;
      pts.emplace_back(a.px(x), a.py(y));
      hollow.push_back(z);
    }
    if (se.line && pts.size() > 1) {
      s << "<polyline fill='none' stroke='" << se.color << "' stroke-width='1.4'"
        << (se.dashed ? " stroke-dasharray='5,3'" : "") << " points='";
      for (const auto& [x, y] : pts) s << f2(x) << ',' << f2(y) << ' ';
      s << "'/>\n";
    }
    for (std::size_t i = 0; i < pts.size(); ++i) marker(s, se.marker, pts[i].first, pts[i].second, se.color, hollow[i]);
    s << '\n';
  }
  s << "</g>\n";
}

// A legend label at (lx + 28, ly), wrapped at ~34 characters; ly moves past it.
void legend_text(std::ostringstream& s, double lx, double& ly, const std::string& t) {
  std::string rest = t;
  while (!rest.empty()) {
    std::size_t cut = rest.size();
    if (cut > 34) {
      cut = rest.rfind(' ', 34);
      if (cut == std::string::npos || cut == 0) cut = 34;
    }
    s << "<text x='" << f2(lx + 28) << "' y='" << f2(ly + 4) << "'>" << xml_escape(rest.substr(0, cut)) << "</text>\n";
    rest = rest.substr(std::min(rest.size(), cut + (cut < rest.size() && rest[cut] == ' ' ? 1 : 0)));
    ly += 14;
  }
  ly += 3;
}

// Legend (right of the plot): each series, then each vertical line.
void draw_chart_legend(std::ostringstream& s, const Chart& c, const ChartArea& a) {
  double ly = a.top + 8;
  const double lx = a.left + a.w + 16;
  for (const auto& se : c.series) {
    if (se.line)
      s << "<line x1='" << f2(lx) << "' y1='" << f2(ly) << "' x2='" << f2(lx + 22) << "' y2='" << f2(ly)
        << "' stroke='" << se.color << "' stroke-width='1.4'" << (se.dashed ? " stroke-dasharray='5,3'" : "")
        << "/>";
    marker(s, se.marker, lx + 11, ly, se.color, false);
    legend_text(s, lx, ly, se.label);
  }
  for (const auto& v : c.vlines) {
    s << "<line x1='" << f2(lx) << "' y1='" << f2(ly) << "' x2='" << f2(lx + 22) << "' y2='" << f2(ly)
      << "' stroke='" << v.color << "' stroke-dasharray='6,4' stroke-width='1.3'/>";
    legend_text(s, lx, ly, v.label);
  }
}

}  // namespace

const char* palette(std::size_t i) {
  static const char* k[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                            "#8c564b", "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"};
  return k[i % (sizeof k / sizeof k[0])];
}

std::string render_svg(const Chart& c, double* floor_used) {
  double floor = 0;
  const ChartArea a = fit_area(c, floor);
  if (floor_used) *floor_used = floor;
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << c.width << "' height='" << c.height
    << "' viewBox='0 0 " << c.width << ' ' << c.height << "' font-family='sans-serif' font-size='11'>\n";
  s << "<rect width='100%' height='100%' fill='white'/>\n";
  draw_chart_axes(s, c, a);
  draw_chart_data(s, c, a, floor);
  draw_chart_legend(s, c, a);
  s << "</svg>\n";
  return s.str();
}

bool write_svg(const Chart& c, const std::string& path, double* floor_used) {
  const auto dir = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);
  std::ofstream f(path);
  f << render_svg(c, floor_used);
  return static_cast<bool>(f);
}

}  // namespace forcescape::plot
