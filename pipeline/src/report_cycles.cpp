// Representative cycles in the report (report_cycles.hpp). Reads only the preview frame's
// rows of /cycles/dimD (offsets), so the section costs the same on a 30,000-frame store.
#include "report_cycles.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <sstream>
#include <vector>

#include "forcescape/pipeline/png.hpp"
#include "forcescape/pipeline/run_description.hpp"
#include "forcescape/pipeline/store.hpp"
#include "forcescape/pipeline/store_layout.hpp"
#include "forcescape/plot/svg_plot.hpp"

namespace forcescape::pipeline {
namespace {

constexpr const char* kColour[] = {"#ffeb3b", "#00e5ff", "#ff4081", "#76ff03", "#ff9100", "#e040fb", "#40c4ff", "#ffffff"};

std::string num(double v) {
  if (!std::isfinite(v)) return "–";
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

struct Rows {  // one frame's rows of /cycles/dimD
  std::vector<std::vector<std::int64_t>> cols;  // point, then the cell's columns
};
Rows frame_rows(const Store& s, const std::string& g, const std::vector<std::string>& names, std::int64_t frame) {
  Rows r;
  const auto off = s.read_range<std::int64_t>(g + "/offsets", static_cast<std::uint64_t>(frame), 2);
  const auto a = static_cast<std::uint64_t>(off[0]), n = static_cast<std::uint64_t>(off[1] - off[0]);
  for (const auto& c : names) r.cols.push_back(s.read_range<std::int64_t>(g + "/" + c, a, n));
  return r;
}

// The outline of a pixel set: the sides shared with a pixel outside it, as one SVG path
// (a bitmap of the frame, not a set: a cluster may be most of a megapixel frame).
std::string outline(const std::vector<std::pair<std::int64_t, std::int64_t>>& px, std::int64_t w, std::int64_t h) {
  std::vector<char> in(static_cast<std::size_t>(w * h), 0);
  for (const auto& [x, y] : px)
    if (x >= 0 && y >= 0 && x < w && y < h) in[static_cast<std::size_t>(x + w * y)] = 1;
  auto at = [&](std::int64_t x, std::int64_t y) { return x >= 0 && y >= 0 && x < w && y < h && in[static_cast<std::size_t>(x + w * y)]; };
  std::ostringstream o;
  for (const auto& [x, y] : px) {
    if (!at(x, y - 1)) o << 'M' << x << ' ' << y << "h1";
    if (!at(x, y + 1)) o << 'M' << x << ' ' << y + 1 << "h1";
    if (!at(x - 1, y)) o << 'M' << x << ' ' << y << "v1";
    if (!at(x + 1, y)) o << 'M' << x + 1 << ' ' << y << "v1";
  }
  return o.str();
}

// The frame whose classes are shown (the preview frame, drawn on it; DEM: frame 0,
// listed), and its diagram.
struct CycleFrame {
  bool dem = false, drawn = false;
  std::int64_t frame = 0, fw = 0, fh = 0;
  double shift = 0;  // edges between pixel centres (4-connectivity)
  topology::Diagram dg;
};

// One dim's classes: a table row each and, for images, its outline (dim 0) or boundary
// edges (dim 1) in the SVG overlay; colour: the palette index, carried across dims.
void list_dim_classes(const Store& s, const CycleFrame& cf, int dim, int& colour, std::ostringstream& svg,
                      std::ostringstream& table) {
  const auto& [dem, drawn, frame, fw, fh, shift, dg] = cf;
  const std::string g = "/cycles/dim" + std::to_string(dim);
  if (!s.exists(g)) return;
  const std::vector<std::string> names = dem        ? std::vector<std::string>{"point", "u", "v"}
                                         : dim == 0 ? std::vector<std::string>{"point", "x", "y", "length"}
                                                    : std::vector<std::string>{"point", "x", "y", "axis"};
  const Rows r = frame_rows(s, g, names, frame);
  const auto pts = dg.of_dim(dim);
  for (std::size_t a = 0; a < r.cols[0].size();) {
    std::size_t b = a;
    while (b < r.cols[0].size() && r.cols[0][b] == r.cols[0][a]) ++b;
    const auto point = static_cast<std::size_t>(r.cols[0][a]);
    const char* c = kColour[colour++ % 8];
    std::size_t contacts = 0, particles = 0;
    if (dem) {
      for (std::size_t k = a; k < b; ++k) (r.cols[2][k] < 0 ? particles : contacts) += 1;
    } else if (dim == 0) {
      std::vector<std::pair<std::int64_t, std::int64_t>> px;
      for (std::size_t k = a; k < b; ++k)
        for (std::int64_t i = 0; i < r.cols[3][k]; ++i) px.emplace_back(r.cols[1][k] + i, r.cols[2][k]);
      svg << "<path d='" << outline(px, fw, fh) << "' stroke='" << c << "' stroke-width='0.6' fill='none'/>";
    } else {
      svg << "<path d='";
      for (std::size_t k = a; k < b; ++k)
        svg << 'M' << num(static_cast<double>(r.cols[1][k]) + shift) << ' ' << num(static_cast<double>(r.cols[2][k]) + shift)
            << (r.cols[3][k] == 0 ? "h1" : "v1");
      svg << "' stroke='" << c << "' stroke-width='1' fill='none' stroke-linecap='square'/>";
    }
    table << "<tr><td>" << dim << "</td><td>" << point << "</td><td>"
          << (point < pts.size() ? num(pts[point].birth) : "?") << "</td><td>"
          << (point < pts.size() ? num(pts[point].death) + (pts[point].essential ? " (essential)" : "") : "?")
          << "</td><td>";
    if (dem)
      table << contacts << "</td><td>" << particles;
    else
    {
      std::int64_t cells = 0;
      for (std::size_t k = a; k < b; ++k) cells += dim == 0 ? r.cols[3][k] : 1;
      table << cells << (dim == 0 ? " pixels" : " edges");
    }
    table << "</td><td style='background:" << c << "'></td></tr>";
    a = b;
  }
}

// The preview frame, dimmed, with the classes' overlay (empty if its size is not the
// frames').
std::string drawn_card(const Store& s, const CycleFrame& cf, const std::string& overlay, const std::string& k) {
  const std::int64_t frame = cf.frame;
  const auto shape = s.shape("/previews/processed");
  const auto w = s.attr_int("/frames", "width"), h = s.attr_int("/frames", "height");
  if (shape.size() == 2 && static_cast<std::int64_t>(shape[1]) == w && static_cast<std::int64_t>(shape[0]) == h) {
    auto px = s.read<std::uint8_t>("/previews/processed");
    for (auto& v : px) v = static_cast<std::uint8_t>(v * 0.55);  // dimmed so the cycles read
    const double disp_h = 420.0 * static_cast<double>(h) / static_cast<double>(w);
    std::ostringstream o;
    o << "<svg xmlns='http://www.w3.org/2000/svg' width='420' height='" << num(disp_h) << "' viewBox='0 0 " << w << ' '
      << h << "'><image width='" << w << "' height='" << h
      << "' style='image-rendering:pixelated' href='data:image/png;base64," << base64(encode_png(px, w, h, 1)) << "'/>"
      << overlay << "</svg>";
    return "<div class='card'>" + o.str() + "<p>Frame " + std::to_string(frame) +
           " (the preview frame, after preprocessing): the " + k +
           " most persistent classes of each dim. dim 0: the outline of the cluster just before it merges; dim 1: "
           "the boundary of the hole that its death fills (docs/representatives.md).</p></div>\n";
  }
  return "";
}

}  // namespace

std::string cycles_section(const Store& s, const RunDescription* d) {
  if (!s.exists("/cycles") || frames_done(s) == 0) return "";
  CycleFrame cf;
  auto& [dem, drawn, frame, fw, fh, shift, dg] = cf;
  dem = s.exists("/cycles/dim0/u") || s.exists("/cycles/dim1/u");
  drawn = !dem && s.exists("/previews/processed") && s.has_attr("/frames", "width");
  frame = drawn ? s.attr_int("/previews", "frame") : 0;
  dg = read_frame_diagram(s, frame);
  shift = (d && d->frames && d->frames->connectivity == 4) ? 0.5 : 0;  // edges between pixel centres
  fw = drawn ? s.attr_int("/frames", "width") : 0;
  fh = drawn ? s.attr_int("/frames", "height") : 0;

  std::ostringstream svg, table;
  table << "<table><tr><th>dim</th><th>class</th><th>birth</th><th>death</th><th>"
        << (dem ? "contacts</th><th>particles" : "cells") << "</th><th>colour</th></tr>";
  int colour = 0;
  for (int dim : {0, 1}) list_dim_classes(s, cf, dim, colour, svg, table);
  table << "</table>";

  std::string out = "<h2>Representative cycles</h2>\n<div class='row'>\n";
  const std::string k = s.has_attr("/cycles/dim0", "classes") ? std::to_string(s.attr_int("/cycles/dim0", "classes"))
                        : s.has_attr("/cycles/dim1", "classes") ? std::to_string(s.attr_int("/cycles/dim1", "classes"))
                                                                : "?";
  if (drawn) out += drawn_card(s, cf, svg.str(), k);
  out += "<div class='card'>" + table.str() + "<p>Frame " + std::to_string(frame) +
         ": the stored classes (/cycles/dimD; class = the point's row in the frame's /diagrams/dimD)." +
         (dem ? " DEM runs store no positions, so the loops are listed, not drawn." : "") + "</p></div>\n";
  return out + "</div>\n";
}

}  // namespace forcescape::pipeline
