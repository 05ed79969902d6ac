// The analysis stage (analysis.hpp).
#include "analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string_view>

#include "forcescape/correlate/correlation_table.hpp"
#include "forcescape/correlate/epoch_average.hpp"
#include "forcescape/correlate/lag_correlation.hpp"
#include "forcescape/correlate/moving_correlation.hpp"
#include "forcescape/correlate/predictive_power.hpp"
#include "forcescape/correlate/slip_events.hpp"
#include "forcescape/correlate/surrogates.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/io/log.hpp"
#include "forcescape/pipeline/store_layout.hpp"
#include "forcescape/topology/distance_series.hpp"

namespace forcescape::pipeline {

std::string correlation_group(const std::string& x, const std::string& y) {
  return "/correlation/" + x + "__" + y;
}

void write_correlation_summary(Store& s, const std::string& g, const correlate::CorrelationSummary& c) {
  for (const auto& f : correlate::correlation_summary_fields()) {
    if (f.surrogate_test && !c.has_surrogate_test) continue;
    if (f.integer) s.set_attr(g, f.name, c.*f.integer);
    else if (f.real) s.set_attr(g, f.name, c.*f.real);
    else s.set_attr(g, f.name, c.*f.text);
  }
}

namespace {
// Stores written before 93d2f8e (the correlation table declared once) name three of its
// attributes otherwise; they are read under their old names, so that no store written
// by an earlier version becomes one that export and the report refuse.
const char* former_attribute_name(std::string_view name) {
  if (name == "white_noise_band") return "white_band";
  if (name == "white_noise_band_all_lags") return "white_band_all_lags";
  if (name == "surrogate") return "surrogate_kind";
  return nullptr;
}
}  // namespace

correlate::CorrelationSummary read_correlation_summary(const Store& s, const std::string& g) {
  correlate::CorrelationSummary c;
  for (const auto& f : correlate::correlation_summary_fields()) {
    const char* former = former_attribute_name(f.name);
    const char* name = !s.has_attr(g, f.name) && former && s.has_attr(g, former) ? former : f.name;
    if (f.surrogate_test && !s.has_attr(g, name)) continue;
    c.has_surrogate_test |= f.surrogate_test;
    if (f.integer) c.*f.integer = s.attr_int(g, name);
    else if (f.real) c.*f.real = s.attr_double(g, name);
    else c.*f.text = s.attr_string(g, name);
  }
  return c;
}

namespace {

void heatmap(Store& s, const RunDescription& d, const Plan& p, int threads, bool progress) {
  std::vector<topology::Diagram> frames;
  const int dims[1] = {d.heatmap_dim};
  for (std::int64_t j = p.heatmap_first; j < p.heatmap_first + p.heatmap_count; ++j)
    frames.push_back(read_frame_diagram(s, j, dims));
  const topology::WassersteinOptions w = wasserstein_options(d);
  std::optional<io::Progress> bar;
  const auto n = static_cast<std::int64_t>(frames.size());
  if (progress) bar.emplace("heat map", n * (n - 1) / 2, "pairs");
  auto m = topology::distance_matrix(frames, d.heatmap_dim, w, {}, static_cast<unsigned>(threads),
                                     [&bar](std::size_t k) {
                                       if (bar) bar->tick(static_cast<std::int64_t>(k));
                                     });
  if (bar) bar->finish();
  std::vector<double> v;
  for (const auto& r : m.values) v.push_back(r.value);
  const std::string ds = "/distances/heatmap_dim" + std::to_string(d.heatmap_dim);
  s.write<double>(ds, v, {m.n, m.n});
  s.set_attr(ds, "first", p.heatmap_first);
  s.set_attr(ds, "count", p.heatmap_count);
  s.set_attr(ds, "dim", std::int64_t{d.heatmap_dim});
  s.set_attr(ds, "q", d.q);
  s.set_attr(ds, "rel_error", d.rel_error);
  if (d.essentials_separately) s.set_attr(ds, "essentials_separately", std::int64_t{1});
}

// A pair's two series as correlated: leading undefined values (W2 of the first frames)
// trimmed from both, then differenced correlate.difference times.
struct CorrelatedPair {
  std::vector<double> xs, ys;
  std::size_t start = 0;  // the first frame kept
  bool gaps = false;      // an undefined value left in either series
};

CorrelatedPair correlated_pair(Store& s, const RunDescription& d, const CorrelationRequest& c) {
  CorrelatedPair out;
  auto x = read_series(s, c.x), y = read_series(s, c.y);
  // Leading undefined values (W2 of the first frames) are trimmed from both.
  std::size_t start = 0;
  while (start < x.size() && (!std::isfinite(x[start]) || !std::isfinite(y[start]))) ++start;
  std::vector<double> xs(x.begin() + static_cast<std::ptrdiff_t>(start), x.end());
  std::vector<double> ys(y.begin() + static_cast<std::ptrdiff_t>(start), y.end());
  // Differences (the thesis' d2P against d2TP1): x'[k] = x[k+1] - x[k], once or twice;
  // value k of the result belongs to frame start + k + difference.
  for (int k = 0; k < d.difference; ++k) {
    for (auto* v : {&xs, &ys}) {
      for (std::size_t i = 0; i + 1 < v->size(); ++i) (*v)[i] = (*v)[i + 1] - (*v)[i];
      if (!v->empty()) v->pop_back();
    }
  }
  bool gaps = false;
  for (std::size_t i = 0; i < xs.size(); ++i) gaps |= !std::isfinite(xs[i]) || !std::isfinite(ys[i]);
  out.xs = std::move(xs);
  out.ys = std::move(ys);
  out.start = start;
  out.gaps = gaps;
  return out;
}

// One failed pair (a constant series) is said and stored; the rest of the analysis and
// the report still come.
void store_failed_pair(Store& s, const RunDescription& d, const CorrelationRequest& c, const std::string& g,
                       const io::InputError& e) {
  const std::string why = "correlate " + c.x + ":" + c.y + ": " + e.what();
  io::log_warn((d.file.empty() ? "" : d.file + ":" + std::to_string(c.line) + ": ") + why +
               "; the other analyses go on");
  s.create_group(g);
  s.set_attr(g, "x", c.x);
  s.set_attr(g, "y", c.y);
  s.set_attr(g, "error", std::string(e.what()));
}

// r(lag) (the per-lag table of correlate/correlation_table.hpp, one dataset per column)
// and the pair's context; its summary is written by write_correlation_summary.
void store_lag_correlation(Store& s, const RunDescription& d, const Plan& p, const CorrelationRequest& c,
                           const std::string& g, const correlate::LagCorrelation& r, std::size_t start) {
  std::vector<std::int64_t> lags;
  std::vector<double> secs;
  for (std::size_t i = 0; i < r.r.size(); ++i) {
    lags.push_back(r.lag(i));
    secs.push_back(static_cast<double>(r.lag(i)) * p.frame_spacing);
  }
  s.write<std::int64_t>(g + "/" + correlate::kLagColumn, lags);
  s.write<double>(g + "/" + correlate::kLagSecondsColumn, secs);
  s.write<double>(g + "/" + correlate::kRColumn, r.r);
  s.set_attr(g, "x", c.x);
  s.set_attr(g, "y", c.y);
  s.set_attr(g, "first_frame", static_cast<std::int64_t>(start) + d.difference);
  s.set_attr(g, "difference", std::int64_t{d.difference});
  s.set_attr(g, "nan", d.nan.empty() ? std::string("skip") : d.nan);
}

// The thesis' moving-window correlation, on the same (differenced) series.
void store_moving_window(Store& s, const RunDescription& d, const Plan& p, const std::string& g,
                         const CorrelatedPair& pair) {
  const auto& [xs, ys, start, gaps] = pair;
  correlate::MovingWindowOptions mo;
  mo.window = static_cast<std::size_t>(d.window);
  mo.step = static_cast<std::size_t>(d.window_step);
  mo.lag = d.window_lag;
  // correlate.window_first is a selected-frame index (movcorr --first); the windows run
  // over the series from frame start + difference on.
  const std::int64_t offset = static_cast<std::int64_t>(start) + d.difference;
  mo.first_center = static_cast<std::size_t>(std::max<std::int64_t>(0, d.window_first - offset));
  std::vector<std::int64_t> centre;
  std::vector<double> centre_s, wr;
  for (const auto& w : correlate::moving_correlation(xs, ys, mo)) {
    const auto frame = static_cast<std::int64_t>(w.center + start) + d.difference;
    centre.push_back(frame);
    centre_s.push_back(p.times[static_cast<std::size_t>(frame)]);
    wr.push_back(w.r);
  }
  s.write<std::int64_t>(g + "/window/centre", centre);
  s.write<double>(g + "/window/centre_time", centre_s);
  s.write<double>(g + "/window/r", wr);
  s.set_attr(g + "/window", "window", std::int64_t{d.window});
  s.set_attr(g + "/window", "step", std::int64_t{d.window_step});
  s.set_attr(g + "/window", "lag", std::int64_t{d.window_lag});
  s.set_attr(g + "/window", "first", std::int64_t{d.window_first});
}

// The surrogate test's band and p-value (correlate.surrogates), into the summary.
void test_surrogates(Store& s, const RunDescription& d, const std::string& g, const CorrelatedPair& pair,
                    const correlate::LagCorrelationOptions& lo, correlate::CorrelationSummary& summary) {
  correlate::SurrogateOptions so;
  so.count = static_cast<std::size_t>(d.surrogates);
  so.seed = d.seed;
  so.kind = d.surrogate == "block" ? correlate::SurrogateKind::block : correlate::SurrogateKind::phase;
  so.block = static_cast<std::size_t>(d.surrogate_block);
  so.level = d.level;
  correlate::add_surrogate_test(summary, d.surrogate, correlate::surrogate_test(pair.xs, pair.ys, lo, so));
  if (d.surrogate == "block") s.set_attr(g, "surrogate_block", std::int64_t{d.surrogate_block});  // 0: ~sqrt(n)
}

void correlations(Store& s, const RunDescription& d, const Plan& p, bool progress) {
  std::optional<io::Progress> bar;
  if (progress && !d.correlations.empty()) bar.emplace("correlations", static_cast<std::int64_t>(d.correlations.size()), "pairs");
  struct Tick {
    std::optional<io::Progress>& bar;
    ~Tick() {
      if (bar) bar->tick();
    }
  };
  for (const auto& c : d.correlations) {
    Tick tick{bar};
    const CorrelatedPair pair = correlated_pair(s, d, c);
    const bool gaps = pair.gaps;
    correlate::LagCorrelationOptions lo;
    lo.max_lag = d.max_lag;
    // correlate.nan (xcorr --nan): "refuse" makes a gap a failed pair (said and stored,
    // as a constant series); "skip", and the default, skip gaps as R's na.pass does.
    lo.nan = gaps && d.nan != "refuse" ? correlate::NanPolicy::skip : correlate::NanPolicy::refuse;
    correlate::LagCorrelation r;
    const std::string g = correlation_group(c.x, c.y);
    try {
      if (gaps && d.nan == "refuse")
        throw io::InputError("a missing value in the correlated frames (correlate.nan = \"refuse\"; \"skip\" skips gaps)");
      r = correlate::lag_correlation(pair.xs, pair.ys, lo);
    } catch (const io::InputError& e) {
      store_failed_pair(s, d, c, g, e);
      continue;
    }
    store_lag_correlation(s, d, p, c, g, r, pair.start);
    auto summary = correlate::correlation_summary(
        r, d.level, [&p](std::ptrdiff_t k) { return static_cast<double>(k) * p.frame_spacing; });
    if (d.window > 0) store_moving_window(s, d, p, g, pair);
    if (d.surrogates > 0 && !gaps) test_surrogates(s, d, g, pair, lo, summary);
    write_correlation_summary(s, g, summary);
  }
}

// events --stats: count, mean, std (sample), min, median, max as attributes of `at`
// (count 0 and the rest NaN when empty).
void stats_attrs(Store& s, const std::string& at, std::vector<double> v) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  double m = nan, sd = nan, med = nan;
  if (!v.empty()) {
    m = 0;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    double q = 0;
    for (double x : v) q += (x - m) * (x - m);
    if (v.size() > 1) sd = std::sqrt(q / static_cast<double>(v.size() - 1));
    const std::size_t h = v.size() / 2;
    med = v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
  }
  s.create_group(at);
  s.set_attr(at, "count", static_cast<std::int64_t>(v.size()));
  s.set_attr(at, "mean", m);
  s.set_attr(at, "std", sd);
  s.set_attr(at, "min", v.empty() ? nan : v.front());
  s.set_attr(at, "median", med);
  s.set_attr(at, "max", v.empty() ? nan : v.back());
}

// The detected slips: /events/* and, with events.stats, their statistics. Returns each
// slip's span for the averages and the prediction.
std::vector<correlate::EventSpan> store_slips(Store& s, const RunDescription& d, const correlate::SlipDetection& det,
                                              const std::vector<double>& t) {
  std::vector<std::int64_t> start, end, peak;
  std::vector<double> start_time, end_time, duration, size, peak_v;
  std::vector<std::uint8_t> trunc;
  std::vector<correlate::EventSpan> spans;
  for (const auto& e : det.events) {
    start.push_back(static_cast<std::int64_t>(e.start));
    end.push_back(static_cast<std::int64_t>(e.end));
    peak.push_back(static_cast<std::int64_t>(e.peak));
    start_time.push_back(t[e.start]);
    end_time.push_back(t[e.end]);
    duration.push_back(e.duration);
    size.push_back(e.size);
    peak_v.push_back(e.peak_velocity);
    trunc.push_back(e.truncated ? 1 : 0);
    spans.push_back({e.start, e.end});
  }
  s.write<std::int64_t>("/events/start", start);
  s.write<std::int64_t>("/events/end", end);
  s.write<std::int64_t>("/events/peak", peak);
  s.write<double>("/events/start_time", start_time);
  s.write<double>("/events/end_time", end_time);
  s.write<double>("/events/duration", duration);
  s.write<double>("/events/size", size);
  s.write<double>("/events/peak_velocity", peak_v);
  s.write<std::uint8_t>("/events/truncated", trunc);
  s.set_attr("/events", "velocity", d.events_velocity);
  s.set_attr("/events", "coarse_threshold", det.coarse_threshold);
  s.set_attr("/events", "start_threshold", det.start_threshold);
  s.set_attr("/events", "stick_mean", det.stick_mean);
  s.set_attr("/events", "stick_std", det.stick_std);
  s.set_attr("/events", "count", static_cast<std::int64_t>(det.events.size()));
  s.set_attr("/events", "min_samples", std::int64_t{d.events_min_samples});
  s.set_attr("/events", "size_from", d.events_position.empty() ? std::string("velocity integral") : d.events_position);
  if (d.events_stats) {  // events --stats: over the events that are not truncated
    std::vector<double> sizes, durations;
    for (const auto& e : det.events)
      if (!e.truncated) {
        sizes.push_back(e.size);
        durations.push_back(e.duration);
      }
    stats_attrs(s, "/events/stats/size", sizes);
    stats_attrs(s, "/events/stats/duration", durations);
  }
  return spans;
}

// The series as averaged and predicted: the time derivative with events.derivative
// (epoch --derivative: central differences over the frame spacing).
std::vector<double> analysed_series(Store& s, const RunDescription& d, const Plan& p, const std::string& name) {
  auto series = read_series(s, name);
  if (d.events_derivative) series = correlate::derivative(series, p.frame_spacing);
  return series;
}

// Slip-size groups (epoch --size-groups / --size-edges): their edges, once.
struct SizeGroups {
  std::vector<double> edges;
  std::vector<int> group;  // per slip
  std::string error;       // no groups, and why (e.g. no event to split)
};

SizeGroups size_groups(const RunDescription& d, const correlate::SlipDetection& det) {
  SizeGroups out;
  auto& [edges, group, group_error] = out;
  std::vector<double> sizes_all;
  for (const auto& e : det.events) sizes_all.push_back(e.size);
  if (d.events_size_groups > 0 || !d.events_size_edges.empty()) {
    try {
      edges = !d.events_size_edges.empty()
                  ? d.events_size_edges
                  : correlate::quantile_edges(sizes_all, static_cast<std::size_t>(d.events_size_groups));
      group = correlate::bin_by_edges(sizes_all, edges);
    } catch (const io::InputError& e) {  // e.g. no event to split: said, kept, not fatal
      group_error = e.what();
      edges.clear();
      io::log_warn((d.file.empty() ? "" : d.file + ": ") + "events size groups: " + group_error);
    }
  }
  return out;
}

// One event-aligned average at `at`: offsets, mean, std and sem.
void write_average(Store& s, const Plan& p, const std::string& at, const correlate::EpochAverage& avg) {
  std::vector<std::int64_t> off;
  std::vector<double> off_s;
  for (std::size_t i = 0; i < avg.mean.size(); ++i) {
    off.push_back(avg.first_offset + static_cast<std::int64_t>(i));
    off_s.push_back(static_cast<double>(off.back()) * p.frame_spacing);
  }
  s.write<std::int64_t>(at + "/offset", off);
  s.write<double>(at + "/offset_seconds", off_s);
  s.write<double>(at + "/mean", avg.mean);
  s.write<double>(at + "/std", avg.std);
  s.write<double>(at + "/sem", avg.sem);
  s.set_attr(at, "used", static_cast<std::int64_t>(avg.events_used));
  s.set_attr(at, "excluded", static_cast<std::int64_t>(avg.excluded.size()));
}

// events.series: one series averaged over all slips, then over each size group.
void store_aligned(Store& s, const RunDescription& d, const Plan& p, const std::string& name,
                   const std::vector<correlate::EventSpan>& spans, const SizeGroups& groups) {
  const auto& [edges, group, group_error] = groups;
  const auto series = analysed_series(s, d, p, name);
  correlate::EpochOptions po;
  po.before = static_cast<std::size_t>(d.events_before);
  po.after = static_cast<std::size_t>(d.events_after);
  po.exclude_into_previous = !d.events_keep_into_previous;
  po.exclude_into_next = d.events_exclude_into_next;
  const std::string g = "/events/aligned/" + name;
  write_average(s, p, g, correlate::epoch_average(series, spans, po));
  s.set_attr(g, "derivative", std::int64_t{d.events_derivative});
  s.set_attr(g, "keep_into_previous", std::int64_t{d.events_keep_into_previous});
  s.set_attr(g, "exclude_into_next", std::int64_t{d.events_exclude_into_next});
  if (!group_error.empty()) s.set_attr(g, "size_groups_error", group_error);
  // Group k (1-based, as epoch's group column): sizes in [edge k-1, edge k), the last
  // edge inclusive; an empty group is written with used = 0 and no rows.
  for (std::size_t k = 0; k + 1 < edges.size(); ++k) {
    std::vector<std::size_t> sel;
    for (std::size_t i = 0; i < group.size(); ++i)
      if (group[i] == static_cast<int>(k)) sel.push_back(i);
    const std::string gk = g + "/group" + std::to_string(k + 1);
    if (sel.empty()) {
      s.create_group(gk);
      s.set_attr(gk, "used", std::int64_t{0});
    } else {
      write_average(s, p, gk, correlate::epoch_average(series, spans, po, sel));
    }
    s.set_attr(gk, "size_low", edges[k]);
    s.set_attr(gk, "size_high", edges[k + 1]);
    s.set_attr(gk, "events", static_cast<std::int64_t>(sel.size()));
  }
}

// Predictive power: how well each measure announces the slip to come (ROC AUC over the
// stick frames, label = a slip starts within the horizon; DeLong's interval, and the
// block bootstrap's when asked, which is the honest one for autocorrelated series).
void store_prediction(Store& s, const RunDescription& d, const Plan& p, const std::string& name,
                      const std::vector<correlate::EventSpan>& spans) {
  const auto series = analysed_series(s, d, p, name);
  correlate::PredictionOptions po;
  po.horizon = static_cast<std::size_t>(d.predict_horizon);
  po.bootstrap = static_cast<std::size_t>(d.predict_bootstrap);
  po.seed = d.events_seed.value_or(d.seed);
  po.block = static_cast<std::size_t>(d.events_block);
  po.level = d.events_level;
  const std::string g = "/events/predict/" + name;
  s.create_group(g);
  try {
    const auto r = correlate::slip_predictive_power(series, spans, po);
    s.set_attr(g, "auc", r.roc.auc);
    s.set_attr(g, "std_error", r.roc.std_error);
    s.set_attr(g, "ci_low", r.roc.ci_low);
    s.set_attr(g, "ci_high", r.roc.ci_high);
    s.set_attr(g, "positives", static_cast<std::int64_t>(r.roc.positives));
    s.set_attr(g, "negatives", static_cast<std::int64_t>(r.roc.negatives));
    s.set_attr(g, "samples", static_cast<std::int64_t>(r.samples));
    if (d.predict_bootstrap > 0) {
      s.set_attr(g, "boot_low", r.boot_low);
      s.set_attr(g, "boot_high", r.boot_high);
    }
  } catch (const io::InputError& e) {  // e.g. no slip, or no stick frame: said, kept, not fatal
    io::log_warn((d.file.empty() ? "" : d.file + ": ") + "events.predict " + name + ": " + e.what());
    s.set_attr(g, "error", std::string(e.what()));
  }
  s.set_attr(g, "horizon", std::int64_t{d.predict_horizon});
  s.set_attr(g, "level", d.events_level);
  s.set_attr(g, "derivative", std::int64_t{d.events_derivative});
  if (d.predict_bootstrap > 0) {
    s.set_attr(g, "bootstrap", std::int64_t{d.predict_bootstrap});
    s.set_attr(g, "block", std::int64_t{d.events_block});  // 0: 10 horizon
    s.set_attr(g, "seed", static_cast<std::int64_t>(po.seed));
  }
}

// Slips detected on the velocity signal, the series averaged around them, and how well
// each series predicts them.
void events(Store& s, const RunDescription& d, const Plan& p) {
  auto v = read_series(s, d.events_velocity);
  auto t = s.read<double>("/frames/time");
  correlate::SlipEventOptions eo;
  eo.coarse_threshold = d.events_coarse;
  eo.merge_fraction = d.events_merge_fraction;
  eo.min_size_fraction = d.events_min_size_fraction;
  eo.raw = d.events_raw;
  eo.min_samples = static_cast<std::size_t>(d.events_min_samples);
  std::vector<double> position;  // events.position: the slip size is this signal's travel
  if (!d.events_position.empty()) position = read_series(s, d.events_position);
  auto det = correlate::detect_slip_events(v, eo, t, 1.0, position);
  const auto spans = store_slips(s, d, det, t);
  const SizeGroups groups = size_groups(d, det);
  for (const auto& name : d.events_series) store_aligned(s, d, p, name, spans, groups);
  for (const auto& name : d.predict_series) store_prediction(s, d, p, name, spans);
}


}  // namespace

void run_analysis(Store& s, const RunDescription& d, const Plan& p, int threads, bool progress) {
  if (p.heatmap) heatmap(s, d, p, threads, progress);
  correlations(s, d, p, progress);
  if (!d.events_velocity.empty()) events(s, d, p);
}

}  // namespace forcescape::pipeline
