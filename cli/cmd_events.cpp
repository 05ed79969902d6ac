// forcescape events: slip events of a velocity (or force) record.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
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
constexpr const char* kEventsHelp = R"(usage: forcescape events V.csv [options]

Slip events from a wall or slider velocity series by the thesis' two-stage threshold:
a coarse threshold v_c (default: the mean velocity, i.e. the drive speed in steady
state) splits stick from slip; the start threshold is v_s = mean + std of the velocity
over the stick samples (v <= v_c). A candidate is a run of samples above v_s that passes
v_c; it starts at the run's first sample and ends at the first sample back at or below
v_s. A slip is a stress drop: the wall outruns the drive, and the spring unloads by K
times the excess travel (travel - v_c * duration). So by default candidates separated
by a pause in which the drive regains less than half of the smaller one's excess are
merged into one slip, and a slip must unload (excess > 0: bumps at the drive speed,
creep before a slip and ringing after one are not slips) by at least a tenth of the
largest slip (docs/correlate.md, "Slip events"). Indices are 0-based data rows of V.csv.
Writes CSV event,start,end,peak,start_time,end_time,duration,size,peak_velocity,truncated
(size: travel of the position column over [start, end], or the integral of v dt;
truncated = 1 when the record starts or ends inside the slip). Thresholds go to stderr.

options:
  --column C           velocity column by name or 1-based position (multi-column files)
  --time-column C      sample times (otherwise --rate)
  --rate HZ            sample rate when there is no time column (default 1)
  --position-column C  position column for the slip size (travel)
  --coarse V           coarse threshold v_c (default: mean velocity)
  --min-samples N      drop candidates shorter than N samples (default 1)
  --merge-fraction F   merge when the drive regains less than F of the smaller excess
                       travel between two candidates (default 0.5; 0: never)
  --min-size-fraction F  drop slips whose excess travel is below F of the largest
                       (default 0.1; 0: every slip that unloads)
  --raw                every candidate, as the thesis' two thresholds alone give them
                       (no merging, no unloading or size rule)
  --stats F            write count/mean/std/min/median/max of size and duration to F
  --out F              output file (default stdout)
)";

std::string stats_row(const std::string& name, std::vector<double> v) {
  if (v.empty()) return name + ",0,,,,,\n";
  std::sort(v.begin(), v.end());
  double m = 0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  double q = 0;
  for (double x : v) q += (x - m) * (x - m);
  const double sd = v.size() > 1 ? std::sqrt(q / static_cast<double>(v.size() - 1)) : NAN;
  const std::size_t h = v.size() / 2;
  const double med = v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
  return name + "," + std::to_string(v.size()) + "," + io::format_or_empty(m) + "," + io::format_or_empty(sd) + "," + io::format_or_empty(v.front()) +
         "," + io::format_or_empty(med) + "," + io::format_or_empty(v.back()) + "\n";
}
}  // namespace

int cmd_events(const Argv& argv) {
  const Args a(argv,
               {"column", "time-column", "rate", "position-column", "coarse", "min-samples", "merge-fraction",
                "min-size-fraction", "stats", "out"},
               {"raw"});
  if (a.help()) {
    std::fputs(kEventsHelp, stdout);
    return 0;
  }
  if (a.positional().size() != 1) throw UsageError("expected one velocity file V.csv");
  const std::string& vf = a.positional()[0];
  const fc::SeriesTable t = fc::read_series_table(vf);
  const std::size_t vc = pick_column(t, a.get("column"));
  refuse_missing(t, vc);
  std::span<const double> time, pos;
  if (auto c = a.get("time-column")) {
    const std::size_t tc = pick_column(t, c);
    require_increasing(t, tc);
    time = t.columns[tc];
  }
  if (auto c = a.get("position-column")) {
    const std::size_t pc = pick_column(t, c);
    refuse_missing(t, pc);
    pos = t.columns[pc];
  }
  const double rate = positive_option(a, "rate", 1.0);
  fc::SlipEventOptions o;
  if (a.has("coarse")) o.coarse_threshold = a.get_double("coarse", 0);
  o.min_samples = count_option(a, "min-samples", 1, 1);
  o.merge_fraction = a.get_double("merge-fraction", o.merge_fraction);
  if (!(o.merge_fraction >= 0)) throw UsageError("--merge-fraction must be >= 0");
  o.min_size_fraction = a.get_double("min-size-fraction", o.min_size_fraction);
  if (!(o.min_size_fraction >= 0 && o.min_size_fraction <= 1))
    throw UsageError("--min-size-fraction must be in [0, 1]");
  o.raw = a.flag("raw");
  if (o.raw && (a.has("merge-fraction") || a.has("min-size-fraction")))
    throw UsageError("--raw keeps every candidate: drop --merge-fraction / --min-size-fraction");
  const auto d = naming(vf, [&] { return fc::detect_slip_events(t.columns[vc], o, time, rate, pos); });
  auto t_of = [&](std::size_t i) { return time.empty() ? static_cast<double>(i) / rate : time[i]; };
  std::string out = std::string(fc::slip_event_header()) + "\n";
  std::vector<double> sizes, durations;
  for (std::size_t i = 0; i < d.events.size(); ++i) {
    const auto& e = d.events[i];
    fc::append_slip_event_row(out, i, e, t_of(e.start), t_of(e.end));
    if (!e.truncated) {
      sizes.push_back(e.size);
      durations.push_back(e.duration);
    }
  }
  if (auto f = a.get("stats"))
    write_file(*f, "quantity,count,mean,std,min,median,max\n" + stats_row("size", sizes) +
                       stats_row("duration", durations));
  write_output(a, out);
  io::log_info("events: " + std::to_string(d.events.size()) + " slip events; coarse threshold " +
               format_double(d.coarse_threshold) + ", stick mean " + format_double(d.stick_mean) +
               " std " + format_double(d.stick_std) + " over " + std::to_string(d.stick_samples) +
               " samples, start threshold " + format_double(d.start_threshold) +
               (o.raw ? "; raw: every candidate"
                      : "; " + std::to_string(d.candidates) + " candidates: " + std::to_string(d.merged) +
                            " merged into the slip before, " + std::to_string(d.not_unloading) +
                            " unloading nothing, " + std::to_string(d.too_small) + " below " +
                            format_double(o.min_size_fraction) + " of the largest"));
  return 0;
}

}  // namespace forcescape::cli
