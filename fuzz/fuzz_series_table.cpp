// Fuzzes correlate::read_series_table (CSV or whitespace time series, quoted fields,
// header and units lines) and the lag correlation of what it reads.
#include <cmath>
#include <cstdint>
#include <string>

#include "forcescape/correlate/lag_correlation.hpp"
#include "forcescape/correlate/series_table.hpp"
#include "forcescape/io/error.hpp"
#include "fuzz_util.hpp"

using namespace forcescape;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_temp("series", {reinterpret_cast<const char*>(data), size}, ".csv");
  correlate::SeriesTable t;
  try {
    t = correlate::read_series_table(path);
  } catch (const io::InputError& e) {
    fuzz::check_message(e.what(), {path});
    return 0;
  }
  if (t.columns.size() != t.names.size()) fuzz::finding("columns.size() != names.size()");
  if (!t.units.empty() && t.units.size() != t.names.size()) fuzz::finding("units.size() != names.size()");
  for (const auto& c : t.columns) {
    if (c.size() != t.rows()) fuzz::finding("column length != rows()");
    for (double v : c)
      if (std::isinf(v)) fuzz::finding("infinite value accepted");
  }
  for (std::size_t k = 0; k < t.columns.size() && k < 4; ++k) {
    try {
      (void)t.index_of(std::to_string(k + 1));
      correlate::LagCorrelationOptions o;
      o.max_lag = 3;
      o.nan = correlate::NanPolicy::skip;
      auto c = correlate::lag_correlation(t.columns[k], t.columns[0], o);
      for (double r : c.r)
        if (!(r >= -1 && r <= 1) && !std::isnan(r)) fuzz::finding("|r| > 1");
    } catch (const io::InputError& e) {
      fuzz::check_message(e.what(), {});
    }
  }
  return 0;
}
