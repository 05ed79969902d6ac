#include "forcescape/io/error.hpp"

#include <cstdio>

namespace forcescape::io {

namespace {
// Input bytes shown as they are: printable ASCII and UTF-8 as is, a tab as \t, CR as
// \r, LF as \n, other control bytes as \xHH (a tab shown as a space misleads: 'ITEM:\tTIMESTEP').
void append_escaped(std::string& out, std::string_view s) {
  static const char* hex = "0123456789abcdef";
  for (unsigned char c : s) {
    if (c == '\t') out += "\\t";
    else if (c == '\r') out += "\\r";
    else if (c == '\n') out += "\\n";
    else if (c < 0x20 || c == 0x7f) {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
}
}  // namespace

std::string quote(std::string_view text, std::size_t max) {
  std::string out = "'";
  append_escaped(out, text.substr(0, max));
  out += "'";
  if (text.size() > max) {
    out.insert(out.size() - 1, "...");
    out += " (" + std::to_string(text.size()) + " bytes)";
  }
  return out;
}

// Built with append rather than operator+ chains: GCC 12 warns (-Wrestrict, a known false
// positive) on "literal" + std::string temporaries.
InputError InputError::at(const std::string& file, const std::string& what) {
  std::string msg = file;
  msg.append(": ").append(what);
  return InputError(msg);
}

InputError InputError::at(const std::string& file, std::int64_t line, const std::string& what) {
  std::string msg = file;
  msg.append(":").append(std::to_string(line)).append(": ").append(what);
  return InputError(msg);
}

}  // namespace forcescape::io
