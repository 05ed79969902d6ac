// render_svg(Chart): what docs/performance/*.svg relies on. Counts of the drawn elements
// (one marker per finite point plus one in the legend, a polyline per joined series),
// the zero floor of a log axis (a decade below the smallest positive value, its points
// hollow), XML escaping of user text, and the same bytes for the same chart.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "forcescape/plot/svg_chart.hpp"

namespace forcescape::plot {
namespace {

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + what.size())) ++n;
  return n;
}

Chart one_series(std::vector<double> y, char marker = 'o') {
  Chart c;
  c.title = "run time against error";
  c.xlabel = "CPU s";
  c.ylabel = "relative error";
  Series s;
  s.label = "forcescape";
  s.marker = marker;
  for (std::size_t i = 0; i < y.size(); ++i) s.x.push_back(static_cast<double>(i + 1));
  s.y = std::move(y);
  c.series.push_back(s);
  return c;
}

TEST(SvgChart, LogAxisZerosSitHollowOnAFloorADecadeBelowTheSmallestValue) {
  double floor = -1;
  const std::string svg = render_svg(one_series({1e-3, 0, 1e-1, 10}), &floor);
  EXPECT_DOUBLE_EQ(floor, 1e-4);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u) << svg.substr(0, 80);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_EQ(count(svg, "<circle"), 5u);  // four points and the legend's
  EXPECT_EQ(count(svg, "fill='white' stroke='#1f77b4'"), 1u);  // the zero, hollow (the series' colour)
  EXPECT_EQ(count(svg, "<polyline"), 1u);
  // No value needed the floor: 0 reported.
  render_svg(one_series({1e-3, 1e-2}), &floor);
  EXPECT_EQ(floor, 0);
}

TEST(SvgChart, NonFinitePointsAreLeftOutAndMarkersHaveTheirShapes) {
  const std::string svg = render_svg(one_series({1, NAN, 3, INFINITY, 5}, 's'));
  // Squares: three points, the legend's, and the white background and the plot frame
  // are rects too; compare against the same chart with no point left out.
  const std::string all = render_svg(one_series({1, 2, 3, 4, 5}, 's'));
  EXPECT_EQ(count(all, "<rect") - count(svg, "<rect"), 2u);
  EXPECT_EQ(count(render_svg(one_series({1, 2, 3}, '^')), "<polygon"), 4u);
  EXPECT_EQ(count(render_svg(one_series({1, 2, 3}, 'd')), "<polygon"), 4u);
}

TEST(SvgChart, UserTextIsEscapedAndTheBytesAreStable) {
  Chart c = one_series({1, 2});
  c.title = "W2 < 1% & \"certified\"";
  c.series[0].label = "a<b>";
  VLine v;
  v.x = 1.5;
  v.label = "GUDHI & Hera";
  c.vlines.push_back(v);
  const std::string svg = render_svg(c);
  EXPECT_EQ(svg.find("W2 < 1%"), std::string::npos);
  EXPECT_NE(svg.find("W2 &lt; 1% &amp;"), std::string::npos);
  EXPECT_EQ(svg.find("a<b>"), std::string::npos);
  EXPECT_NE(svg.find("GUDHI &amp; Hera"), std::string::npos);
  EXPECT_EQ(svg, render_svg(c));
}

}  // namespace
}  // namespace forcescape::plot
