// Field splitting: the one splitter behind the CSV readers (io::split_csv_line), the
// time-series reader and the comma-separated option lists (--dims 0,1, --wall-ids ...).
// Splits at every delimiter, no quoting; "a,,b" has an empty middle field and "" is one
// empty field, so callers see (and can reject) every empty entry. Fields are views into
// the text.
#pragma once
#include <string_view>
#include <vector>

namespace forcescape::common {

// Fields of `text` into `out` (cleared first; reused between lines: no allocation per row).
inline void split_fields(std::string_view text, char delim, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(delim, start);
    if (end == std::string_view::npos) {
      out.push_back(text.substr(start));
      return;
    }
    out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
}

inline std::vector<std::string_view> split_fields(std::string_view text, char delim) {
  std::vector<std::string_view> out;
  split_fields(text, delim, out);
  return out;
}

}  // namespace forcescape::common
