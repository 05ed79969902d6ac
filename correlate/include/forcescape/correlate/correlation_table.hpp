// The correlation tables, declared once (issue 15: one owner per output table): a lag
// correlation's per-lag table (lag, lag_seconds, r) and its summary (the peak, the
// white-noise bands, the surrogate test). They are written alike by `forcescape xcorr`
// (the per-lag CSV and the --peak row: the command contract, docs/cli.md), by a run's
// store (/correlation/X__Y: one dataset per per-lag column, the summary as attributes
// of the same names; docs/store.md) and by `forcescape export` (correlation_X__Y.csv,
// and correlations.csv: x, y, the summary's columns, error); the report reads the
// attributes by these names. tests/pipeline/tables_test.py writes both tables through
// every path and compares names and values.
//
// Numbers are written through the one formatter (shortest round trip); NaN and a field
// a correlation does not have (the surrogate test's, without one) are empty.
#pragma once
#include <cstdint>
#include <span>
#include <string>

#include "forcescape/common/number_format.hpp"
#include "forcescape/correlate/lag_correlation.hpp"
#include "forcescape/correlate/surrogates.hpp"

namespace forcescape::correlate {

// ---- the per-lag table: one row per lag k = -K..K ----
inline constexpr const char* kLagColumn = "lag";                 // k, in samples
inline constexpr const char* kLagSecondsColumn = "lag_seconds";  // k at the series' rate
inline constexpr const char* kRColumn = "r";                     // r_xy(k)

// "lag,lag_seconds,r" (no newline).
inline std::string lag_table_header() {
  return std::string(kLagColumn) + ',' + kLagSecondsColumn + ',' + kRColumn;
}
// One row, with its newline.
inline void append_lag_row(std::string& out, std::int64_t lag, double lag_seconds, double r) {
  out += std::to_string(lag);
  out += ',';
  out += common::format_or_empty(lag_seconds);
  out += ',';
  out += common::format_or_empty(r);
  out += '\n';
}

// ---- the summary: one row per correlation ----
struct CorrelationSummary {
  std::int64_t peak_lag = 0;     // the lag of the largest |r| (the smaller |lag| on a tie)
  double peak_lag_seconds = 0;
  double peak_r = 0;
  std::int64_t n = 0;            // samples correlated
  double level = 0.95;           // confidence level of the bands
  double white_noise_band = 0;   // z((1 + level) / 2) / sqrt(n)
  double white_noise_band_all_lags = 0;  // the same, Bonferroni over the 2K + 1 lags
  // The surrogate test (surrogates.hpp), when there is one.
  bool has_surrogate_test = false;
  std::string surrogate;         // "phase" or "block"
  std::int64_t surrogates = 0;   // how many
  double surrogate_band = 0;     // the level-quantile of the surrogates' max |r|
  double surrogate_p = 0;        // p-value of the observed max |r|
};

// A summary field: its name and its member (exactly one of the three set).
struct SummaryField {
  const char* name;
  bool surrogate_test;  // present only with a surrogate test
  std::int64_t CorrelationSummary::*integer;
  double CorrelationSummary::*real;
  std::string CorrelationSummary::*text;
};

// Every field, in the order of the --peak row and of correlations.csv.
inline constexpr SummaryField kCorrelationSummaryFields[] = {
    {"peak_lag", false, &CorrelationSummary::peak_lag, nullptr, nullptr},
    {"peak_lag_seconds", false, nullptr, &CorrelationSummary::peak_lag_seconds, nullptr},
    {"peak_r", false, nullptr, &CorrelationSummary::peak_r, nullptr},
    {"n", false, &CorrelationSummary::n, nullptr, nullptr},
    {"level", false, nullptr, &CorrelationSummary::level, nullptr},
    {"white_noise_band", false, nullptr, &CorrelationSummary::white_noise_band, nullptr},
    {"white_noise_band_all_lags", false, nullptr, &CorrelationSummary::white_noise_band_all_lags, nullptr},
    {"surrogate", true, nullptr, nullptr, &CorrelationSummary::surrogate},
    {"surrogates", true, &CorrelationSummary::surrogates, nullptr, nullptr},
    {"surrogate_band", true, nullptr, &CorrelationSummary::surrogate_band, nullptr},
    {"surrogate_p", true, nullptr, &CorrelationSummary::surrogate_p, nullptr},
};
inline std::span<const SummaryField> correlation_summary_fields() noexcept { return kCorrelationSummaryFields; }

// "peak_lag,peak_lag_seconds,...,surrogate_p" (no newline).
inline std::string correlation_summary_header() {
  std::string out;
  for (const auto& f : kCorrelationSummaryFields) {
    if (!out.empty()) out += ',';
    out += f.name;
  }
  return out;
}

// The summary's fields, comma-separated (no newline): integers as integers, NaN and the
// surrogate test's fields without one empty.
inline void append_correlation_summary_row(std::string& out, const CorrelationSummary& s) {
  bool first = true;
  for (const auto& f : kCorrelationSummaryFields) {
    if (!first) out += ',';
    first = false;
    if (f.surrogate_test && !s.has_surrogate_test) continue;
    if (f.integer) out += std::to_string(s.*f.integer);
    else if (f.real) out += common::format_or_empty(s.*f.real);
    else out += s.*f.text;
  }
}

// The summary of r(lag) at `level`, the peak's lag in seconds by lag_seconds(k) (k / rate
// for the command, k times the frame spacing in a run). Throws as correlation_peak.
template <class LagSeconds>
CorrelationSummary correlation_summary(const LagCorrelation& c, double level, LagSeconds lag_seconds) {
  const CorrelationPeak peak = correlation_peak(c);
  CorrelationSummary s;
  s.peak_lag = static_cast<std::int64_t>(peak.lag);
  s.peak_lag_seconds = lag_seconds(peak.lag);
  s.peak_r = peak.r;
  s.n = static_cast<std::int64_t>(c.n);
  s.level = level;
  s.white_noise_band = white_noise_band(c.n, level);
  s.white_noise_band_all_lags = white_noise_band_all_lags(c.n, c.max_lag, level);
  return s;
}

// The surrogate test's fields: kind "phase" or "block".
inline void add_surrogate_test(CorrelationSummary& s, const std::string& kind, const SurrogateTest& t) {
  s.has_surrogate_test = true;
  s.surrogate = kind;
  s.surrogates = static_cast<std::int64_t>(t.count);
  s.surrogate_band = t.band;
  s.surrogate_p = t.p_value;
}

}  // namespace forcescape::correlate
