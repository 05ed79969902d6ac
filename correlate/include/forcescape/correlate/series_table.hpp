// Reading time series from text: the one place where correlate/ touches files.
// Accepts what labs and simulations actually write: comma-separated CSV (fields may be
// quoted, as test-machine exports are) or whitespace-separated columns (LAMMPS-style
// text with a "# name name ..." comment header). Blank lines are skipped. The first
// non-comment line is a header when none of its fields is a number; a second such line
// right after it is taken as units ("(s),(mm),(N)"). Empty fields, NaN and NA are
// missing values (NaN). Columns may hold text (a file name per frame, say): they are
// kept as NaN and only an attempt to use one as a series is an error, naming the first
// line that is not a number.
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace forcescape::correlate {

struct SeriesTable {
  std::string path;
  std::vector<std::string> names;  // header names, or "1", "2", ... without a header
  std::vector<std::string> units;  // empty unless the file has a units line
  std::vector<std::vector<double>> columns;  // text cells are NaN here
  std::vector<std::int64_t> line;  // 1-based file line of each row
  // Per column: the first cell that is neither a number nor a missing marker (line 0:
  // none, the column is numeric).
  struct TextCell {
    std::int64_t line = 0;
    std::string text;
  };
  std::vector<TextCell> first_text;

  std::size_t rows() const { return line.size(); }
  // Column by header name or 1-based position; throws InputError listing the names.
  std::size_t index_of(const std::string& name_or_position) const;
  // A numeric column; throws InputError "<file>:<line>: 'x' in column 'c' is not a
  // finite number" for a text column.
  std::span<const double> series(std::size_t index) const;
  std::span<const double> column(const std::string& name_or_position) const {
    return series(index_of(name_or_position));
  }
};

// Throws forcescape::io::InputError "<file>:<line>: <what>" on malformed input.
SeriesTable read_series_table(const std::string& path);

// The single column of a one-column file, or the named one; an error names the file
// when the choice is ambiguous.
std::vector<double> read_series_column(const std::string& path, const std::string& column = "");

}  // namespace forcescape::correlate
