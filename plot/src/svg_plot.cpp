// Inline-SVG plotting for the report (svg_plot.hpp).
#include "forcescape/plot/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace forcescape::plot {

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string tick_label(double v) {
  if (std::abs(v) < 1e-300) v = 0;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> out;
  if (!std::isfinite(lo) || !std::isfinite(hi)) return out;
  if (hi <= lo) return {lo};
  const double raw = (hi - lo) / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  // Ticks as integer multiples of the step (no accumulated rounding); 1, 2.5 or 5 times
  // a power of ten are written with few digits by tick_label.
  const auto k0 = static_cast<long long>(std::ceil(lo / step - 1e-9));
  const auto k1 = static_cast<long long>(std::floor(hi / step + 1e-9));
  for (long long k = k0; k <= k1; ++k) out.push_back(static_cast<double>(k) * step);
  return out;
}

void viridis(double t, unsigned char rgb[3]) {
  static constexpr double kAnchors[9][3] = {
      {0.267, 0.005, 0.329}, {0.283, 0.141, 0.458}, {0.254, 0.265, 0.530},
      {0.207, 0.372, 0.553}, {0.164, 0.471, 0.558}, {0.128, 0.567, 0.551},
      {0.135, 0.659, 0.518}, {0.478, 0.821, 0.318}, {0.993, 0.906, 0.144}};
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.0, 1.0) * 8;
  const int i = std::min(static_cast<int>(t), 7);
  const double f = t - i;
  for (int c = 0; c < 3; ++c) {
    const double v = kAnchors[i][c] * (1 - f) + kAnchors[i + 1][c] * f;
    rgb[c] = static_cast<unsigned char>(std::lround(v * 255));
  }
}

namespace {

struct Frame {
  double left = 62, right = 16, top = 28, bottom = 42;
  double w = 0, h = 0;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  double px(double x) const { return left + (x - x0) / (x1 - x0) * w; }
  double py(double y) const { return top + h - (y - y0) / (y1 - y0) * h; }
};

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

void extend(double v, double& lo, double& hi) {
  if (!std::isfinite(v)) return;
  lo = std::min(lo, v);
  hi = std::max(hi, v);
}

void axes(std::ostringstream& s, const Frame& f, const std::string& title, const std::string& xl,
          const std::string& yl, int width, int height) {
  s << "<rect x='" << num(f.left) << "' y='" << num(f.top) << "' width='" << num(f.w)
    << "' height='" << num(f.h) << "' fill='white' stroke='#444' stroke-width='1'/>\n";
  for (double t : nice_ticks(f.x0, f.x1)) {
    const double x = f.px(t);
    s << "<line x1='" << num(x) << "' y1='" << num(f.top) << "' x2='" << num(x) << "' y2='"
      << num(f.top + f.h) << "' stroke='#eee'/>";
    s << "<text x='" << num(x) << "' y='" << num(f.top + f.h + 14)
      << "' font-size='11' text-anchor='middle'>" << tick_label(t) << "</text>\n";
  }
  for (double t : nice_ticks(f.y0, f.y1, 5)) {
    const double y = f.py(t);
    s << "<line x1='" << num(f.left) << "' y1='" << num(y) << "' x2='" << num(f.left + f.w)
      << "' y2='" << num(y) << "' stroke='#eee'/>";
    s << "<text x='" << num(f.left - 5) << "' y='" << num(y + 4)
      << "' font-size='11' text-anchor='end'>" << tick_label(t) << "</text>\n";
  }
  s << "<text x='" << width / 2 << "' y='17' font-size='13' font-weight='bold' "
    << "text-anchor='middle'>" << xml_escape(title) << "</text>\n";
  s << "<text x='" << num(f.left + f.w / 2) << "' y='" << height - 6
    << "' font-size='12' text-anchor='middle'>" << xml_escape(xl) << "</text>\n";
  s << "<text x='14' y='" << num(f.top + f.h / 2) << "' font-size='12' text-anchor='middle' "
    << "transform='rotate(-90 14 " << num(f.top + f.h / 2) << ")'>" << xml_escape(yl)
    << "</text>\n";
}

// The data's ranges (finite values; stems reach 0; bands; reference lines), made
// non-empty, equal for equal axes, with a 5% margin in y; the explicit limits win.
Frame fit_frame(const Plot& p) {
  Frame f;
  f.w = p.width - f.left - f.right;
  f.h = p.height - f.top - f.bottom;
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  for (const auto& l : p.lines)
    for (std::size_t i = 0; i < l.x.size() && i < l.y.size(); ++i) {
      if (!std::isfinite(l.y[i])) continue;
      extend(l.x[i], xlo, xhi);
      extend(l.y[i], ylo, yhi);
      if (l.stems) extend(0.0, ylo, yhi);
    }
  for (const auto& b : p.bands)
    for (std::size_t i = 0; i < b.x.size(); ++i) {
      extend(b.x[i], xlo, xhi);
      extend(b.lo[i], ylo, yhi);
      extend(b.hi[i], ylo, yhi);
    }
  for (const auto& r : p.refs) {
    if (r.vertical) extend(r.at, xlo, xhi);
    else extend(r.at, ylo, yhi);
  }
  if (!std::isfinite(xlo)) { xlo = 0; xhi = 1; }
  if (!std::isfinite(ylo)) { ylo = 0; yhi = 1; }
  if (p.equal_axes) {
    xlo = ylo = std::min(xlo, ylo);
    xhi = yhi = std::max(xhi, yhi);
  }
  if (xhi <= xlo) { xlo -= 0.5; xhi += 0.5; }
  if (yhi <= ylo) { ylo -= 0.5; yhi += 0.5; }
  const double ym = 0.05 * (yhi - ylo);
  f.x0 = p.xmin.value_or(xlo);
  f.x1 = p.xmax.value_or(p.equal_axes ? xhi + ym : xhi);
  f.y0 = p.ymin.value_or(ylo - ym);
  f.y1 = p.ymax.value_or(yhi + ym);
  if (p.equal_axes) {
    f.x0 = f.y0;
    f.x1 = f.y1;
  }
  return f;
}

void draw_bands(std::ostringstream& s, const Frame& f, const std::vector<PlotBand>& bands) {
  for (const auto& b : bands) {
    s << "<polygon fill='" << b.color << "' fill-opacity='" << b.opacity << "' stroke='none' points='";
    for (std::size_t i = 0; i < b.x.size(); ++i) s << num(f.px(b.x[i])) << ',' << num(f.py(b.hi[i])) << ' ';
    for (std::size_t i = b.x.size(); i-- > 0;) s << num(f.px(b.x[i])) << ',' << num(f.py(b.lo[i])) << ' ';
    s << "'/>\n";
  }
}

void draw_refs(std::ostringstream& s, const Frame& f, const std::vector<RefLine>& refs) {
  for (const auto& r : refs) {
    const std::string dash = r.dashed ? " stroke-dasharray='5,4'" : "";
    if (r.vertical)
      s << "<line x1='" << num(f.px(r.at)) << "' y1='" << num(f.top) << "' x2='" << num(f.px(r.at))
        << "' y2='" << num(f.top + f.h) << "' stroke='" << r.color << "'" << dash << "/>\n";
    else
      s << "<line x1='" << num(f.left) << "' y1='" << num(f.py(r.at)) << "' x2='"
        << num(f.left + f.w) << "' y2='" << num(f.py(r.at)) << "' stroke='" << r.color << "'"
        << dash << "/>\n";
  }
}

// One line: markers, stems, or a path broken at non-finite points.
void draw_line(std::ostringstream& s, const Frame& f, const PlotLine& l) {
  const std::size_t n = std::min(l.x.size(), l.y.size());
  if (l.markers) {
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(l.y[i]) && std::isfinite(l.x[i]))
        s << "<circle cx='" << num(f.px(l.x[i])) << "' cy='" << num(f.py(l.y[i]))
          << "' r='2.6' fill='" << l.color << "' fill-opacity='0.75'/>";
    s << '\n';
    return;
  }
  if (l.stems) {
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(l.y[i]))
        s << "<line x1='" << num(f.px(l.x[i])) << "' y1='" << num(f.py(0)) << "' x2='"
          << num(f.px(l.x[i])) << "' y2='" << num(f.py(l.y[i])) << "' stroke='" << l.color
          << "' stroke-width='" << l.width << "'/>";
    s << '\n';
    return;
  }
  std::string d;
  bool pen = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(l.y[i]) || !std::isfinite(l.x[i])) {
      pen = false;
      continue;
    }
    d += pen ? 'L' : 'M';
    d += num(f.px(l.x[i]));
    d += ',';
    d += num(f.py(l.y[i]));
    pen = true;
  }
  s << "<path d='" << d << "' fill='none' stroke='" << l.color << "' stroke-width='" << l.width
    << "'" << (l.dashed ? " stroke-dasharray='6,4'" : "") << "/>\n";
}

// The labelled lines, bands and reference lines, top right (bottom right for equal axes).
void draw_legend(std::ostringstream& s, const Frame& f, const Plot& p) {
  double y = f.top + 14;
  if (p.equal_axes) {  // persistence diagrams: the corner below the diagonal is empty
    int entries = 0;
    for (const auto& l : p.lines) entries += !l.label.empty();
    for (const auto& b : p.bands) entries += !b.label.empty();
    for (const auto& r : p.refs) entries += !r.label.empty();
    y = f.top + f.h - 15.0 * entries + 6;
  }
  const double x = f.left + f.w - 8;
  for (const auto& l : p.lines) {
    if (l.label.empty()) continue;
    s << "<rect x='" << num(x - 12) << "' y='" << num(y - 8) << "' width='10' height='10' fill='"
      << l.color << "'/><text x='" << num(x - 16) << "' y='" << num(y + 1)
      << "' font-size='11' text-anchor='end'>" << xml_escape(l.label) << "</text>\n";
    y += 15;
  }
  for (const auto& b : p.bands) {
    if (b.label.empty()) continue;
    s << "<rect x='" << num(x - 12) << "' y='" << num(y - 8) << "' width='10' height='10' fill='"
      << b.color << "' fill-opacity='" << std::max(b.opacity, 0.3) << "'/><text x='"
      << num(x - 16) << "' y='" << num(y + 1) << "' font-size='11' text-anchor='end'>"
      << xml_escape(b.label) << "</text>\n";
    y += 15;
  }
  for (const auto& r : p.refs) {
    if (r.label.empty()) continue;
    s << "<line x1='" << num(x - 12) << "' y1='" << num(y - 3) << "' x2='" << num(x - 2)
      << "' y2='" << num(y - 3) << "' stroke='" << r.color << "' stroke-dasharray='3,2'/><text x='"
      << num(x - 16) << "' y='" << num(y + 1) << "' font-size='11' text-anchor='end'>"
      << xml_escape(r.label) << "</text>\n";
    y += 15;
  }
}

}  // namespace

// The frame fitted to the data, the axes, then inside the clip: the diagonal (equal
// axes), bands, reference lines, lines; the legend.
std::string render_svg(const Plot& p) {
  const Frame f = fit_frame(p);
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << p.width << "' height='" << p.height
    << "' viewBox='0 0 " << p.width << ' ' << p.height << "' font-family='sans-serif'>\n";
  axes(s, f, p.title, p.xlabel, p.ylabel, p.width, p.height);
  const std::string clip = "clip-" + p.id;
  s << "<clipPath id='" << clip << "'><rect x='" << num(f.left) << "' y='" << num(f.top)
    << "' width='" << num(f.w) << "' height='" << num(f.h) << "'/></clipPath>\n";
  s << "<g clip-path='url(#" << clip << ")'>\n";
  if (p.equal_axes)
    s << "<line x1='" << num(f.px(f.x0)) << "' y1='" << num(f.py(f.x0)) << "' x2='"
      << num(f.px(f.x1)) << "' y2='" << num(f.py(f.x1)) << "' stroke='#999'/>\n";
  draw_bands(s, f, p.bands);
  draw_refs(s, f, p.refs);
  for (const auto& l : p.lines) draw_line(s, f, l);
  s << "</g>\n";
  if (p.legend) draw_legend(s, f, p);
  s << "</svg>\n";
  return s.str();
}

std::string render_svg(const ImagePlot& p) {
  Frame f;
  f.right = 90;
  f.w = p.width - f.left - f.right;
  f.h = p.height - f.top - f.bottom;
  f.x0 = p.x0;
  f.x1 = p.x1;
  f.y0 = p.y1;  // image row 0 at the top: y axis runs down
  f.y1 = p.y0;
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << p.width << "' height='" << p.height
    << "' viewBox='0 0 " << p.width << ' ' << p.height << "' font-family='sans-serif'>\n";
  // Axes with y increasing downwards: draw ticks by hand.
  s << "<image x='" << num(f.left) << "' y='" << num(f.top) << "' width='" << num(f.w)
    << "' height='" << num(f.h) << "' preserveAspectRatio='none' style='image-rendering:pixelated' "
    << "href='data:image/png;base64," << p.png_base64 << "'/>\n";
  s << "<rect x='" << num(f.left) << "' y='" << num(f.top) << "' width='" << num(f.w)
    << "' height='" << num(f.h) << "' fill='none' stroke='#444'/>\n";
  for (double t : nice_ticks(std::min(p.x0, p.x1), std::max(p.x0, p.x1))) {
    const double x = f.left + (t - p.x0) / (p.x1 - p.x0) * f.w;
    s << "<text x='" << num(x) << "' y='" << num(f.top + f.h + 14)
      << "' font-size='11' text-anchor='middle'>" << tick_label(t) << "</text>";
  }
  for (double t : nice_ticks(std::min(p.y0, p.y1), std::max(p.y0, p.y1))) {
    const double y = f.top + (t - p.y0) / (p.y1 - p.y0) * f.h;
    s << "<text x='" << num(f.left - 5) << "' y='" << num(y + 4)
      << "' font-size='11' text-anchor='end'>" << tick_label(t) << "</text>";
  }
  s << "<text x='" << p.width / 2 << "' y='17' font-size='13' font-weight='bold' "
    << "text-anchor='middle'>" << xml_escape(p.title) << "</text>\n";
  s << "<text x='" << num(f.left + f.w / 2) << "' y='" << p.height - 6
    << "' font-size='12' text-anchor='middle'>" << xml_escape(p.xlabel) << "</text>\n";
  s << "<text x='14' y='" << num(f.top + f.h / 2) << "' font-size='12' text-anchor='middle' "
    << "transform='rotate(-90 14 " << num(f.top + f.h / 2) << ")'>" << xml_escape(p.ylabel)
    << "</text>\n";
  // Colour bar.
  const double bx = f.left + f.w + 16, bw = 16;
  const int steps = 64;
  for (int i = 0; i < steps; ++i) {
    unsigned char c[3];
    viridis(1.0 - (i + 0.5) / steps, c);
    char col[8];
    std::snprintf(col, sizeof col, "#%02x%02x%02x", c[0], c[1], c[2]);
    s << "<rect x='" << num(bx) << "' y='" << num(f.top + f.h * i / steps) << "' width='" << bw
      << "' height='" << num(f.h / steps + 0.5) << "' fill='" << col << "'/>";
  }
  s << "\n<rect x='" << num(bx) << "' y='" << num(f.top) << "' width='" << bw << "' height='"
    << num(f.h) << "' fill='none' stroke='#444'/>\n";
  for (double t : nice_ticks(p.lo, p.hi, 5)) {
    if (p.hi <= p.lo) break;
    const double y = f.top + f.h * (1 - (t - p.lo) / (p.hi - p.lo));
    s << "<text x='" << num(bx + bw + 4) << "' y='" << num(y + 4) << "' font-size='11'>"
      << tick_label(t) << "</text>";
  }
  s << "<text x='" << num(bx + bw / 2) << "' y='" << num(f.top - 6)
    << "' font-size='11' text-anchor='middle'>" << xml_escape(p.colorbar_label) << "</text>\n";
  s << "</svg>\n";
  return s.str();
}

}  // namespace forcescape::plot
