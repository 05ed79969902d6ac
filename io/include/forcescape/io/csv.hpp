// Minimal, strict CSV tokenising shared by the readers: comma-separated fields, optional
// surrounding whitespace, no quoting (none of our formats needs it). Lines may end in
// \r\n. Numbers are parsed with std::from_chars: the whole field must be a number.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace forcescape::io {

// Splits one line into fields (views into `line`), trimming spaces/tabs and a final \r.
void split_csv_line(std::string_view line, std::vector<std::string_view>& fields);
std::optional<double> parse_double(std::string_view s);     // finite or not; caller checks
std::optional<std::int64_t> parse_int64(std::string_view s);
// Why `s` is not a finite double, for a message: "underflows: ..." for 1e-400 (below the
// smallest double 4.9e-324), "overflows: ..." for 1e400, "is not a finite number" for
// nan/inf, "is not a number" otherwise (the caller quotes s before it).
std::string number_problem(std::string_view s);
// The header's column named `name` (exact), or -1; throws InputError at `line` when
// two columns have that name ("column 'weight' is named twice: columns 3 and 4").
int unique_column(const std::vector<std::string_view>& header, std::string_view name,
                  const std::string& path, std::int64_t line);
// Calls f(line_no, line) for every non-blank line of text (1-based numbers, the line
// without its '\n'; a trailing '\r' is left to split_csv_line). A UTF-8 byte-order mark
// at the start of the text (spreadsheets write one) is skipped: accepted on purpose.
template <class F>
void for_each_line(std::string_view text, F&& f) {
  std::size_t pos = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
  std::int64_t line_no = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    if (line.empty() || line == "\r") continue;
    f(line_no, line);
  }
}
// Whole file into memory, throwing InputError if it cannot be opened.
std::string read_file(const std::string& path);

}  // namespace forcescape::io
