// forcescape movcorr: moving-window correlation.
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

}  // namespace forcescape::cli
