// InputError: the one kind of error a reader raises on bad input. Its message is the
// single line the CLI prints: "<file>:<line>: <what is wrong>" (line omitted when
// unknown; "frame K" or "timestep T" in place of a line where that is what is known).
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "forcescape/common/number_format.hpp"

namespace forcescape::io {

namespace detail {
// The CLI promises one line per error: a message quoting a file's bytes or a
// library's multi-line text (OpenCV's exceptions) is folded onto one printable line
// (fuzz findings F2, F3).
inline std::string one_line(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (unsigned char c : s) {
    if (c == '\n' || c == '\r' || c == '\t') {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else if (c < 0x20 || c == 0x7f) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}
}  // namespace detail

// An input's bytes as a message quotes them: '...' on one line (one_line), cut at
// `max` bytes with "... (N bytes)" after the cut, so a 100 MB field is not echoed whole.
std::string quote(std::string_view text, std::size_t max = 80);
// A number at the precision a message needs (common::format_significant, the one
// formatter's message form): `digits` significant digits, no float noise.
inline std::string format_number(double x, int digits = 6) { return common::format_significant(x, digits); }

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& msg) : std::runtime_error(detail::one_line(msg)) {}
  // "<file>: <what>"
  static InputError at(const std::string& file, const std::string& what);
  // "<file>:<line>: <what>"  (line is 1-based)
  static InputError at(const std::string& file, std::int64_t line, const std::string& what);
};

}  // namespace forcescape::io
