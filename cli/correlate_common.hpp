// What the time-series subcommands (xcorr, movcorr, events, epoch: one file each) share:
// the output file, option checks, the column a table gives, and the input files named in
// a library error. Library: correlate/*.hpp.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <span>
#include <string>

#include "args.hpp"
#include "forcescape/correlate/lag_correlation.hpp"
#include "forcescape/correlate/series_table.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::cli::corr {

namespace fc = forcescape::correlate;
using io::InputError;

// Written in one piece at the end (aside, then renamed: io/output_file.hpp), so a failed
// run leaves the previous file, or none.
inline void write_file(const std::string& path, const std::string& text) {
  io::OutputFile o(path);
  o.write(text);
  o.commit();
}

// Results go to --out F, or stdout.
inline void write_output(const Args& a, const std::string& text) { write_file(a.get_or("out", "-"), text); }


inline double positive_option(const Args& a, const std::string& name, double fallback) {
  const double v = a.get_double(name, fallback);
  if (!(v > 0)) throw UsageError("--" + name + " must be > 0");
  return v;
}

inline std::size_t count_option(const Args& a, const std::string& name, long long fallback, long long min) {
  const long long v = a.get_int(name, fallback);
  if (v < min) throw UsageError("--" + name + " must be >= " + std::to_string(min));
  return static_cast<std::size_t>(v);
}

// A series must not be constant (or all missing) for a correlation: say which file.
inline void require_variation(const std::string& file, std::span<const double> v) {
  double lo = INFINITY, hi = -INFINITY;
  for (double x : v)
    if (!std::isnan(x)) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  if (!(hi > lo)) throw InputError(file + ": correlation undefined: the series is constant");
}

inline fc::NanPolicy nan_policy(const Args& a) {
  const std::string s = a.get_or("nan", "refuse");
  if (s == "refuse") return fc::NanPolicy::refuse;
  if (s == "skip") return fc::NanPolicy::skip;
  throw UsageError("--nan: expected refuse or skip");
}

// Missing values are refused here, where the file and line are known.
inline void refuse_missing(const fc::SeriesTable& t, std::size_t column) {
  const auto v = t.series(column);
  for (std::size_t i = 0; i < v.size(); ++i)
    if (std::isnan(v[i]))
      throw InputError(t.path + ":" + std::to_string(t.line[i]) + ": missing value in column '" +
                       t.names[column] + "' (use --nan skip to skip gaps)");
}

// A time column must increase strictly: name the file, line and column where it does not
// (events gave negative durations on a decreasing one; align said only "source").
inline void require_increasing(const fc::SeriesTable& t, std::size_t column) {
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
inline std::size_t pick_column(const fc::SeriesTable& t, const std::optional<std::string>& name) {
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

}  // namespace forcescape::cli::corr
