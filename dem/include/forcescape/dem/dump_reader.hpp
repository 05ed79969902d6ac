// DumpReader: streaming reader of LAMMPS/LIGGGHTS text dumps, both `dump custom`
// (ITEM: ATOMS) and `dump local` (ITEM: ENTRIES), plain or gzip-compressed (zlib reads
// both transparently). One frame at a time into a caller-owned DumpFrame whose buffers
// are reused, so a 300,000-frame run allocates once. Numbers are parsed with
// std::from_chars; columns the caller does not want are skipped, not parsed.
//
// Frame layout (both engines):
//   ITEM: TIMESTEP / <step> / ITEM: NUMBER OF ATOMS|ENTRIES / <n> /
//   ITEM: BOX BOUNDS <flags> / 3 x "<lo> <hi>" / ITEM: ATOMS|ENTRIES <names> / n rows
// Errors are io::InputError "<file>: timestep T: what" or "<file>:<line>: what".
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "forcescape/dem/box.hpp"

namespace forcescape::dem {

enum class DumpKind { atoms, local };

struct DumpFrame {
  std::int64_t timestep = 0;
  DumpKind kind = DumpKind::atoms;
  Box box;
  std::vector<std::string> columns;  // names from the ATOMS / ENTRIES line
  std::size_t rows = 0;
  // Exactly rows x columns.size() after each next(), row-major. Columns not wanted by the
  // reader hold 0. Reusing one DumpFrame across next() calls reuses the buffer's capacity.
  std::vector<double> values;
  std::int64_t header_line = 0;  // 1-based line of "ITEM: TIMESTEP"
  std::int64_t first_row_line = 0;

  std::size_t ncols() const { return columns.size(); }
  double at(std::size_t row, std::size_t col) const { return values[row * columns.size() + col]; }
  // Index of a column by exact name, or -1.
  int find(std::string_view name) const;
};

class LineSource;  // gz/plain buffered line reader (src/line_source.hpp, private)

class DumpReader {
 public:
  // Opens `path` (plain or .gz). Throws io::InputError if it cannot be opened.
  explicit DumpReader(std::string path);
  ~DumpReader();
  DumpReader(DumpReader&&) noexcept;
  DumpReader& operator=(DumpReader&&) noexcept;

  // Which columns to parse: called with the column names when they change; returns a
  // mask (true = parse). Without a selector every column is parsed.
  using Selector = std::function<std::vector<bool>(const std::vector<std::string>&)>;
  void set_selector(Selector s) { selector_ = std::move(s); }
  // Columns whose values are particle ids: parsed as usual, but a value >= 1e6 written in
  // exponent form (LIGGGHTS prints ids with %g, 1.23457e+06) is an error, not a silent
  // wrong id. Same calling convention as the selector.
  void set_id_columns(Selector s) { id_selector_ = std::move(s); }

  // Reads the next frame. Returns false at a clean end of file. Timesteps must increase
  // strictly from frame to frame (a repeated one is an InputError naming both lines);
  // a line above io::max_line_bytes() or a frame above io::memory_budget() is an
  // io::BudgetError.
  bool next(DumpFrame& f);

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::unique_ptr<LineSource> src_;
  Selector selector_, id_selector_;
  std::vector<std::string> mask_names_;
  std::vector<std::uint8_t> mask_;  // bit 0: parse, bit 1: id column
  std::int64_t frames_read_ = 0, last_timestep_ = 0, last_header_line_ = 0;
};

}  // namespace forcescape::dem
