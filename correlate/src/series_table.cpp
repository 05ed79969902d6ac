// Text reader for time series (see series_table.hpp).
#include "forcescape/correlate/series_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string_view>

#include <zlib.h>

#include "forcescape/common/split.hpp"
#include "forcescape/io/budget.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/io/inputs.hpp"

namespace forcescape::correlate {

namespace {

using io::InputError;

InputError error_at(const std::string& file, std::int64_t line, const std::string& what) {
  return InputError(file + ":" + std::to_string(line) + ": " + what);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string_view unquote(std::string_view s) {
  s = trim(s);
  if (s.size() >= 2 && ((s.front() == '"' && s.back() == '"') || (s.front() == '\'' && s.back() == '\'')))
    s = trim(s.substr(1, s.size() - 2));
  return s;
}

// Fields of one line into `out` (reused between lines: no allocation per row).
void split(std::string_view line, bool comma, std::vector<std::string_view>& out) {
  out.clear();
  if (comma) {
    common::split_fields(line, ',', out);
    for (auto& f : out) f = unquote(f);
  } else {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      if (i >= line.size()) break;
      std::size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
      out.push_back(unquote(line.substr(i, j - i)));
      i = j;
    }
  }
}

bool is_missing(std::string_view f) {
  return f.empty() || f == "NA" || f == "NaN" || f == "nan" || f == "NAN" || f == "na";
}

// A finite number, NaN for a missing marker, nullopt for anything else (including inf).
std::optional<double> parse_field(std::string_view f) {
  if (is_missing(f)) return std::numeric_limits<double>::quiet_NaN();
  if (!f.empty() && f.front() == '+') f.remove_prefix(1);
  double x = 0;
  auto [p, ec] = std::from_chars(f.data(), f.data() + f.size(), x);
  if (ec != std::errc() || p != f.data() + f.size() || !std::isfinite(x)) return std::nullopt;
  return x;
}

// No field is a number (missing markers are not numbers here): a header or units line.
bool no_numbers(const std::vector<std::string_view>& fields) {
  for (auto f : fields)
    if (!is_missing(f) && parse_field(f)) return false;
  return true;
}

}  // namespace

std::size_t SeriesTable::index_of(const std::string& key) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == key) return i;
  std::size_t pos = 0;
  auto [p, ec] = std::from_chars(key.data(), key.data() + key.size(), pos);
  if (ec == std::errc() && p == key.data() + key.size() && pos >= 1 && pos <= names.size())
    return pos - 1;
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw InputError(path + ": no column '" + key + "' (columns: " + list + ")");
}

std::span<const double> SeriesTable::series(std::size_t i) const {
  if (i >= columns.size()) throw InputError(path + ": no column " + std::to_string(i + 1));
  if (first_text[i].line != 0)
    throw error_at(path, first_text[i].line,
                   "'" + first_text[i].text + "' in column '" + names[i] + "' is not a finite number");
  return columns[i];
}

namespace {
// A gzipped file (magic 1f 8b: signal exports are often gzipped like the dumps) is read
// through zlib, whole, within the memory budget; anything else as it is.
std::unique_ptr<std::istream> open_table(const std::string& path) {
  auto file = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*file) throw InputError(path + ": cannot open file");
  io::note_input(path);
  unsigned char magic[2] = {0, 0};
  file->read(reinterpret_cast<char*>(magic), 2);
  if (file->gcount() < 2 || magic[0] != 0x1f || magic[1] != 0x8b) {
    file->clear();
    file->seekg(0);
    return file;
  }
  gzFile gz = gzopen(path.c_str(), "rb");
  if (!gz) throw InputError(path + ": cannot open gzip file");
  std::string data;
  std::vector<char> buf(1 << 16);
  int n = 0;
  const std::uint64_t budget = io::memory_budget();
  while ((n = gzread(gz, buf.data(), static_cast<unsigned>(buf.size()))) > 0) {
    data.append(buf.data(), static_cast<std::size_t>(n));
    if (data.size() > budget) {
      gzclose(gz);
      throw io::InputError::at(path, "decompresses to more than the memory budget of " + io::format_bytes(static_cast<double>(budget)) +
                                         "; raise it with --memory-budget SIZE or FORCESCAPE_MEMORY_BUDGET=SIZE");
    }
  }
  int err = Z_OK;
  const char* msg = gzerror(gz, &err);
  const std::string why = msg ? msg : "";
  gzclose(gz);
  if (n < 0 || (err != Z_OK && err != Z_STREAM_END))
    throw io::InputError::at(path, "corrupt or truncated gzip stream (" + why + ")");
  return std::make_unique<std::istringstream>(std::move(data));
}
}  // namespace

SeriesTable read_series_table(const std::string& path) {
  auto stream = open_table(path);
  std::istream& in = *stream;
  SeriesTable t;
  t.path = path;
  std::string raw;
  std::int64_t lineno = 0;
  std::optional<bool> comma;  // delimiter, decided on the first non-comment line
  std::vector<std::string> last_comment;
  std::vector<std::string_view> fields;
  bool header_done = false, units_possible = false;
  std::size_t ncol = 0;
  const std::uint64_t max_line = io::max_line_bytes();
  while (std::getline(in, raw)) {
    ++lineno;
    // A 100 MB header was 50 M columns, 5.6 GB of names and vectors: lines are bounded
    // by the memory budget (io/budget.hpp).
    if (raw.size() > max_line) throw io::line_too_long(path, lineno, max_line);
    std::string_view line = trim(raw);
    if (lineno == 1 && line.size() >= 3 && static_cast<unsigned char>(line[0]) == 0xEF)
      line.remove_prefix(3);  // UTF-8 byte-order mark
    if (line.empty()) continue;
    if (line.front() == '#') {
      if (!header_done) {
        last_comment.clear();
        split(line.substr(1), false, fields);
        for (auto f : fields) last_comment.emplace_back(f);
      }
      continue;
    }
    if (!comma) comma = line.find(',') != std::string_view::npos;
    split(line, *comma, fields);
    if (!header_done) {
      header_done = true;
      ncol = fields.size();
      if (no_numbers(fields)) {
        for (auto f : fields) t.names.emplace_back(f);
        units_possible = true;
        t.columns.resize(ncol);
        t.first_text.resize(ncol);
        continue;
      }
      if (last_comment.size() == ncol) {
        t.names = last_comment;
      } else {
        for (std::size_t i = 0; i < ncol; ++i) t.names.push_back(std::to_string(i + 1));
      }
      t.columns.resize(ncol);
      t.first_text.resize(ncol);
    }
    if (fields.size() != ncol)
      throw error_at(path, lineno, "expected " + std::to_string(ncol) + " fields, found " +
                                       std::to_string(fields.size()));
    if (units_possible) {
      units_possible = false;
      if (t.rows() == 0 && no_numbers(fields) && !std::all_of(fields.begin(), fields.end(), is_missing)) {
        for (auto f : fields) t.units.emplace_back(f);
        continue;
      }
    }
    for (std::size_t c = 0; c < ncol; ++c) {
      auto v = parse_field(fields[c]);
      if (!v && t.first_text[c].line == 0) t.first_text[c] = {lineno, std::string(fields[c])};
      t.columns[c].push_back(v ? *v : std::numeric_limits<double>::quiet_NaN());
    }
    t.line.push_back(lineno);
  }
  if (in.bad()) throw InputError(path + ": read error");
  if (t.rows() == 0) throw InputError(path + ": no data rows");
  return t;
}

std::vector<double> read_series_column(const std::string& path, const std::string& column) {
  SeriesTable t = read_series_table(path);
  if (column.empty()) {
    if (t.columns.size() != 1)
      throw InputError(path + ": has " + std::to_string(t.columns.size()) +
                       " columns; choose one by name or 1-based position");
    t.series(0);
    return std::move(t.columns[0]);
  }
  const std::size_t i = t.index_of(column);
  t.series(i);
  return std::move(t.columns[i]);
}

}  // namespace forcescape::correlate
