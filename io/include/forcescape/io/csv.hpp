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
// Whole file into memory, throwing InputError if it cannot be opened.
std::string read_file(const std::string& path);

}  // namespace forcescape::io
