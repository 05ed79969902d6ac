// The report's "where and which" section (report_where.hpp): what /changes/dimD and
// /tracks/dimD hold (docs/tracks.md), drawn. Every per-frame dataset is read in blocks
// of frames, so a 30,000-frame store is reported in bounded memory.
//
// Hot spots: per frame pair, the cost-weighted centroid of the sparse map
// (sum c_i x_i / sum c_i, likewise y) and the centre of the raster's costliest block
// (the first in raster order on ties), with that block's share of the pair's cost.
#include "report_where.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "forcescape/pipeline/png.hpp"
#include "forcescape/pipeline/store.hpp"
#include "forcescape/pipeline/store_layout.hpp"
#include "forcescape/plot/svg_plot.hpp"

namespace forcescape::pipeline {

using namespace forcescape::plot;

namespace {

constexpr std::int64_t kBlockFrames = 512;  // frames read at a time
constexpr const char* kRank[] = {"#ffeb3b", "#00e5ff", "#ff4081", "#76ff03", "#ff9100", "#e040fb", "#ffffff", "#40c4ff"};

std::string num(double v, int digits = 4) {
  if (!std::isfinite(v)) return "–";
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

std::string card(const std::string& inner, const std::string& caption) {
  return "<div class='card'>" + inner + "<p>" + caption + "</p></div>\n";
}

struct Backdrop {  // the report's preview frame after preprocessing: the computed geometry
  std::int64_t width = 0, height = 0, frame = -1;
  std::string png64;
};

Backdrop backdrop(const Store& s) {
  Backdrop b;
  if (!s.exists("/previews/processed") || !s.has_attr("/frames", "width")) return b;
  const auto shape = s.shape("/previews/processed");
  const auto w = s.attr_int("/frames", "width"), h = s.attr_int("/frames", "height");
  if (shape.size() != 2 || static_cast<std::int64_t>(shape[1]) != w || static_cast<std::int64_t>(shape[0]) != h)
    return b;
  const auto px = s.read<std::uint8_t>("/previews/processed");
  std::vector<std::uint8_t> dim(px.size());  // dimmed so the overlay reads
  for (std::size_t i = 0; i < px.size(); ++i) dim[i] = static_cast<std::uint8_t>(px[i] * 0.6);
  b.width = w;
  b.height = h;
  b.frame = s.attr_int("/previews", "frame");
  b.png64 = base64(encode_png(dim, w, h, 1));
  return b;
}

// An SVG in frame pixels (x right, y down) over the backdrop; `inner` is drawn on top.
std::string over_frame(const Backdrop& b, const std::string& inner) {
  const double disp_w = 420, disp_h = 420.0 * static_cast<double>(b.height) / static_cast<double>(b.width);
  std::ostringstream o;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << disp_w << "' height='" << num(disp_h, 6)
    << "' viewBox='0 0 " << b.width << " " << b.height << "'>"
    << "<image width='" << b.width << "' height='" << b.height
    << "' style='image-rendering:pixelated' href='data:image/png;base64," << b.png64 << "'/>" << inner << "</svg>";
  return o.str();
}

struct PairStats {
  double mass = 0, cx = std::numeric_limits<double>::quiet_NaN(), cy = cx;
  std::int64_t top_block = -1;
  double top_cost = 0;
};

// Per frame of [k0, k0 + n): the map's statistics, from the sparse rows and the raster.
std::vector<PairStats> pair_stats(const Store& s, const std::string& g, std::int64_t k0, std::int64_t n,
                                  std::int64_t cells) {
  std::vector<PairStats> out(static_cast<std::size_t>(n));
  const auto off = s.read_range<std::int64_t>(g + "/offsets", static_cast<std::uint64_t>(k0), static_cast<std::uint64_t>(n + 1));
  const auto a = static_cast<std::uint64_t>(off.front()), cnt = static_cast<std::uint64_t>(off.back() - off.front());
  const auto x = s.read_range<std::int64_t>(g + "/x", a, cnt), y = s.read_range<std::int64_t>(g + "/y", a, cnt);
  const auto c = s.read_range<double>(g + "/cost", a, cnt);
  const auto ras = s.read_range<double>(g + "/raster", static_cast<std::uint64_t>(k0 * cells),
                                        static_cast<std::uint64_t>(n * cells));
  for (std::int64_t i = 0; i < n; ++i) {
    auto& p = out[static_cast<std::size_t>(i)];
    double sx = 0, sy = 0;
    for (auto r = off[static_cast<std::size_t>(i)] - off.front(); r < off[static_cast<std::size_t>(i) + 1] - off.front(); ++r) {
      const auto k = static_cast<std::size_t>(r);
      p.mass += c[k];
      sx += c[k] * static_cast<double>(x[k]);
      sy += c[k] * static_cast<double>(y[k]);
    }
    if (p.mass > 0) {
      p.cx = sx / p.mass;
      p.cy = sy / p.mass;
    }
    for (std::int64_t b = 0; b < cells; ++b) {
      const double v = ras[static_cast<std::size_t>(i * cells + b)];
      if (std::isfinite(v) && v > p.top_cost) {
        p.top_cost = v;
        p.top_block = b;
      }
    }
  }
  return out;
}

// A change map's raster geometry and the distance's name.
struct MapGeometry {
  std::int64_t nx = 0, ny = 0, block = 0, cells = 0;
  std::string wq;  // W_q^q in HTML
};

// Frame k's change map against the frame before, over the backdrop (or black).
std::string change_map_card(const Store& s, const std::string& g, const MapGeometry& geo, std::int64_t k,
                            const Backdrop& bd, const std::vector<double>& times) {
  const auto& [nx, ny, block, cells, wq] = geo;
  const auto st = pair_stats(s, g, k, 1, cells)[0];
  const auto off = s.read_range<std::int64_t>(g + "/offsets", static_cast<std::uint64_t>(k), 2);
  const auto a = static_cast<std::uint64_t>(off[0]), cnt = static_cast<std::uint64_t>(off[1] - off[0]);
  const auto x = s.read_range<std::int64_t>(g + "/x", a, cnt), y = s.read_range<std::int64_t>(g + "/y", a, cnt);
  const auto c = s.read_range<double>(g + "/cost", a, cnt);
  const auto ras = s.read_range<double>(g + "/raster", static_cast<std::uint64_t>(k * cells), static_cast<std::uint64_t>(cells));
  std::ostringstream svg;
  for (std::int64_t b = 0; b < cells; ++b) {
    const double v = ras[static_cast<std::size_t>(b)];
    if (!(v > 0) || !(st.top_cost > 0)) continue;
    svg << "<rect x='" << (b % nx) * block << "' y='" << (b / nx) * block << "' width='" << block << "' height='"
        << block << "' fill='#d62728' fill-opacity='" << num(0.15 + 0.7 * v / st.top_cost, 3) << "'/>";
  }
  std::vector<std::size_t> order(c.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t l, std::size_t r) { return c[l] > c[r]; });
  const double rr = std::max(1.5, static_cast<double>(std::max(nx * block, ny * block)) / 90.0);
  for (std::size_t i = 0; i < std::min<std::size_t>(5, order.size()); ++i)
    svg << "<circle cx='" << static_cast<double>(x[order[i]]) + 0.5 << "' cy='" << static_cast<double>(y[order[i]]) + 0.5 << "' r='" << num(rr, 3)
        << "' fill='none' stroke='#ffeb3b' stroke-width='" << num(rr / 3, 3) << "'/>";
  if (st.mass > 0)
    svg << "<path d='M" << num(st.cx - 2 * rr, 6) << " " << num(st.cy + 0.5, 6) << "h" << num(4 * rr + 1, 6) << "M"
        << num(st.cx + 0.5, 6) << " " << num(st.cy - 2 * rr, 6) << "v" << num(4 * rr + 1, 6)
        << "' stroke='#00e5ff' stroke-width='" << num(rr / 2, 3) << "'/>";
  Backdrop b = bd;
  if (b.width == 0) {  // no preview of this geometry: the map alone, on black
    b.width = nx * block;
    b.height = ny * block;
    b.png64 = base64(encode_png(std::vector<std::uint8_t>(static_cast<std::size_t>(b.width * b.height), 0),
                                b.width, b.height, 1));
  }
  std::string caption = "Frame " + std::to_string(k) + " (t = " + num(times[static_cast<std::size_t>(k)]) +
                        " s) against the frame before: " + wq + " = " + num(st.mass);
  if (st.top_block >= 0)
    caption += "; the costliest " + std::to_string(block) + "-pixel block (red, darkest) holds " +
               num(100 * st.top_cost / st.mass, 3) + "% of it";
  caption += ". Yellow circles: the 5 costliest pixels; cyan cross: the cost-weighted centroid. ";
  caption += bd.width == 0 ? std::string("No frame preview in this store: on black.")
                           : "Backdrop: frame " + std::to_string(bd.frame) + " (the report's preview frame, processed)" +
                                 (bd.frame == k ? "." : "; the map is frame " + std::to_string(k) + "'s.");
  return card(over_frame(b, svg.str()), caption);
}

// The hot spots over time: centroid and costliest block per pair, and that block's share.
std::string hot_spot_plots(const Store& s, const std::string& g, int dim, const MapGeometry& geo, std::int64_t n,
                           const std::vector<double>& times) {
  const auto& [nx, ny, block, cells, wq] = geo;
  std::string out;
  PlotLine cx, cy, bx, by, share;
  for (std::int64_t k0 = 0; k0 < n; k0 += kBlockFrames) {
    const auto m = std::min(kBlockFrames, n - k0);
    const auto st = pair_stats(s, g, k0, m, cells);
    for (std::int64_t i = 0; i < m; ++i) {
      const auto& p = st[static_cast<std::size_t>(i)];
      if (!(p.mass > 0)) continue;
      const double t = times[static_cast<std::size_t>(k0 + i)];
      cx.x.push_back(t);
      cx.y.push_back(p.cx);
      cy.x.push_back(t);
      cy.y.push_back(p.cy);
      if (p.top_block >= 0) {
        bx.x.push_back(t);
        bx.y.push_back((static_cast<double>(p.top_block % nx) + 0.5) * static_cast<double>(block));
        by.x.push_back(t);
        by.y.push_back((static_cast<double>(p.top_block / nx) + 0.5) * static_cast<double>(block));
        share.x.push_back(t);
        share.y.push_back(p.top_cost / p.mass);
      }
    }
  }
  if (!cx.x.empty()) {
    for (auto [axis, c, b] : {std::tuple{"x", &cx, &bx}, std::tuple{"y", &cy, &by}}) {
      Plot p;
      p.id = std::string("hot-") + axis + std::to_string(dim);
      p.width = 640;
      p.height = 220;
      p.title = std::string("hot spot ") + axis + ", dim " + std::to_string(dim);
      p.xlabel = "time (s)";
      p.ylabel = std::string(axis) + " (pixels)";
      c->color = "#1f77b4";
      c->label = "cost-weighted centroid";
      c->width = 1.2;
      b->color = "#d62728";
      b->markers = true;
      b->label = "costliest block's centre";
      p.lines = {*c, *b};
      out += card(render_svg(p), "");
    }
    Plot p;
    p.id = "hot-share" + std::to_string(dim);
    p.width = 640;
    p.height = 220;
    p.title = "share of the costliest block, dim " + std::to_string(dim);
    p.xlabel = "time (s)";
    p.ylabel = "share of the pair's cost";
    p.ymin = 0;
    p.ymax = 1;
    share.color = "#2ca02c";
    share.markers = true;
    share.label = "";
    p.legend = false;
    p.lines = {share};
    out += card(render_svg(p), "Near 1: the change of that pair sits in one block; near 1/" +
                                   std::to_string(cells) + ": spread over the frame.");
  }
  return out;
}

std::string changes_part(const Store& s, const std::vector<std::int64_t>& frames, const Backdrop& bd) {
  const std::int64_t n = frames_done(s);
  if (n == 0) return "";
  auto times = s.read<double>("/frames/time");
  std::string out;
  for (int dim = 0; dim <= 2; ++dim) {
    const std::string g = "/changes/dim" + std::to_string(dim);
    if (!s.exists(g + "/raster") || !s.has_attr(g, "nx")) continue;
    MapGeometry geo;
    auto& [nx, ny, block, cells, wq] = geo;
    nx = s.attr_int(g, "nx");
    ny = s.attr_int(g, "ny");
    block = s.attr_int(g, "block");
    const double q = s.attr_double(g, "q");
    cells = nx * ny;
    wq = "W<sub>" + num(q) + "</sub><sup>" + num(q) + "</sup>";
    out += "<h3>Change maps, dim " + std::to_string(dim) + "</h3>\n<div class='row'>\n";
    // The chosen frames' maps over the frame, and the preview frame's (the exact backdrop).
    std::vector<std::int64_t> shown = frames;
    if (bd.frame >= 0) shown.push_back(bd.frame);
    std::sort(shown.begin(), shown.end());
    shown.erase(std::unique(shown.begin(), shown.end()), shown.end());
    for (auto k : shown) {
      if (k <= 0 || k >= n) continue;
      out += change_map_card(s, g, geo, k, bd, times);
    }
    out += hot_spot_plots(s, g, dim, geo, n, times);
    out += "</div>\n";
  }
  return out.empty() ? "" : out + "<p class='sub'>Each pair's " + "optimal matching cost put on the pixels where its points are born and die "
                              "(docs/distances.md); hot spots are drawn for pairs with a non-zero map.</p>\n";
}

struct TrackRow {
  std::int64_t row = 0, id = 0, first = 0, last = 0;
  std::int64_t frames() const { return last - first + 1; }
};

constexpr std::int64_t kTrackRows = 1 << 16;  // track summaries read at a time

// Longer-lived first (ties: lower id first).
bool longer(const TrackRow& a, const TrackRow& b) {
  return a.frames() != b.frames() ? a.frames() > b.frames() : a.id < b.id;
}

// Lifetimes (streamed) into hist, and the 10 longest-lived tracks.
std::vector<TrackRow> longest_tracks(const Store& s, const std::string& g, std::int64_t total,
                                     std::map<std::int64_t, std::int64_t>& hist) {
  constexpr std::int64_t kRows = kTrackRows;
  std::vector<TrackRow> top;
  for (std::int64_t r0 = 0; r0 < total; r0 += kRows) {
    const auto m = static_cast<std::uint64_t>(std::min(kRows, total - r0));
    const auto id = s.read_range<std::int64_t>(g + "/id", static_cast<std::uint64_t>(r0), m);
    const auto first = s.read_range<std::int64_t>(g + "/first", static_cast<std::uint64_t>(r0), m);
    const auto last = s.read_range<std::int64_t>(g + "/last", static_cast<std::uint64_t>(r0), m);
    for (std::size_t i = 0; i < m; ++i) {
      const TrackRow t{r0 + static_cast<std::int64_t>(i), id[i], first[i], last[i]};
      ++hist[t.frames()];
      top.push_back(t);
      if (top.size() > 64) {
        std::sort(top.begin(), top.end(), longer);
        top.resize(10);
      }
    }
  }
  std::sort(top.begin(), top.end(), longer);
  if (top.size() > 10) top.resize(10);
  return top;
}

// The histogram of track lifetimes (log10 counts).
std::string lifetime_plot(int dim, std::int64_t total, const std::map<std::int64_t, std::int64_t>& hist) {
  Plot p;
  p.id = "track-life" + std::to_string(dim);
  p.width = 640;
  p.height = 260;
  p.title = "track lifetimes, dim " + std::to_string(dim) + " (" + std::to_string(total) + " tracks)";
  p.xlabel = "lifetime (frames)";
  p.ylabel = "tracks (log10)";
  PlotLine l;
  for (auto [f, c] : hist) {
    l.x.push_back(static_cast<double>(f));
    l.y.push_back(std::log10(static_cast<double>(c)));
  }
  l.markers = true;
  l.color = "#9467bd";
  p.legend = false;
  p.lines = {l};
  return card(render_svg(p), "How many frames the classes live, followed by the optimal matching of consecutive "
                             "frames (docs/tracks.md). Most points of real frames live one frame.");
}

// The longest-lived tracks, with their peak frame's point.
std::string longest_table(const Store& s, const std::string& g, const std::vector<TrackRow>& top, std::int64_t width) {
  std::string table = "<table><tr><th>track</th><th>first</th><th>last</th><th>frames</th><th>peak frame</th>"
                      "<th>birth</th><th>death</th><th class='l'>born at</th></tr>\n";
  for (const auto& t : top) {
    const auto r = static_cast<std::uint64_t>(t.row);
    const auto pf = s.read_range<std::int64_t>(g + "/peak_frame", r, 1)[0];
    const auto pb = s.read_range<double>(g + "/peak_birth", r, 1)[0];
    const auto pd = s.read_range<double>(g + "/peak_death", r, 1)[0];
    const auto cell = s.read_range<std::int64_t>(g + "/peak_birth_cell", r, 1)[0];
    std::string where = cell < 0 ? "–"
                        : width > 0 ? "(" + std::to_string(cell % width) + ", " + std::to_string(cell / width) + ")"
                                    : "contact " + std::to_string(cell);
    table += "<tr><td>" + std::to_string(t.id) + "</td><td>" + std::to_string(t.first) + "</td><td>" +
             std::to_string(t.last) + "</td><td>" + std::to_string(t.frames()) + "</td><td>" + std::to_string(pf) +
             "</td><td>" + num(pb) + "</td><td>" + num(pd) + "</td><td class='l'>" + where + "</td></tr>\n";
  }
  return card(table + "</table>", "The longest-lived tracks; the peak frame is where the class is most persistent, "
                                  "with its birth, death and birth pixel (images) or contact (DEM) there.");
}

// The longest-lived classes alive on the preview frame, drawn on it.
std::string alive_on_preview(const Store& s, const std::string& g, int dim, std::int64_t total, const Backdrop& bd) {
  constexpr std::int64_t kRows = kTrackRows;
  std::string out;
  const auto off = s.read_range<std::int64_t>(diagram_group(dim) + "/offsets", static_cast<std::uint64_t>(bd.frame), 2);
  const auto a = static_cast<std::uint64_t>(off[0]), cnt = static_cast<std::uint64_t>(off[1] - off[0]);
  const auto ids = s.read_range<std::int64_t>(g + "/track", a, cnt);
  const auto bc = s.read_range<std::int64_t>(diagram_group(dim) + "/birth_cell", a, cnt);
  const auto dc = s.read_range<std::int64_t>(diagram_group(dim) + "/death_cell", a, cnt);
  const std::set<std::int64_t> alive(ids.begin(), ids.end());
  std::map<std::int64_t, TrackRow> life;
  for (std::int64_t r0 = 0; r0 < total && life.size() < alive.size(); r0 += kRows) {
    const auto m = static_cast<std::uint64_t>(std::min(kRows, total - r0));
    const auto id = s.read_range<std::int64_t>(g + "/id", static_cast<std::uint64_t>(r0), m);
    const auto first = s.read_range<std::int64_t>(g + "/first", static_cast<std::uint64_t>(r0), m);
    const auto last = s.read_range<std::int64_t>(g + "/last", static_cast<std::uint64_t>(r0), m);
    for (std::size_t i = 0; i < m; ++i)
      if (alive.count(id[i])) life[id[i]] = {r0 + static_cast<std::int64_t>(i), id[i], first[i], last[i]};
  }
  std::vector<std::pair<TrackRow, std::size_t>> here;  // (track, point of the frame)
  for (std::size_t i = 0; i < ids.size(); ++i)
    if (auto it = life.find(ids[i]); it != life.end()) here.emplace_back(it->second, i);
  std::sort(here.begin(), here.end(), [&](const auto& l, const auto& r) { return longer(l.first, r.first); });
  if (here.size() > 8) here.resize(8);
  if (!here.empty()) {
    std::ostringstream svg;
    const double rr = std::max(1.5, static_cast<double>(std::max(bd.width, bd.height)) / 80.0);
    std::string legend;
    for (std::size_t k = 0; k < here.size(); ++k) {
      const auto& [t, i] = here[k];
      const char* col = kRank[k];
      auto at = [&](std::int64_t cell) {
        return std::pair{static_cast<double>(cell % bd.width) + 0.5, static_cast<double>(cell / bd.width) + 0.5};
      };
      if (bc[i] >= 0 && dc[i] >= 0) {
        const auto [x0, y0] = at(bc[i]);
        const auto [x1, y1] = at(dc[i]);
        svg << "<line x1='" << x0 << "' y1='" << y0 << "' x2='" << x1 << "' y2='" << y1 << "' stroke='" << col
            << "' stroke-width='" << num(rr / 4, 3) << "' stroke-dasharray='" << num(rr / 2, 3) << "'/>";
      }
      if (bc[i] >= 0) {
        const auto [x0, y0] = at(bc[i]);
        svg << "<circle cx='" << x0 << "' cy='" << y0 << "' r='" << num(rr, 3) << "' fill='none' stroke='" << col
            << "' stroke-width='" << num(rr / 3, 3) << "'/>";
      }
      if (dc[i] >= 0) {
        const auto [x1, y1] = at(dc[i]);
        svg << "<rect x='" << num(x1 - rr / 2, 6) << "' y='" << num(y1 - rr / 2, 6) << "' width='" << num(rr, 3)
            << "' height='" << num(rr, 3) << "' fill='" << col << "'/>";
      }
      legend += std::string(k ? ", " : "") + "<span style='color:" + col + ";background:#333'>track " +
                std::to_string(t.id) + "</span> (" + std::to_string(t.frames()) + " frames)";
    }
    out += card(over_frame(bd, svg.str()),
                "The " + std::to_string(here.size()) + " longest-lived dim-" + std::to_string(dim) +
                    " classes alive on frame " + std::to_string(bd.frame) +
                    " (the preview): circle where born, square where they die. " + legend + ".");
  }
  return out;
}

std::string tracks_part(const Store& s, const Backdrop& bd) {
  std::string out;
  const std::int64_t width = s.has_attr("/frames", "width") ? s.attr_int("/frames", "width") : 0;
  for (int dim = 0; dim <= 2; ++dim) {
    const std::string g = "/tracks/dim" + std::to_string(dim);
    if (!s.exists(g + "/id")) continue;
    const auto total = static_cast<std::int64_t>(s.length(g + "/id"));
    std::map<std::int64_t, std::int64_t> hist;
    const std::vector<TrackRow> top = longest_tracks(s, g, total, hist);
    out += "<h3>Tracks, dim " + std::to_string(dim) + "</h3>\n<div class='row'>\n";
    if (!hist.empty()) out += lifetime_plot(dim, total, hist);
    out += longest_table(s, g, top, width);
    if (bd.width > 0 && bd.frame >= 0 && bd.frame < frames_done(s)) out += alive_on_preview(s, g, dim, total, bd);
    out += "</div>\n";
  }
  return out;
}

}  // namespace

std::string where_section(const Store& s, const std::vector<std::int64_t>& frames) {
  if (frames_done(s) == 0 || (!s.exists("/changes") && !s.exists("/tracks"))) return "";
  const auto bd = backdrop(s);
  const std::string body = changes_part(s, frames, bd) + tracks_part(s, bd);
  return body.empty() ? "" : "<h2>Where and which: change maps and tracks</h2>\n" + body;
}

}  // namespace forcescape::pipeline
