// forcescape xcorr: lag cross-correlation with its significance (the docs/cli.md contract).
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
#include "forcescape/correlate/correlation_table.hpp"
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

// --max-lag, --nan and --method as the correlation's options; the time-column options
// pairing checked too.
fc::LagCorrelationOptions parse_correlation_options(const Args& a, long long K) {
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
  return opt;
}

// The two series as correlated: X's and Y's columns, on a common grid at --rate with
// --x-time/--y-time, else of equal length.
std::pair<std::vector<double>, std::vector<double>> read_pair(const Args& a, const fc::LagCorrelationOptions& opt,
                                                              double rate) {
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
  return {std::move(x), std::move(y)};
}

// --surrogates: the peak against surrogates of Y, into the summary and its stderr line.
void surrogate_part(const Args& a, const std::vector<double>& x, const std::vector<double>& y,
                    const fc::LagCorrelationOptions& opt, double level, const std::string& yf,
                    fc::CorrelationSummary& summary, std::string& said) {
  fc::SurrogateOptions so;
  so.count = count_option(a, "surrogates", 199, 1);
  const std::string kind = a.get_or("surrogate", "phase");
  if (kind == "phase") so.kind = fc::SurrogateKind::phase;
  else if (kind == "block") so.kind = fc::SurrogateKind::block;
  else throw UsageError("--surrogate: expected phase or block");
  so.block = count_option(a, "block", 0, 0);
  so.seed = count_option(a, "seed", 1, 0);
  so.level = level;
  const auto t = naming(yf, [&] { return fc::surrogate_test(x, y, opt, so); });
  fc::add_surrogate_test(summary, kind, t);
  said += "; " + kind + " surrogates (" + std::to_string(so.count) + "): p = " +
          format_double(t.p_value) + ", band " + format_double(t.band);
}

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
  const fc::LagCorrelationOptions opt = parse_correlation_options(a, K);

  const std::string& xf = a.positional()[0];
  const std::string& yf = a.positional()[1];
  const auto series = read_pair(a, opt, rate);
  const std::vector<double>& x = series.first;
  const std::vector<double>& y = series.second;
  require_variation(xf, x);
  require_variation(yf, y);
  const fc::LagCorrelation c = naming(xf + ", " + yf, [&] { return fc::lag_correlation(x, y, opt); });

  // The per-lag table and the --peak row: correlate/correlation_table.hpp.
  const auto lag_seconds = [rate](std::ptrdiff_t k) { return static_cast<double>(k) / rate; };
  std::string out = fc::lag_table_header() + "\n";
  for (std::size_t i = 0; i < c.r.size(); ++i) fc::append_lag_row(out, c.lag(i), lag_seconds(c.lag(i)), c.r[i]);

  fc::CorrelationSummary summary =
      naming(xf + ", " + yf, [&] { return fc::correlation_summary(c, level, lag_seconds); });
  std::string said = "xcorr: peak r = " + format_double(summary.peak_r) + " at lag " +
                     std::to_string(summary.peak_lag) + " (" + format_double(summary.peak_lag_seconds) +
                     " s); white-noise band +-" + format_double(summary.white_noise_band) + " (all lags: +-" +
                     format_double(summary.white_noise_band_all_lags) + ")";
  if (a.has("surrogates")) surrogate_part(a, x, y, opt, level, yf, summary, said);
  if (auto f = a.get("peak")) {
    std::string row = fc::correlation_summary_header() + "\n";
    fc::append_correlation_summary_row(row, summary);
    write_file(*f, row + "\n");
  }
  write_output(a, out);
  io::log_info(said);
  return 0;
}

}  // namespace forcescape::cli
