// Small inline-SVG plots for the HTML report: line plots (NaN breaks a line), scatter
// plots, shaded bands, reference lines, and an image with axes (heat maps). No
// JavaScript, no external resources: every plot is one self-contained <svg> element.
// The SVG primitives here (ticks, tick labels, escaping, colour maps) are the ones every
// chart of the project uses; svg_chart.hpp (log-scale charts of docs/performance) is
// drawn with them.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace forcescape::plot {

struct PlotLine {
  std::vector<double> x, y;
  std::string label;
  std::string color = "#1f77b4";
  bool dashed = false;
  bool markers = false;    // draw points instead of a line (scatter)
  bool stems = false;      // vertical stems from y = 0 (correlation against lag)
  double width = 1.5;
};

struct PlotBand {          // shaded region between lo(x) and hi(x)
  std::vector<double> x, lo, hi;
  std::string color = "#1f77b4";
  double opacity = 0.18;
  std::string label;
};

struct RefLine {           // horizontal (vertical = false) or vertical line at `at`
  double at = 0;
  bool vertical = false;
  std::string color = "#888";
  bool dashed = true;
  std::string label;
};

struct Plot {
  std::string id = "plot";   // unique within a page (names the clip path)
  int width = 640, height = 260;
  std::string title, xlabel, ylabel;
  std::vector<PlotLine> lines;
  std::vector<PlotBand> bands;
  std::vector<RefLine> refs;
  std::optional<double> xmin, xmax, ymin, ymax;  // default: data range (+ 5% margin in y)
  bool equal_axes = false;   // persistence diagrams: same range on both axes + diagonal
  bool legend = true;
};

std::string render_svg(const Plot& plot);

// An image (e.g. a heat map already encoded as a base64 PNG) in a plot frame with
// axes spanning [x0, x1] x [y0, y1] (y0 at the top), plus a colour bar from lo to hi.
struct ImagePlot {
  int width = 520, height = 460;
  std::string title, xlabel, ylabel, png_base64;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  double lo = 0, hi = 1;     // colour bar range
  std::string colorbar_label;
};
std::string render_svg(const ImagePlot& plot);

// The viridis colour map at t in [0, 1] (matplotlib's, 9 anchors interpolated).
void viridis(double t, unsigned char rgb[3]);

// "Nice" tick positions covering [lo, hi] (about `target` of them).
std::vector<double> nice_ticks(double lo, double hi, int target = 6);
// Short tick label: %.4g, with "-0" printed as "0".
std::string tick_label(double v);
// Escapes & < > " for HTML/SVG text.
std::string xml_escape(const std::string& s);

}  // namespace forcescape::plot
