// The time-series subcommands: xcorr (lag cross-correlation, docs/cli.md contract), movcorr
// (moving-window correlation), events (slip events) and epoch (event-aligned averages
// and predictive power). Each parses, reads CSV through correlate's reader, calls the
// library and writes CSV; summaries go to stderr. Library: correlate/*.hpp.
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

namespace forcescape::cli {

namespace {

namespace fc = forcescape::correlate;
using io::format_double;
using io::InputError;

// ---- shared pieces -------------------------------------------------------------------

// Written in one piece at the end (aside, then renamed: io/output_file.hpp), so a failed
// run leaves the previous file, or none.
void write_file(const std::string& path, const std::string& text) {
  io::OutputFile o(path);
  o.write(text);
  o.commit();
}

// Results go to --out F, or stdout.
void write_output(const Args& a, const std::string& text) { write_file(a.get_or("out", "-"), text); }


double positive_option(const Args& a, const std::string& name, double fallback) {
  const double v = a.get_double(name, fallback);
  if (!(v > 0)) throw UsageError("--" + name + " must be > 0");
  return v;
}

std::size_t count_option(const Args& a, const std::string& name, long long fallback, long long min) {
  const long long v = a.get_int(name, fallback);
  if (v < min) throw UsageError("--" + name + " must be >= " + std::to_string(min));
  return static_cast<std::size_t>(v);
}

// A series must not be constant (or all missing) for a correlation: say which file.
void require_variation(const std::string& file, std::span<const double> v) {
  double lo = INFINITY, hi = -INFINITY;
  for (double x : v)
    if (!std::isnan(x)) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  if (!(hi > lo)) throw InputError(file + ": correlation undefined: the series is constant");
}

fc::NanPolicy nan_policy(const Args& a) {
  const std::string s = a.get_or("nan", "refuse");
  if (s == "refuse") return fc::NanPolicy::refuse;
  if (s == "skip") return fc::NanPolicy::skip;
  throw UsageError("--nan: expected refuse or skip");
}

// Missing values are refused here, where the file and line are known.
void refuse_missing(const fc::SeriesTable& t, std::size_t column) {
  const auto v = t.series(column);
  for (std::size_t i = 0; i < v.size(); ++i)
    if (std::isnan(v[i]))
      throw InputError(t.path + ":" + std::to_string(t.line[i]) + ": missing value in column '" +
                       t.names[column] + "' (use --nan skip to skip gaps)");
}

// A time column must increase strictly: name the file, line and column where it does not
// (events gave negative durations on a decreasing one; align said only "source").
void require_increasing(const fc::SeriesTable& t, std::size_t column) {
  refuse_missing(t, column);
  const auto v = t.series(column);
  for (std::size_t i = 1; i < v.size(); ++i)
    if (!(v[i] > v[i - 1]))
      throw InputError(t.path + ":" + std::to_string(t.line[i]) + ": time column '" + t.names[column] + "': " +
                       io::format_number(v[i], 10) + " after " + io::format_number(v[i - 1], 10) + " (line " +
                       std::to_string(t.line[i - 1]) + "): times must be strictly increasing");
}

// The one column to use from a file: --x-column/--y-column when given, else the file
// must have exactly one.
std::size_t pick_column(const fc::SeriesTable& t, const std::optional<std::string>& name) {
  if (!name && t.columns.size() != 1)
    throw InputError(t.path + ": has " + std::to_string(t.columns.size()) +
                     " columns; choose one with the column option (name or 1-based position)");
  const std::size_t i = name ? t.index_of(*name) : 0;
  t.series(i);  // a text column is an error here, naming its first non-number
  return i;
}

// Rethrows a library error with the input files named, so the CLI's line says where.
template <class F>
auto naming(const std::string& files, F&& f) {
  try {
    return f();
  } catch (const InputError& e) {
    throw InputError(files + ": " + e.what());
  }
}

// ---- xcorr ---------------------------------------------------------------------------

constexpr const char* kXcorrHelp = R"(usage: forcescape xcorr X.csv Y.csv --max-lag K [options]

Lag cross-correlation r_xy(k), k = -K..K, as R's ccf(x, y) and the thesis' Eq. 3.1-3.2:
  c_xy(k) = (1/n) sum_t (x_t - mean x)(y_{t-k} - mean y),  r = c_xy / (s_x s_y).
Positive k pairs x with earlier y: y leads x by k samples (k / rate seconds).
X.csv, Y.csv: one numeric column each (a header line allowed), equal lengths.
Writes CSV lag,lag_seconds,r to --out F or stdout; the peak goes to stderr.

options:
  --max-lag K          largest lag in samples (required; clamped to n - 1)
  --rate HZ            sample rate for lag_seconds (default 1: lag_seconds = lag)
  --out F              output file (default stdout)
  --x-column C         column of X.csv by name or 1-based position (multi-column files)
  --y-column C         the same for Y.csv
  --method M           auto (default), direct or fft; they agree to ~1e-14
  --nan refuse|skip    missing values (empty, NaN, NA): refuse (default) or skip them
                       as R's na.action = na.pass does
  --x-time C, --y-time C
                       time columns: put both series on a uniform grid at --rate over
                       their common time range first (linear interpolation, never
                       extrapolated; the overlap used is reported). Needs --rate.
  --peak F             write the peak and its significance as one CSV row to F
  --level P            confidence level of the bands (default 0.95)
  --surrogates N       also test the peak against N surrogates of Y that keep its
                       autocorrelation (p-value of max |r| over the lags)
  --surrogate phase|block
                       phase-randomised (default) or block-shuffled surrogates
  --block L            block length for block surrogates (default sqrt(n))
  --seed S             seed of the surrogates (default 1; same seed, same result)
)";

}  // namespace

int cmd_xcorr(const Argv& argv) {
  const Args a(argv,
               {"max-lag", "rate", "out", "x-column", "y-column", "method", "nan", "x-time", "y-time",
                "peak", "level", "surrogates", "surrogate", "block", "seed"},
               {});
  if (a.help()) {
    std::fputs(kXcorrHelp, stdout);
    return 0;
  }
  if (a.positional().size() != 2) throw UsageError("expected two series files X.csv Y.csv");
  if (!a.has("max-lag")) throw UsageError("--max-lag K is required");
  const long long K = a.get_int("max-lag", 0);
  if (K < 0) throw UsageError("--max-lag must be >= 0");
  const double rate = positive_option(a, "rate", 1.0);
  const double level = a.get_double("level", 0.95);
  if (!(level > 0 && level < 1)) throw UsageError("--level must be in (0, 1)");
  fc::LagCorrelationOptions opt;
  opt.max_lag = static_cast<std::ptrdiff_t>(K);
  opt.nan = nan_policy(a);
  const std::string method = a.get_or("method", "auto");
  if (method == "auto") opt.method = fc::CorrelationMethod::automatic;
  else if (method == "direct") opt.method = fc::CorrelationMethod::direct;
  else if (method == "fft") opt.method = fc::CorrelationMethod::fft;
  else throw UsageError("--method: expected auto, direct or fft");
  if (a.has("x-time") != a.has("y-time")) throw UsageError("--x-time and --y-time go together");
  if (a.has("x-time") && !a.has("rate")) throw UsageError("--x-time/--y-time need --rate");

  const std::string& xf = a.positional()[0];
  const std::string& yf = a.positional()[1];
  const fc::SeriesTable tx = fc::read_series_table(xf), ty = fc::read_series_table(yf);
  const std::size_t cx = pick_column(tx, a.get("x-column")), cy = pick_column(ty, a.get("y-column"));
  if (opt.nan == fc::NanPolicy::refuse) {
    refuse_missing(tx, cx);
    refuse_missing(ty, cy);
  }
  std::vector<double> x = tx.columns[cx], y = ty.columns[cy];
  if (a.has("x-time")) {
    require_increasing(tx, tx.index_of(*a.get("x-time")));
    require_increasing(ty, ty.index_of(*a.get("y-time")));
    fc::AlignOptions al;
    al.rate = rate;
    const auto aligned = naming(xf + ", " + yf, [&] {
      return fc::align(tx.column(*a.get("x-time")), x, ty.column(*a.get("y-time")), y, al);
    });
    x = aligned.a;
    y = aligned.b;
    io::log_info("xcorr: aligned onto " + std::to_string(x.size()) + " samples at " +
                 format_double(rate) + " Hz over the overlap [" + format_double(aligned.overlap.begin) +
                 ", " + format_double(aligned.overlap.end) + "]");
  } else if (x.size() != y.size()) {
    throw InputError(xf + ", " + yf + ": unequal lengths (" + std::to_string(x.size()) + " and " +
                     std::to_string(y.size()) + " samples)");
  }
  require_variation(xf, x);
  require_variation(yf, y);
  const fc::LagCorrelation c = naming(xf + ", " + yf, [&] { return fc::lag_correlation(x, y, opt); });

  std::string out = "lag,lag_seconds,r\n";
  for (std::size_t i = 0; i < c.r.size(); ++i) {
    const auto k = c.lag(i);
    out += std::to_string(k) + "," + format_double(static_cast<double>(k) / rate) + "," + io::format_or_empty(c.r[i]) + "\n";
  }

  const fc::CorrelationPeak peak = naming(xf + ", " + yf, [&] { return fc::correlation_peak(c); });
  const double band = fc::white_noise_band(c.n, level);
  const double band_all = fc::white_noise_band_all_lags(c.n, c.max_lag, level);
  std::string summary = "xcorr: peak r = " + format_double(peak.r) + " at lag " +
                        std::to_string(peak.lag) + " (" +
                        format_double(static_cast<double>(peak.lag) / rate) +
                        " s); white-noise band +-" + format_double(band) + " (all lags: +-" +
                        format_double(band_all) + ")";
  std::string peak_row = std::to_string(peak.lag) + "," +
                         format_double(static_cast<double>(peak.lag) / rate) + "," +
                         format_double(peak.r) + "," + std::to_string(c.n) + "," +
                         format_double(level) + "," + format_double(band) + "," + format_double(band_all);
  if (a.has("surrogates")) {
    fc::SurrogateOptions so;
    so.count = count_option(a, "surrogates", 199, 1);
    const std::string kind = a.get_or("surrogate", "phase");
    if (kind == "phase") so.kind = fc::SurrogateKind::phase;
    else if (kind == "block") so.kind = fc::SurrogateKind::block;
    else throw UsageError("--surrogate: expected phase or block");
    so.block = count_option(a, "block", 0, 0);
    so.seed = static_cast<std::uint64_t>(a.get_int("seed", 1));
    so.level = level;
    const auto t = naming(yf, [&] { return fc::surrogate_test(x, y, opt, so); });
    summary += "; " + kind + " surrogates (" + std::to_string(so.count) + "): p = " +
               format_double(t.p_value) + ", band " + format_double(t.band);
    peak_row += "," + kind + "," + std::to_string(so.count) + "," + format_double(t.band) + "," +
                format_double(t.p_value);
  } else {
    peak_row += ",,,,";
  }
  if (auto f = a.get("peak"))
    write_file(*f, "peak_lag,peak_lag_seconds,peak_r,n,level,white_noise_band,white_noise_band_all_lags,"
                   "surrogate,surrogates,surrogate_band,surrogate_p\n" + peak_row + "\n");
  write_output(a, out);
  io::log_info(summary);
  return 0;
}

// ---- movcorr -------------------------------------------------------------------------

namespace {
constexpr const char* kMovcorrHelp = R"(usage: forcescape movcorr X.csv Y.csv --window W [options]

Moving-window correlation (the thesis' Eq. 5.8-5.10): Pearson's r of x and y over a
window of W samples, every S samples, reported at the window centre t0. The window of
centre t0 covers samples t0 - floor(W/2) .. t0 - floor(W/2) + W - 1. Windows that do not
fit in the series, hold a missing value or a constant stretch are written with an empty
r and their status (off_series, missing_values, constant), never padded.
Writes CSV center,center_seconds,first,last,r,status (first/last: the window's x samples).

options:
  --window W           window length in samples (>= 2, required)
  --step S             spacing of the centres in samples (default 1)
  --first C            first centre (default 0; centres C, C + S, ... < n)
  --lag K              pair x_t with y_{t-K} inside the window (default 0)
  --rate HZ            sample rate for center_seconds (default 1)
  --x-column C, --y-column C   columns of multi-column files
  --out F              output file (default stdout)
)";
}  // namespace

int cmd_movcorr(const Argv& argv) {
  const Args a(argv, {"window", "step", "first", "lag", "rate", "x-column", "y-column", "out"}, {});
  if (a.help()) {
    std::fputs(kMovcorrHelp, stdout);
    return 0;
  }
  if (a.positional().size() != 2) throw UsageError("expected two series files X.csv Y.csv");
  if (!a.has("window")) throw UsageError("--window W is required");
  fc::MovingWindowOptions o;
  o.window = count_option(a, "window", 0, 2);
  o.step = count_option(a, "step", 1, 1);
  o.first_center = count_option(a, "first", 0, 0);
  o.lag = static_cast<std::ptrdiff_t>(a.get_int("lag", 0));
  const double rate = positive_option(a, "rate", 1.0);
  const std::string& xf = a.positional()[0];
  const std::string& yf = a.positional()[1];
  const fc::SeriesTable tx = fc::read_series_table(xf), ty = fc::read_series_table(yf);
  const auto x = tx.columns[pick_column(tx, a.get("x-column"))];
  const auto y = ty.columns[pick_column(ty, a.get("y-column"))];
  if (x.size() != y.size())
    throw InputError(xf + ", " + yf + ": unequal lengths (" + std::to_string(x.size()) + " and " +
                     std::to_string(y.size()) + " samples)");
  const auto w = naming(xf + ", " + yf, [&] { return fc::moving_correlation(x, y, o); });
  std::string out = "center,center_seconds,first,last,r,status\n";
  std::map<std::string, std::size_t> missing;
  for (const auto& c : w) {
    out += std::to_string(c.center) + "," + format_double(static_cast<double>(c.center) / rate) + "," +
           std::to_string(c.begin) + "," + std::to_string(c.end - 1) + "," + io::format_or_empty(c.r) + "," +
           fc::to_string(c.status) + "\n";
    if (c.status != fc::WindowStatus::ok) ++missing[fc::to_string(c.status)];
  }
  write_output(a, out);
  std::string m;
  for (const auto& [k, v] : missing) m += (m.empty() ? "" : ", ") + k + " " + std::to_string(v);
  io::log_info("movcorr: " + std::to_string(w.size()) + " windows" +
               (m.empty() ? std::string(", none missing") : "; missing: " + m));
  return 0;
}

// ---- events --------------------------------------------------------------------------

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

// ---- epoch ---------------------------------------------------------------------------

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
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ',')) {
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

  const auto all = naming(sf + ", " + ef, [&] { return fc::epoch_average(x, ev, o); });
  std::string out = "group,offset,offset_seconds,n,mean,std,sem\n";
  append_epoch(out, "0", all, rate);
  std::string excluded = "event,start,reason\n";
  std::map<std::string, std::size_t> reasons;
  for (const auto& e : all.excluded) {
    excluded += std::to_string(e.event) + "," + std::to_string(ev[e.event].start) + "," + fc::to_string(e.reason) + "\n";
    ++reasons[fc::to_string(e.reason)];
  }
  if (a.has("size-groups") || a.has("size-edges")) {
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

  std::string auc;
  if (auto hs = a.get("auc-horizon")) {
    auc = "horizon,horizon_seconds,auc,std_error,ci_low,ci_high,boot_low,boot_high,positives,negatives,samples\n";
    for (double h : parse_double_list(*hs, "auc-horizon")) {
      if (!(h >= 1) || h != std::floor(h)) throw UsageError("--auc-horizon: horizons are whole samples >= 1");
      fc::PredictionOptions po;
      po.horizon = static_cast<std::size_t>(h);
      po.level = level;
      po.bootstrap = count_option(a, "bootstrap", 0, 0);
      po.block = count_option(a, "block", 0, 0);
      po.seed = static_cast<std::uint64_t>(a.get_int("seed", 1));
      const auto p = naming(sf + ", " + ef, [&] { return fc::slip_predictive_power(x, ev, po); });
      auc += std::to_string(po.horizon) + "," + format_double(h / rate) + "," + format_double(p.roc.auc) + "," +
             format_double(p.roc.std_error) + "," + format_double(p.roc.ci_low) + "," +
             format_double(p.roc.ci_high) + "," + io::format_or_empty(p.boot_low) + "," + io::format_or_empty(p.boot_high) + "," +
             std::to_string(p.roc.positives) + "," + std::to_string(p.roc.negatives) + "," +
             std::to_string(p.samples) + "\n";
    }
  }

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
