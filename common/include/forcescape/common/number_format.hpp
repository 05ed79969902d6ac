// Numbers as text: the one formatter behind every number forcescape writes to a file
// (diagram CSV, series, measures, export, logs). A double is written as the shortest
// text that reads back to the same double (std::to_chars; equal in value to "%.17g"),
// "inf"/"-inf"/"nan" for the non-finite ones. The *_or_empty forms give an empty CSV
// field for a value that is undefined (NaN), or for any non-finite value. Messages
// (errors, plans, budgets) use format_significant: a few significant digits.
#pragma once
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

namespace forcescape::common {

inline void append_double(std::string& out, double x) {
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, x);  // 64 bytes always suffice
  (void)ec;
  out.append(buf, p);
}

inline void append_int(std::string& out, std::int64_t x) {
  char buf[32];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, x);
  (void)ec;
  out.append(buf, p);
}

inline std::string format_double(double x) {
  std::string s;
  append_double(s, x);
  return s;
}

// A number at the precision a message needs: `digits` significant digits, no float
// noise (4.319999999999999 -> "4.32"), as "%.*g".
inline std::string format_significant(double x, int digits = 6) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

// NaN (undefined) -> empty field; +-inf are written.
inline std::string format_or_empty(double x) { return std::isnan(x) ? std::string() : format_double(x); }
// Any non-finite value -> empty field.
inline std::string format_finite_or_empty(double x) {
  return std::isfinite(x) ? format_double(x) : std::string();
}

}  // namespace forcescape::common
