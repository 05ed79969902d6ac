// forcescape epoch: event-aligned averages and predictive power (ROC AUC).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <span>
#include <string_view>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "forcescape/common/split.hpp"
#include "forcescape/correlate/epoch_average.hpp"
#include "forcescape/correlate/lag_correlation.hpp"
#include "forcescape/correlate/moving_correlation.hpp"
#include "forcescape/correlate/predictive_power.hpp"
#include "forcescape/correlate/resample.hpp"
#include "forcescape/correlate/series_table.hpp"
#include "forcescape/correlate/slip_events.hpp"
#include "forcescape/correlate/surrogates.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/io/log.hpp"
#include "forcescape/io/output_file.hpp"

#include "correlate_common.hpp"

namespace forcescape::cli {

using namespace corr;  // NOLINT: the shared pieces of the time-series commands
using io::format_double;
using io::InputError;

namespace {
constexpr const char* kEpochHelp = R"(usage: forcescape epoch SERIES.csv --events EVENTS.csv --before A --after B [options]

Event-aligned (superposed-epoch) average of a series over offsets -A..B samples around
the event starts (the thesis' Ch. 4). EVENTS.csv is what `forcescape events` writes (the
columns start and end are used; size for --size-groups/--size-edges); sample indices
refer to the data rows of SERIES.csv, so both must come from the same record or grid.
An event is left out when its window runs off the series, runs back into the previous
slip, or holds a missing value; each one left out is counted on stderr and listed with
--excluded F. Writes CSV group,offset,offset_seconds,n,mean,std,sem (group 0: all
events; 1, 2, ... the slip-size groups when split; std is the sample std over events).

options:
  --events F           events CSV (required)
  --before A, --after B   window in samples (required)
  --column C           series column by name or 1-based position (multi-column files)
  --rate HZ            sample rate for offset_seconds and derivatives (default 1)
  --derivative         average the time derivative (central differences) instead
  --keep-into-previous do not drop windows that run into the previous slip
  --exclude-into-next  also drop windows whose post-part reaches the next slip start
  --size-groups N      also average per slip-size group (N equal-count groups)
  --size-edges E0,E1,...   ... or per group between the given size edges
  --excluded F         write event,start,reason for every event left out
  --auc-horizon H[,H2,...]
                       predictive power: ROC AUC of the (derivative of the) series at
                       stick samples t for "a slip starts within (t, t + H]", with
                       DeLong's interval; written to --auc-out F (default stderr)
  --auc-out F          file for the AUC rows
  --bootstrap N        also a block-bootstrap interval from N replicates (default 0)
  --block L            bootstrap block length in samples (default 10 H)
  --seed S             bootstrap seed (default 1)
  --level P            confidence level (default 0.95)
  --out F              output file (default stdout)
)";

std::vector<double> parse_double_list(const std::string& s, const std::string& option) {
  std::vector<double> out;
  std::vector<std::string_view> fields = common::split_fields(s, ',');
  if (fields.back().empty()) fields.pop_back();  // "1,2," is 1, 2 (and "" is no number)
  for (const std::string_view f : fields) {
    const std::string tok(f);
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (tok.empty() || *end != '\0' || !std::isfinite(v))
      throw UsageError("--" + option + ": '" + tok + "' is not a number");
    out.push_back(v);
  }
  return out;
}

void append_epoch(std::string& out, const std::string& group, const fc::EpochAverage& e, double rate) {
  for (std::size_t j = 0; j < e.mean.size(); ++j) {
    const auto off = e.first_offset + static_cast<std::ptrdiff_t>(j);
    out += group + "," + std::to_string(off) + "," + format_double(static_cast<double>(off) / rate) + "," +
           std::to_string(e.events_used) + "," + io::format_or_empty(e.mean[j]) + "," + io::format_or_empty(e.std[j]) + "," + io::format_or_empty(e.sem[j]) +
           "\n";
  }
}

// EVENTS.csv's start and end columns as sample indices of the series (samples long).
std::vector<fc::EventSpan> read_events(const fc::SeriesTable& et, const std::string& ef, const std::string& sf,
                                       const std::vector<double>& x) {
  const auto starts = et.column("start"), ends = et.column("end");
  std::vector<fc::EventSpan> ev;
  for (std::size_t i = 0; i < et.rows(); ++i) {
    const double s = starts[i], e = ends[i];
    if (!(s >= 0 && e >= s && s == std::floor(s) && e == std::floor(e)))
      throw InputError(ef + ":" + std::to_string(et.line[i]) + ": start/end must be sample indices, start <= end");
    if (s >= static_cast<double>(x.size()))
      throw InputError(ef + ":" + std::to_string(et.line[i]) + ": event start " + format_double(s) +
                       " is beyond the series (" + std::to_string(x.size()) + " samples in " + sf + ")");
    if (!ev.empty() && static_cast<std::size_t>(s) < ev.back().start)
      throw InputError(ef + ":" + std::to_string(et.line[i]) + ": events not sorted by start");
    ev.push_back({static_cast<std::size_t>(s), static_cast<std::size_t>(e)});
  }
  return ev;
}

// --size-groups / --size-edges: the averages of each slip-size group, as groups 1..K.
void append_size_groups(std::string& out, const Args& a, const fc::SeriesTable& et, const std::string& ef,
                        const std::vector<double>& x, const std::vector<fc::EventSpan>& ev, const fc::EpochOptions& o,
                        double rate) {
  const auto sizes = et.column("size");
  const std::vector<double> edges =
      a.has("size-edges") ? parse_double_list(*a.get("size-edges"), "size-edges")
                          : naming(ef, [&] { return fc::quantile_edges(sizes, count_option(a, "size-groups", 2, 1)); });
  const std::vector<int> g = naming(ef, [&] { return fc::bin_by_edges(sizes, edges); });
  std::string edge_text;
  for (std::size_t k = 0; k + 1 < edges.size(); ++k) {
    std::vector<std::size_t> sel;
    for (std::size_t i = 0; i < g.size(); ++i)
      if (g[i] == static_cast<int>(k)) sel.push_back(i);
    const std::string name = std::to_string(k + 1);
    edge_text += " group " + name + " [" + format_double(edges[k]) + ", " + format_double(edges[k + 1]) +
                 (k + 2 == edges.size() ? "]" : ")") + ": " + std::to_string(sel.size()) + " events;";
    if (sel.empty()) continue;
    append_epoch(out, name, fc::epoch_average(x, ev, o, sel), rate);
  }
  io::log_info("epoch: size groups:" + edge_text);
}

// --auc-horizon: the slip predictive power's rows, one per horizon.
std::string auc_rows(const Args& a, const std::string& horizons, double level, double rate, const std::string& sf,
                     const std::string& ef, const std::vector<double>& x, const std::vector<fc::EventSpan>& ev) {
  std::string auc;
  auc = "horizon,horizon_seconds,auc,std_error,ci_low,ci_high,boot_low,boot_high,positives,negatives,samples\n";
  for (double h : parse_double_list(horizons, "auc-horizon")) {
    if (!(h >= 1) || h != std::floor(h)) throw UsageError("--auc-horizon: horizons are whole samples >= 1");
    fc::PredictionOptions po;
    po.horizon = static_cast<std::size_t>(h);
    po.level = level;
    po.bootstrap = count_option(a, "bootstrap", 0, 0);
    po.block = count_option(a, "block", 0, 0);
    po.seed = count_option(a, "seed", 1, 0);
    const auto p = naming(sf + ", " + ef, [&] { return fc::slip_predictive_power(x, ev, po); });
    auc += std::to_string(po.horizon) + "," + format_double(h / rate) + "," + format_double(p.roc.auc) + "," +
           format_double(p.roc.std_error) + "," + format_double(p.roc.ci_low) + "," +
           format_double(p.roc.ci_high) + "," + io::format_or_empty(p.boot_low) + "," + io::format_or_empty(p.boot_high) + "," +
           std::to_string(p.roc.positives) + "," + std::to_string(p.roc.negatives) + "," +
           std::to_string(p.samples) + "\n";
  }
  return auc;
}
}  // namespace

int cmd_epoch(const Argv& argv) {
  const Args a(argv,
               {"events", "before", "after", "column", "rate", "size-groups", "size-edges", "excluded",
                "auc-horizon", "auc-out", "bootstrap", "block", "seed", "level", "out"},
               {"derivative", "keep-into-previous", "exclude-into-next"});
  if (a.help()) {
    std::fputs(kEpochHelp, stdout);
    return 0;
  }
  if (a.positional().size() != 1) throw UsageError("expected one series file SERIES.csv");
  if (!a.has("events")) throw UsageError("--events EVENTS.csv is required");
  if (!a.has("before") || !a.has("after")) throw UsageError("--before A and --after B are required");
  if (a.has("size-groups") && a.has("size-edges")) throw UsageError("--size-groups or --size-edges, not both");
  fc::EpochOptions o;
  o.before = count_option(a, "before", 0, 0);
  o.after = count_option(a, "after", 0, 0);
  o.exclude_into_previous = !a.flag("keep-into-previous");
  o.exclude_into_next = a.flag("exclude-into-next");
  const double rate = positive_option(a, "rate", 1.0);
  const double level = a.get_double("level", 0.95);
  if (!(level > 0 && level < 1)) throw UsageError("--level must be in (0, 1)");

  const std::string& sf = a.positional()[0];
  const std::string ef = *a.get("events");
  const fc::SeriesTable st = fc::read_series_table(sf);
  std::vector<double> x = st.columns[pick_column(st, a.get("column"))];
  if (a.flag("derivative")) x = naming(sf, [&] { return fc::derivative(x, 1.0 / rate); });

  const fc::SeriesTable et = fc::read_series_table(ef);
  const std::vector<fc::EventSpan> ev = read_events(et, ef, sf, x);

  const auto all = naming(sf + ", " + ef, [&] { return fc::epoch_average(x, ev, o); });
  std::string out = "group,offset,offset_seconds,n,mean,std,sem\n";
  append_epoch(out, "0", all, rate);
  std::string excluded = "event,start,reason\n";
  std::map<std::string, std::size_t> reasons;
  for (const auto& e : all.excluded) {
    excluded += std::to_string(e.event) + "," + std::to_string(ev[e.event].start) + "," + fc::to_string(e.reason) + "\n";
    ++reasons[fc::to_string(e.reason)];
  }
  if (a.has("size-groups") || a.has("size-edges")) append_size_groups(out, a, et, ef, x, ev, o, rate);

  std::string auc;
  if (auto hs = a.get("auc-horizon")) auc = auc_rows(a, *hs, level, rate, sf, ef, x, ev);

  if (auto f = a.get("excluded")) write_file(*f, excluded);
  if (!auc.empty()) {
    if (auto f = a.get("auc-out")) write_file(*f, auc);
    else std::fputs(auc.c_str(), stderr);
  }
  write_output(a, out);
  std::string r;
  for (const auto& [k, v] : reasons) r += (r.empty() ? "" : ", ") + k + " " + std::to_string(v);
  io::log_info("epoch: " + std::to_string(all.events_used) + " of " + std::to_string(ev.size()) +
               " events averaged" + (r.empty() ? std::string() : "; left out: " + r));
  return 0;
}

}  // namespace forcescape::cli
