// The HTML report (report.hpp). Plots are chosen from what the store holds, so the same
// code reports a beta0-only run and a full one.
#include "forcescape/pipeline/report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/output_file.hpp"
#include "forcescape/pipeline/png.hpp"
#include "forcescape/pipeline/run_description.hpp"
#include "forcescape/pipeline/store_layout.hpp"
#include "forcescape/plot/svg_plot.hpp"
#include "analysis.hpp"
#include "report_cycles.hpp"
#include "report_where.hpp"

namespace forcescape::pipeline {

using namespace forcescape::plot;  // the report's charts

namespace {

constexpr const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                   "#9467bd", "#8c564b", "#e377c2", "#17becf"};

constexpr const char* kStyle = R"(
body { font-family: -apple-system, 'Segoe UI', Helvetica, Arial, sans-serif; margin: 24px 32px;
       color: #222; background: #fafafa; }
h1 { font-size: 24px; margin-bottom: 4px; }
h2 { font-size: 18px; margin-top: 28px; border-bottom: 1px solid #ccc; padding-bottom: 4px; }
.sub { color: #666; font-size: 13px; }
.row { display: flex; flex-wrap: wrap; gap: 14px; align-items: flex-start; }
.card { background: white; border: 1px solid #ddd; border-radius: 4px; padding: 8px; }
.card p { margin: 4px 0 0 0; font-size: 12px; color: #555; max-width: 400px; }
table { border-collapse: collapse; font-size: 13px; background: white; }
td, th { border: 1px solid #ddd; padding: 4px 8px; text-align: right; }
th { background: #f0f0f0; }
td.l, th.l { text-align: left; }
pre { background: white; border: 1px solid #ddd; padding: 8px; font-size: 12px; overflow-x: auto; }
img.frame { width: 420px; height: auto; image-rendering: pixelated; border: 1px solid #ccc; }
)";

std::string fmt(double v, int digits = 4) {
  if (!std::isfinite(v)) return "–";
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

std::string card(const std::string& inner, const std::string& caption = "") {
  return "<div class='card'>" + inner + (caption.empty() ? "" : "<p>" + caption + "</p>") + "</div>\n";
}

std::string png_img(const Store& s, const std::string& ds, const std::string& alt) {
  auto shape = s.shape(ds);
  auto px = s.read<std::uint8_t>(ds);
  auto png = encode_png(px, static_cast<std::int64_t>(shape[1]), static_cast<std::int64_t>(shape[0]), 1);
  return "<img class='frame' alt='" + xml_escape(alt) + "' src='data:image/png;base64," + base64(png) + "'/>";
}

std::string frames_section(const Store& s) {
  if (!s.exists("/previews/raw")) return "";
  std::string out = "<h2>Frames</h2>\n<div class='row'>\n";
  const auto frame = s.attr_int("/previews", "frame");
  const std::string file = s.attr_string("/previews", "file");
  const std::string name = std::filesystem::path(file).filename().string();
  out += card(png_img(s, "/previews/raw", "raw frame"),
              "Raw frame " + std::to_string(frame) + " (" + xml_escape(name) + ")");
  out += card(png_img(s, "/previews/processed", "processed frame"),
              "The same frame after preprocessing: the filtration the engine sees.");
  return out + "</div>\n";
}

// frames.skip_bad: the skipped frames, with their files and why (the first 50 listed).
std::string skipped_section(const Store& s) {
  if (!s.exists("/skipped/frame")) return "";
  const auto at = s.read<std::int64_t>("/skipped/frame");
  if (at.empty()) return "";
  const auto why = s.read_strings("/skipped/reason");
  const auto files = s.read_strings("/frames/file");
  std::string out = "<h2>Skipped frames</h2>\n<p>" + std::to_string(at.size()) + " of " +
                    std::to_string(s.attr_int("/frames", "frames_total")) +
                    " frames were skipped (<code>[frames] skip_bad</code>): their rows hold NaN, they have no "
                    "points, and no distance goes to or from them.</p>\n<table><tr><th>frame</th><th class='l'>file</th>"
                    "<th class='l'>why</th></tr>\n";
  const std::size_t shown = std::min<std::size_t>(at.size(), 50);
  for (std::size_t k = 0; k < shown; ++k) {
    const auto j = static_cast<std::size_t>(at[k]);
    const std::string file = j < files.size() ? std::filesystem::path(files[j]).filename().string() : "";
    out += "<tr><td>" + std::to_string(at[k]) + "</td><td class='l'>" + xml_escape(file) + "</td><td class='l'>" +
           xml_escape(k < why.size() ? why[k] : "") + "</td></tr>\n";
  }
  out += "</table>\n";
  if (shown < at.size()) out += "<p>and " + std::to_string(at.size() - shown) + " more (the store's /skipped).</p>\n";
  return out;
}

std::vector<std::int64_t> chosen_frames(const Store& s, const RunDescription* d) {
  const std::int64_t n = frames_done(s);
  std::vector<std::int64_t> out;
  if (d && !d->report_diagram_frames.empty()) {
    for (auto f : d->report_diagram_frames)
      if (f < n) out.push_back(f);
  } else if (n > 0) {
    out = {0, n / 2};
    // The frame of the largest change, when distances were computed.
    for (const auto& name : series_names(s))
      if (name.rfind("w2_", 0) == 0) {
        auto w = read_series(s, name);
        std::int64_t best = -1;
        for (std::size_t i = 0; i < w.size(); ++i)
          if (std::isfinite(w[i]) && (best < 0 || w[i] > w[static_cast<std::size_t>(best)]))
            best = static_cast<std::int64_t>(i);
        if (best >= 0) out.push_back(best);
        break;
      }
  }
  // Skipped frames (frames.skip_bad) have no points: the default choices move to the next
  // computed frame.
  if (s.exists("/frames/skipped") && (!d || d->report_diagram_frames.empty())) {
    const auto skipped = s.read<std::uint8_t>("/frames/skipped");
    for (auto& f : out) {
      std::int64_t g = f;
      while (g < n && static_cast<std::size_t>(g) < skipped.size() && skipped[static_cast<std::size_t>(g)] != 0) ++g;
      if (g < n) f = g;
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::string diagrams_section(const Store& s, const RunDescription* d) {
  auto dims = stored_diagram_dims(s);
  if (dims.empty() || frames_done(s) == 0) return "";
  auto times = s.read<double>("/frames/time");
  std::string out = "<h2>Persistence diagrams</h2>\n<div class='row'>\n";
  for (auto f : chosen_frames(s, d)) {
    auto dg = read_frame_diagram(s, f);
    Plot p;
    p.id = "pd" + std::to_string(f);
    p.width = 400;
    p.height = 380;
    p.equal_axes = true;
    p.title = "frame " + std::to_string(f) + " (t = " + fmt(times[static_cast<std::size_t>(f)]) + " s)";
    p.xlabel = "death";
    p.ylabel = "birth";
    std::string caption;
    for (int dim : dims) {
      PlotLine l;
      l.markers = true;
      l.color = kColors[dim];
      std::size_t ess = 0;
      for (const auto& pt : dg.points) {
        if (pt.dim != dim) continue;
        l.x.push_back(pt.death);
        l.y.push_back(pt.birth);
        ess += pt.essential;
      }
      l.label = "dim " + std::to_string(dim) + " (" + std::to_string(l.x.size()) + ")";
      caption += "dim " + std::to_string(dim) + ": " + std::to_string(l.x.size()) + " points (" +
                 std::to_string(ess) + " essential). ";
      p.lines.push_back(std::move(l));
    }
    out += card(render_svg(p), caption + "Superlevel: birth >= death; distance to the diagonal is persistence.");
  }
  return out + "</div>\n";
}

std::vector<double> event_times(const Store& s) {
  if (!s.exists("/events/start_time")) return {};
  return s.read<double>("/events/start_time");
}

// The series drawn: the signals, the TP and W2 series, a few classical measures, and
// every series the analysis correlated or averaged around slips.
std::vector<std::string> series_panels(const Store& s) {
  std::vector<std::string> panels;
  for (const auto& sig : signal_names(s)) panels.push_back(sig);
  for (const auto& n : series_names(s))
    if (n.rfind("tp", 0) == 0 && n.find("_band") == std::string::npos) panels.push_back(n);
  for (const auto& n : series_names(s))
    if (n.rfind("w2_", 0) == 0) panels.push_back(n);
  for (const char* classical : {"mean_fn", "coordination", "pressure", "mean_g2"})  // DEM runs; G^2 of images
    if (s.exists(std::string("/series/") + classical)) panels.push_back(classical);
  // Every series the analysis correlated or averaged around slips is shown too (n0, n1,
  // a classical measure...): a correlation is read next to the curves it came from.
  auto add = [&](const std::string& n) {
    if (std::find(panels.begin(), panels.end(), n) == panels.end() &&
        (s.exists("/series/" + n) || s.exists("/signals/" + n)))
      panels.push_back(n);
  };
  if (s.exists("/correlation"))
    for (const auto& name : s.list("/correlation")) {
      const std::string g = "/correlation/" + name;
      if (s.has_attr(g, "x")) add(s.attr_string(g, "x"));
      if (s.has_attr(g, "y")) add(s.attr_string(g, "y"));
    }
  if (s.exists("/events/aligned"))
    for (const auto& name : s.list("/events/aligned")) add(name);
  return panels;
}

// Whether v has finite values with hi > lo, their range in lo, hi.
bool finite_range(const std::vector<double>& v, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (double x : v)
    if (std::isfinite(x)) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  return std::isfinite(lo) && hi > lo;
}

// The first signal, drawn faintly (rescaled to each panel's range) behind every
// measure's panel, so each measure is seen against the macroscopic signal directly.
struct Reference {
  std::vector<std::string> signals;
  std::vector<double> ref;
  std::string ref_name;
};

// One series' panel (colour k of the palette), with the reference signal behind it and
// the slip starts ev.
std::string series_panel(const Store& s, const std::string& name, const std::vector<double>& times, int k,
                         const Reference& reference, const std::vector<double>& ev) {
  const auto& [signals, ref, ref_name] = reference;
  Plot p;
  p.id = "series-" + name;
  p.width = 1300;
  p.height = 170;
  if (!times.empty()) {
    p.xmin = times.front();
    p.xmax = times.back();
  }
  p.title = name;
  p.xlabel = "time (s)";
  p.ylabel = name;
  if (s.exists("/signals/" + name) && s.has_attr("/signals/" + name, "units"))  // the export's units row
    p.ylabel += " " + s.attr_string("/signals/" + name, "units");
  p.legend = false;
  PlotLine l;
  l.x = times;
  l.y = read_series(s, name);
  l.y.resize(l.x.size(), std::numeric_limits<double>::quiet_NaN());
  l.color = kColors[k % 8];
  l.width = 1.3;
  double lo = 0, hi = 0, rlo = 0, rhi = 0;
  const bool is_signal = std::find(signals.begin(), signals.end(), name) != signals.end();
  if (!ref.empty() && !is_signal && finite_range(l.y, lo, hi) && finite_range(ref, rlo, rhi)) {
    PlotLine r;
    r.x = times;
    for (std::size_t i = 0; i < times.size() && i < ref.size(); ++i)
      r.y.push_back(lo + (ref[i] - rlo) / (rhi - rlo) * (hi - lo));
    r.color = "#999";
    r.width = 1;
    r.dashed = true;
    r.label = ref_name + " (rescaled)";
    p.lines.push_back(std::move(r));
    p.legend = true;
  }
  p.lines.push_back(std::move(l));
  for (double t : ev) p.refs.push_back({t, true, "#bbb", true, ""});
  return card(render_svg(p));
}

std::string series_section(const Store& s) {
  auto times = s.read<double>("/frames/time");
  times.resize(static_cast<std::size_t>(frames_done(s)));
  const std::vector<std::string> panels = series_panels(s);
  if (panels.empty()) return "";
  auto ev = event_times(s);
  Reference reference;
  auto& [signals, ref, ref_name] = reference;
  signals = signal_names(s);
  if (!signals.empty()) {
    ref_name = signals.front();
    ref = read_series(s, ref_name);
  }
  std::string out = std::string("<h2>") + (signal_names(s).empty() ? "Per-frame series" : "Series against the macroscopic signal") +
                    "</h2>\n<div class='row'>\n";
  int k = 0;
  for (const auto& name : panels) {
    out += series_panel(s, name, times, k++, reference, ev);
  }
  std::string caption = ev.empty() ? "" : "Dashed grey lines: slip starts (" + std::to_string(ev.size()) + " events).";
  return out + "</div>\n" + (caption.empty() ? "" : "<p class='sub'>" + caption + "</p>\n");
}

std::string heatmap_section(const Store& s) {
  std::string out;
  for (int dim = 0; dim <= 2; ++dim) {
    const std::string ds = "/distances/heatmap_dim" + std::to_string(dim);
    if (!s.exists(ds)) continue;
    auto shape = s.shape(ds);
    auto v = s.read<double>(ds);
    const auto n = static_cast<std::int64_t>(shape[0]);
    double hi = 0;
    for (double x : v)
      if (std::isfinite(x)) hi = std::max(hi, x);
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(n * n * 3));
    for (std::size_t i = 0; i < v.size(); ++i) viridis(hi > 0 ? v[i] / hi : 0, &rgb[3 * i]);
    auto png = encode_png(rgb, n, n, 3);
    const auto first = s.attr_int(ds, "first");
    auto times = s.read<double>("/frames/time");
    ImagePlot p;
    p.title = "W" + fmt(s.attr_double(ds, "q")) + " heat map, dim " + std::to_string(dim);
    p.xlabel = "time (s)";
    p.ylabel = "time (s)";
    p.png_base64 = base64(png);
    const double t0 = times[static_cast<std::size_t>(first)];
    const double t1 = times[static_cast<std::size_t>(first + n - 1)];
    p.x0 = p.y0 = t0;
    p.x1 = p.y1 = t1;
    p.lo = 0;
    p.hi = hi;
    p.colorbar_label = "W" + fmt(s.attr_double(ds, "q"));
    out += card(render_svg(p), "Pairwise distances between the diagrams of frames " +
                                   std::to_string(first) + ".." + std::to_string(first + n - 1) +
                                   " (each pair computed once).");
  }
  return out.empty() ? "" : "<h2>Distance heat map</h2>\n<div class='row'>\n" + out + "</div>\n";
}

// One pair's r(lag) plot with its bands and peak (its summary c, as the table row read
// it), and the moving-window correlation.
std::string correlation_plots(const Store& s, const std::string& g, const std::string& name,
                              const correlate::CorrelationSummary& c) {
  const double band = c.white_noise_band;
  const bool sur = c.has_surrogate_test;
  std::string plots;
  Plot p;
  p.id = "xc-" + name;
  p.width = 600;
  p.height = 280;
  const std::int64_t diff = s.has_attr(g, "difference") ? s.attr_int(g, "difference") : 0;
  const std::string dop = diff == 0 ? "" : diff == 1 ? "Δ" : "Δ²";
  p.title = "r(" + dop + s.attr_string(g, "x") + ", " + dop + s.attr_string(g, "y") + ")";
  p.xlabel = "lag (s); > 0: " + s.attr_string(g, "y") + " leads";
  p.ylabel = "r";
  PlotLine l;
  l.x = s.read<double>(g + "/" + correlate::kLagSecondsColumn);
  l.y = s.read<double>(g + "/" + correlate::kRColumn);
  l.stems = true;
  l.color = "#1f77b4";
  l.width = 1.2;
  l.label = "";
  p.lines.push_back(l);
  PlotBand b;
  b.x = {l.x.front(), l.x.back()};
  b.lo = {-band, -band};
  b.hi = {band, band};
  b.color = "#888";
  b.label = "95% white noise";
  p.bands.push_back(b);
  if (sur) {
    p.refs.push_back({c.surrogate_band, false, "#d62728", true, "95% surrogates"});
    p.refs.push_back({-c.surrogate_band, false, "#d62728", true, ""});
  }
  p.refs.push_back({c.peak_lag_seconds, true, "#2ca02c", true, "peak"});
  p.refs.push_back({0, false, "#444", false, ""});
  plots += card(render_svg(p));
  if (s.exists(g + "/window/r")) {  // the moving-window correlation over the record
    Plot w;
    w.id = "mw-" + name;
    w.width = 600;
    w.height = 220;
    w.title = "moving r(" + dop + s.attr_string(g, "x") + ", " + dop + s.attr_string(g, "y") + "), window " +
              std::to_string(s.attr_int(g + "/window", "window")) + " frames, lag " +
              std::to_string(s.attr_int(g + "/window", "lag"));
    w.xlabel = "window centre (s)";
    w.ylabel = "r";
    PlotLine m;
    m.x = s.read<double>(g + "/window/centre_time");
    m.y = s.read<double>(g + "/window/r");
    m.color = "#9467bd";
    m.width = 1.3;
    w.lines.push_back(m);
    w.refs.push_back({0, false, "#444", false, ""});
    plots += card(render_svg(w));
  }
  return plots;
}

std::string correlation_section(const Store& s) {
  auto groups = s.list("/correlation");
  if (groups.empty()) return "";
  std::string table =
      "<table><tr><th class='l'>x</th><th class='l'>y</th><th>peak lag (frames)</th><th>peak lag "
      "(s)</th><th>peak r</th><th>white-noise band</th><th>surrogate band</th><th>surrogate p</th></tr>\n";
  std::string plots;
  for (const auto& name : groups) {
    const std::string g = "/correlation/" + name;
    if (s.has_attr(g, "error")) {  // a pair the analysis could not correlate
      table += "<tr><td class='l'>" + xml_escape(s.attr_string(g, "x")) + "</td><td class='l'>" +
               xml_escape(s.attr_string(g, "y")) + "</td><td class='l' colspan='6'>not computed: " +
               xml_escape(s.attr_string(g, "error")) + "</td></tr>\n";
      continue;
    }
    const correlate::CorrelationSummary c = read_correlation_summary(s, g);
    const bool sur = c.has_surrogate_test;
    table += "<tr><td class='l'>" + xml_escape(s.attr_string(g, "x")) + "</td><td class='l'>" +
             xml_escape(s.attr_string(g, "y")) + "</td><td>" + std::to_string(c.peak_lag) + "</td><td>" +
             fmt(c.peak_lag_seconds) + "</td><td>" + fmt(c.peak_r) + "</td><td>±" + fmt(c.white_noise_band, 3) +
             "</td><td>" + (sur ? "±" + fmt(c.surrogate_band, 3) : "–") + "</td><td>" +
             (sur ? fmt(c.surrogate_p, 3) : "–") + "</td></tr>\n";
    plots += correlation_plots(s, g, name, c);
  }
  table += "</table>\n";
  return "<h2>Cross-correlation against lag</h2>\n" + table + "<div class='row'>\n" + plots +
         "</div>\n<p class='sub'>r<sub>xy</sub>(k) as R's ccf(x, y): at k > 0, x is paired with earlier "
         "y. Grey band: ±1.96/√n; red dashed: 95% quantile of the peak |r| of phase-randomised "
         "surrogates of y (they keep its autocorrelation).</p>\n";
}

// events.stats: the slip statistics as /events/stats/{size,duration} store them (over
// the slips the record's ends do not cut).
std::string event_stats_table(const Store& s) {
  if (!s.exists("/events/stats/size") && !s.exists("/events/stats/duration")) return "";
  const std::string from = s.has_attr("/events", "size_from") ? s.attr_string("/events", "size_from") : "velocity integral";
  std::string out =
      "<h3>Slip statistics</h3>\n<table id='event-stats'><tr><th class='l'>quantity</th><th>slips</th><th>mean</th>"
      "<th>std</th><th>min</th><th>median</th><th>max</th></tr>\n";
  std::int64_t used = -1;
  for (const char* q : {"size", "duration"}) {
    const std::string g = std::string("/events/stats/") + q;
    if (!s.exists(g)) continue;
    used = s.attr_int(g, "count");
    const std::string what = q == std::string("size") ? "size (travel: " + from + ")" : "duration (s)";
    out += "<tr><td class='l'>" + xml_escape(what) + "</td><td>" + std::to_string(used) + "</td>";
    for (const char* a : {"mean", "std", "min", "median", "max"}) out += "<td>" + fmt(s.attr_double(g, a)) + "</td>";
    out += "</tr>\n";
  }
  const std::int64_t count = s.has_attr("/events", "count") ? s.attr_int("/events", "count") : used;
  return out + "</table>\n<p class='sub'>Over the " + std::to_string(used) + " of " + std::to_string(count) +
         " slips that the record's ends do not cut (truncated slips left out); std is the sample standard "
         "deviation (n - 1); – where undefined.</p>\n";
}

// A plot of an event-aligned series: its x axis is the time from the slip start.
Plot aligned_plot(const std::string& id, const std::string& title, const std::string& name) {
  Plot p;
  p.id = id;
  p.width = 420;
  p.height = 260;
  p.title = title;
  p.xlabel = "time from slip start (s)";
  p.ylabel = name;
  return p;
}

// events.size_groups / size_edges: per series, the event-aligned average of each slip-size
// group (/events/aligned/NAME/groupK, K = 1..N) against the average over all slips.
std::string size_groups_section(const Store& s) {
  if (!s.exists("/events/aligned")) return "";
  std::string table, plots, errors;
  for (const auto& name : s.list("/events/aligned")) {
    const std::string g = "/events/aligned/" + name;
    if (s.has_attr(g, "size_groups_error")) {
      errors += "<p class='sub'>Size groups of " + xml_escape(name) + " not computed: " +
                xml_escape(s.attr_string(g, "size_groups_error")) + "</p>\n";
      continue;
    }
    std::vector<std::string> groups;
    for (int k = 1; s.exists(g + "/group" + std::to_string(k)); ++k) groups.push_back(g + "/group" + std::to_string(k));
    if (groups.empty()) continue;
    Plot p = aligned_plot("evg-" + name, name + " around slip starts, by slip size", name);
    PlotLine all;
    all.x = s.read<double>(g + "/offset_seconds");
    all.y = s.read<double>(g + "/mean");
    all.color = "#999";
    all.dashed = true;
    all.label = "all (" + std::to_string(s.attr_int(g, "used")) + ")";
    p.lines.push_back(all);
    for (std::size_t k = 0; k < groups.size(); ++k) {
      const std::string& gk = groups[k];
      const std::int64_t used = s.attr_int(gk, "used");
      const bool rows = s.exists(gk + "/mean");
      table += "<tr><td class='l'>" + xml_escape(name) + "</td><td>" + std::to_string(k + 1) + "</td><td>" +
               "[" + fmt(s.attr_double(gk, "size_low")) + ", " + fmt(s.attr_double(gk, "size_high")) +
               (k + 1 == groups.size() ? "]" : ")") + "</td><td>" +
               std::to_string(s.attr_int(gk, "events")) + "</td><td>" + std::to_string(used) + "</td><td>" +
               (s.has_attr(gk, "excluded") ? std::to_string(s.attr_int(gk, "excluded")) : "–") + "</td>";
      if (rows) {
        const auto off = s.read<std::int64_t>(gk + "/offset");
        const auto mean = s.read<double>(gk + "/mean");
        double at0 = std::numeric_limits<double>::quiet_NaN();
        for (std::size_t i = 0; i < off.size(); ++i)
          if (off[i] == 0) at0 = mean[i];
        table += "<td>" + fmt(mean.empty() ? at0 : mean.front()) + "</td><td>" + fmt(at0) + "</td><td>" +
                 fmt(mean.empty() ? at0 : mean.back()) + "</td></tr>\n";
        PlotLine l;
        l.x = s.read<double>(gk + "/offset_seconds");
        l.y = mean;
        l.color = kColors[k % 8];
        l.label = "group " + std::to_string(k + 1) + " (" + std::to_string(used) + ")";
        p.lines.push_back(std::move(l));
      } else {
        table += "<td class='l' colspan='3'>no slip of this size</td></tr>\n";
      }
    }
    p.refs.push_back({0, true, "#444", true, ""});
    plots += card(render_svg(p), "Mean of " + xml_escape(name) + " over the slips of each size group (dashed grey: all slips).");
  }
  if (table.empty() && errors.empty()) return "";
  std::string out = "<h3>Event-aligned averages by slip size</h3>\n" + errors;
  if (!table.empty())
    out += "<table id='size-groups'><tr><th class='l'>series</th><th>group</th><th>slip size</th><th>slips</th>"
           "<th>used</th><th>excluded</th><th>mean, first offset</th><th>mean at slip start</th>"
           "<th>mean, last offset</th></tr>\n" +
           table + "</table>\n<div class='row'>\n" + plots +
           "</div>\n<p class='sub'>Group K holds the slips of size in [low, high), the last group's high edge "
           "included; used: slips averaged, excluded: windows off the record or into the previous slip. The "
           "predictive power below is over all slips.</p>\n";
  return out;
}

std::string events_section(const Store& s) {
  if (!s.exists("/events")) return "";
  std::string out = "<h2>Slip events and event-aligned averages</h2>\n";
  const auto count = s.attr_int("/events", "count");
  out += "<p class='sub'>" + std::to_string(count) + " slip events from '" +
         xml_escape(s.attr_string("/events", "velocity")) + "' (coarse threshold " +
         fmt(s.attr_double("/events", "coarse_threshold")) + ", start threshold mean + std of stick = " +
         fmt(s.attr_double("/events", "start_threshold")) + ").</p>\n<div class='row'>\n";
  int k = 0;
  for (const auto& name : s.list("/events/aligned")) {
    const std::string g = "/events/aligned/" + name;
    Plot p = aligned_plot("ev-" + name, name + " around slip starts", name);
    PlotLine l;
    l.x = s.read<double>(g + "/offset_seconds");
    l.y = s.read<double>(g + "/mean");
    auto sd = s.read<double>(g + "/std");
    l.color = kColors[k++ % 8];
    l.label = "mean of " + std::to_string(s.attr_int(g, "used"));
    PlotBand b;
    b.x = l.x;
    for (std::size_t i = 0; i < l.y.size(); ++i) {
      const double e = std::isfinite(sd[i]) ? sd[i] : 0;
      b.lo.push_back(l.y[i] - e);
      b.hi.push_back(l.y[i] + e);
    }
    b.color = l.color;
    b.label = "± std";
    p.bands.push_back(b);
    p.lines.push_back(l);
    p.refs.push_back({0, true, "#444", true, ""});
    out += card(render_svg(p), std::to_string(s.attr_int(g, "used")) + " events averaged, " +
                                   std::to_string(s.attr_int(g, "excluded")) + " excluded (window off the record or into the previous slip).");
  }
  out += "</div>\n" + event_stats_table(s) + size_groups_section(s);
  if (s.exists("/events/predict")) {  // predictive power of each measure for the coming slip
    out += "<h3>Predictive power for the coming slip (ROC AUC)</h3>\n<table><tr><th class='l'>measure</th>"
           "<th>horizon (frames)</th><th>AUC</th><th>DeLong 95%</th><th>block bootstrap</th><th>frames before / "
           "not before a slip</th></tr>\n";
    for (const auto& name : s.list("/events/predict")) {
      const std::string g = "/events/predict/" + name;
      out += "<tr><td class='l'>" + xml_escape(name) + "</td><td>" + std::to_string(s.attr_int(g, "horizon")) + "</td>";
      if (s.has_attr(g, "error")) {
        out += "<td class='l' colspan='4'>not computed: " + xml_escape(s.attr_string(g, "error")) + "</td></tr>\n";
        continue;
      }
      const bool boot = s.has_attr(g, "boot_low");
      out += "<td>" + fmt(s.attr_double(g, "auc"), 3) + "</td><td>" + fmt(s.attr_double(g, "ci_low"), 3) + "–" +
             fmt(s.attr_double(g, "ci_high"), 3) + "</td><td>" +
             (boot ? fmt(s.attr_double(g, "boot_low"), 3) + "–" + fmt(s.attr_double(g, "boot_high"), 3) : "–") +
             "</td><td>" + std::to_string(s.attr_int(g, "positives")) + " / " +
             std::to_string(s.attr_int(g, "negatives")) + "</td></tr>\n";
    }
    out += "</table>\n<p>AUC 0.5: no better than chance. DeLong's interval assumes independent frames and is "
           "optimistic for autocorrelated measures; the block bootstrap's is the honest one.</p>\n";
  }
  return out;
}

std::string provenance_section(const Store& s) {
  std::string out = "<h2>Run description, plan and provenance</h2>\n";
  out += "<div class='row'><div class='card'><b>run description</b><pre>" +
         xml_escape(s.read_string("/run/description")) + "</pre></div>";
  out += "<div class='card'><b>plan</b><pre>" + xml_escape(s.read_string("/run/plan")) + "</pre>";
  out += "<b>inputs</b><pre>" + std::to_string(frames_done(s)) +
         (s.exists("/frames/crc32") ? " frames, each with its crc32 in /frames/crc32\n" : " frames\n");
  for (const char* key : {"atoms", "contacts"}) {
    const std::string g = std::string("/inputs/dem/") + key;
    if (!s.exists(g)) continue;
    char crc[16];
    std::snprintf(crc, sizeof crc, "%08llx", static_cast<unsigned long long>(s.attr_int(g, "crc32")));
    out += std::string(key) + ": " + xml_escape(s.attr_string(g, "file")) + " crc32 " + crc + "\n";
  }
  for (const auto& sig : s.list("/inputs/signals")) {
    const std::string g = "/inputs/signals/" + sig;
    char crc[16];
    std::snprintf(crc, sizeof crc, "%08llx", static_cast<unsigned long long>(s.attr_int(g, "crc32")));
    out += "signal " + xml_escape(sig) + ": " + xml_escape(s.attr_string(g, "file")) + " crc32 " + crc + "\n";
  }
  out += "</pre></div></div>\n";
  return out;
}

}  // namespace

std::string render_report(const Store& s) {
  check_store_format(s);
  std::unique_ptr<RunDescription> d;
  try {
    d = std::make_unique<RunDescription>(
        parse_run_description(s.read_string("/run/description"), "<store>", ""));
  } catch (const std::exception&) {
    d.reset();  // an older or edited description: report with defaults
  }
  const std::string name = s.has_attr("/run", "name") ? s.attr_string("/run", "name") : "run";
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>\n<title>forcescape report: "
    << xml_escape(name) << "</title>\n<style>" << kStyle << "</style></head><body>\n";
  h << "<h1>forcescape report: " << xml_escape(name) << "</h1>\n";
  h << "<div class='sub'>forcescape " << xml_escape(s.attr_string("/", "forcescape_version")) << " · "
    << frames_done(s) << " of " << s.attr_int("/frames", "frames_total") << " frames · store "
    << xml_escape(std::filesystem::path(s.path()).filename().string())
    << (s.attr_int("/", "complete") == 1 ? "" : " · <b>incomplete run</b>") << "</div>\n";
  h << frames_section(s) << skipped_section(s) << series_section(s) << correlation_section(s) << diagrams_section(s, d.get())
    << where_section(s, chosen_frames(s, d.get())) << cycles_section(s, d.get()) << heatmap_section(s) << events_section(s) << provenance_section(s);
  h << "</body></html>\n";
  return h.str();
}

void write_report(const Store& s, const std::string& html_path) {
  std::filesystem::path p(html_path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  io::OutputFile out(html_path);  // aside, then renamed: the previous report stays on failure
  out.write(render_report(s));
  out.commit();
}

}  // namespace forcescape::pipeline
