// A minimal SVG scatter/line chart for docs/performance/*.svg: log or linear axes, one
// series per input, hollow markers for values that had to be moved to a floor (zero
// errors on a log axis), vertical reference lines (an anchor's time). Drawn with the
// primitives of svg_plot.hpp (tick labels, escaping); forcescape_plot links nothing but
// the standard library, so the benchmarks use it without HDF5.
#pragma once
#include <string>
#include <vector>

namespace forcescape::plot {

struct Series {
  std::string label;
  std::string color = "#1f77b4";
  std::vector<double> x, y;  // y <= 0 on a log axis: drawn hollow at the chart's zero floor
  bool line = true;          // join the points in the given order
  bool dashed = false;
  char marker = 'o';         // 'o' circle, 's' square, '^' triangle, 'd' diamond
};

struct VLine {
  double x = 0;
  std::string label, color = "#888";
};

struct Chart {
  std::string title, xlabel, ylabel;
  bool logx = false, logy = true;
  // Log y: values <= 0 are drawn at zero_floor (hollow, on a dashed line labelled "0");
  // 0 = the power of ten one decade below the smallest positive value.
  double zero_floor = 0;
  std::vector<Series> series;
  std::vector<VLine> vlines;
  int width = 760, height = 420;
};

// Renders the chart; returns the SVG document. The floor actually used is stored in
// *floor_used (0 when no value needed it).
std::string render_svg(const Chart& c, double* floor_used = nullptr);

// Writes render_svg(c) to path (creating the directory); returns false on I/O failure.
bool write_svg(const Chart& c, const std::string& path, double* floor_used = nullptr);

// A colour of a fixed qualitative palette (index modulo its size).
const char* palette(std::size_t i);

}  // namespace forcescape::plot
