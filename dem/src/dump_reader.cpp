// Streaming LAMMPS/LIGGGHTS text dump reader (see dump_reader.hpp). The hot path is a
// buffered line splitter over zlib (which reads plain files transparently) and
// std::from_chars on whitespace-separated tokens; no iostreams, no per-frame allocation
// once the buffers have grown to the frame size.
#include "forcescape/dem/dump_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string>

#include "forcescape/common/cancel.hpp"
#include "forcescape/io/budget.hpp"
#include "forcescape/io/error.hpp"
#include "line_source.hpp"

namespace forcescape::dem {

int DumpFrame::find(std::string_view name) const {
  for (std::size_t k = 0; k < columns.size(); ++k)
    if (columns[k] == name) return static_cast<int>(k);
  return -1;
}


namespace {

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

void split_ws(std::string_view s, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space(s[i])) ++i;
    std::size_t j = i;
    while (j < s.size() && !is_space(s[j])) ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
}

bool parse_num(std::string_view t, double& v) {
  const char* b = t.data();
  const char* e = b + t.size();
  if (b != e && *b == '+') ++b;
  auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e;
}

bool parse_i64(std::string_view t, std::int64_t& v) {
  t = trim(t);
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

}  // namespace

DumpReader::DumpReader(std::string path)
    : path_(std::move(path)), src_(std::make_unique<LineSource>(path_)) {}
DumpReader::~DumpReader() = default;
DumpReader::DumpReader(DumpReader&&) noexcept = default;
DumpReader& DumpReader::operator=(DumpReader&&) noexcept = default;

namespace {

// 'ITEM: TIMESTEP' (the first line of a frame, in `line`) and the timestep, strictly
// after the previous frame's. A header that does not parse names the frame it starts:
// its index, and the timestep of the frame before (issue 14.5: "a.dump:23: expected
// 'ITEM: TIMESTEP'" did not say which frame).
void read_timestep(LineSource& src, const std::string& path, std::string_view line, DumpFrame& f,
                   std::int64_t& frames_read, std::int64_t& last_timestep, std::int64_t& last_header_line) {
  const auto fail_line = [&](const std::string& what) {
    return io::InputError::at(path, src.line_no(),
                              "frame " + std::to_string(frames_read) +
                                  (frames_read > 0 ? " (after timestep " + std::to_string(last_timestep) + ")" : "") +
                                  ": " + what);
  };
  if (trim(line) != "ITEM: TIMESTEP")
    throw fail_line("expected 'ITEM: TIMESTEP', found " + io::quote(trim(line)) +
                    " (not a LAMMPS/LIGGGHTS text dump, or a frame has more rows than declared)");
  f.header_line = src.line_no();
  if (!src.next(line) || !parse_i64(line, f.timestep))
    throw fail_line("expected a timestep after 'ITEM: TIMESTEP'");
  // Timesteps strictly increase in a dump (a restart that repeats steps, or two runs
  // concatenated, would pair and difference the wrong frames).
  if (frames_read > 0 && f.timestep <= last_timestep)
    throw fail_line("timestep " + std::to_string(f.timestep) +
                    (f.timestep == last_timestep ? " again" : " after timestep " + std::to_string(last_timestep)) +
                    " (frame at line " + std::to_string(last_header_line) +
                    "): timesteps must be strictly increasing in a dump; remove the repeated frames");
  last_timestep = f.timestep;
  last_header_line = f.header_line;
  ++frames_read;
}

// The error of a line inside frame `ts`: "FILE: timestep T (line L): what".
struct FrameError {
  const std::string& path;
  const LineSource& src;
  std::string ts;
  io::InputError operator()(const std::string& what) const {
    return io::InputError::at(path, ts + " (line " + std::to_string(src.line_no()) + "): " + what);
  }
};

std::string truncated_rows(std::int64_t declared, std::int64_t present) {
  return "truncated frame: " + std::to_string(declared) + " rows declared, " + std::to_string(present) +
         " present";
}

// Skips blank lines between frames; false at the end of the file.
bool skip_blank_lines(LineSource& src, std::string_view& line) {
  for (;;) {
    if (!src.next(line)) return false;
    if (!trim(line).empty()) return true;
  }
}

// ITEM: NUMBER OF ATOMS / ENTRIES and its count; sets f.kind, returns the count.
std::int64_t read_row_count(LineSource& src, const FrameError& fail_ts, DumpFrame& f) {
  std::string_view line;
  if (!src.next(line)) throw fail_ts("truncated frame: file ends in the header");
  line = trim(line);
  if (line == "ITEM: NUMBER OF ATOMS") f.kind = DumpKind::atoms;
  else if (line == "ITEM: NUMBER OF ENTRIES") f.kind = DumpKind::local;
  else throw fail_ts("expected 'ITEM: NUMBER OF ATOMS' or 'ITEM: NUMBER OF ENTRIES'");
  std::int64_t declared = 0;
  if (!src.next(line) || !parse_i64(line, declared) || declared < 0)
    throw fail_ts("expected a non-negative row count");
  return declared;
}

// ITEM: BOX BOUNDS [pp ff ...] and its three '<lo> <hi>' lines (orthogonal boxes only).
void read_box(LineSource& src, const FrameError& fail_ts, std::vector<std::string_view>& tok, Box& box) {
  std::string_view line;
  if (!src.next(line)) throw fail_ts("truncated frame: file ends in the header");
  line = trim(line);
  if (!starts_with(line, "ITEM: BOX BOUNDS")) throw fail_ts("expected 'ITEM: BOX BOUNDS'");
  split_ws(line.substr(16), tok);
  bool triclinic = false;
  for (auto t : tok)
    if (t == "xy" || t == "xz" || t == "yz") triclinic = true;
  if (triclinic)
    throw fail_ts("triclinic box (BOX BOUNDS xy xz yz) is not supported; only orthogonal boxes");
  for (int k = 0; k < 3; ++k)
    box.periodic[k] = (k < static_cast<int>(tok.size()) && tok[static_cast<std::size_t>(k)] == "pp");
  for (int k = 0; k < 3; ++k) {
    if (!src.next(line)) throw fail_ts("truncated frame: file ends in the box bounds");
    split_ws(line, tok);
    double lo = 0, hi = 0;
    if (tok.size() != 2 || !parse_num(tok[0], lo) || !parse_num(tok[1], hi))
      throw fail_ts(tok.size() == 3 ? "triclinic box (three numbers per bound) is not supported"
                                    : "expected '<lo> <hi>' box bounds");
    if (!std::isfinite(lo) || !std::isfinite(hi) || hi < lo) throw fail_ts("bad box bounds");
    box.lo[k] = lo;
    box.hi[k] = hi;
  }
}

// ITEM: ATOMS / ITEM: ENTRIES <column names>: f.columns, kept when unchanged; returns
// whether they are the previous frame's.
bool read_column_names(LineSource& src, const FrameError& fail_ts, std::vector<std::string_view>& tok,
                       std::int64_t declared, DumpFrame& f) {
  std::string_view line;
  if (!src.next(line)) throw fail_ts("truncated frame: file ends in the header");
  line = trim(line);
  const std::string_view want_item = f.kind == DumpKind::atoms ? "ITEM: ATOMS" : "ITEM: ENTRIES";
  if (!starts_with(line, want_item))
    throw fail_ts("expected '" + std::string(want_item) + " <column names>'");
  split_ws(line.substr(want_item.size()), tok);
  bool same = tok.size() == f.columns.size();
  for (std::size_t k = 0; same && k < tok.size(); ++k) same = tok[k] == f.columns[k];
  if (!same) {
    f.columns.assign(tok.begin(), tok.end());
  }
  if (f.columns.empty() && declared > 0) throw fail_ts("no column names");
  return same;
}

// The column map of the selectors: bit 0 parse, bit 1 id column.
void build_column_mask(const std::vector<std::string>& columns, const DumpReader::Selector& selector,
                       const DumpReader::Selector& id_selector, std::vector<std::uint8_t>& mask) {
  std::vector<bool> want = selector ? selector(columns) : std::vector<bool>(columns.size(), true);
  std::vector<bool> ids = id_selector ? id_selector(columns) : std::vector<bool>(columns.size(), false);
  want.resize(columns.size(), false);
  ids.resize(columns.size(), false);
  mask.assign(columns.size(), 0);
  for (std::size_t k = 0; k < mask.size(); ++k)
    mask[k] = static_cast<std::uint8_t>((want[k] || ids[k] ? 1 : 0) | (ids[k] ? 2 : 0));
}

// One row's fields into out[0, nc): the masked columns parsed, the others 0. Row r of
// `declared`, for the messages.
inline void parse_row(std::string_view line, double* out, const std::vector<std::uint8_t>& mask,
                      const DumpFrame& f, const FrameError& fail_ts, std::int64_t declared, std::int64_t r) {
  const std::size_t nc = f.columns.size();
  const char* p = line.data();
  const char* e = p + line.size();
  std::size_t c = 0;
  for (;;) {
    while (p < e && is_space(*p)) ++p;
    if (p == e) break;
    const char* q = p;
    while (q < e && !is_space(*q)) ++q;
    if (c >= nc) {
      c = nc + 1;
      break;
    }
    if (mask[c] & 1) {
      double v = 0;
      const char* b = (*p == '+') ? p + 1 : p;
      auto res = std::from_chars(b, q, v);
      if (res.ec != std::errc() || res.ptr != q) {
        if (starts_with(std::string_view(p, static_cast<std::size_t>(q - p)), "ITEM:"))
          throw fail_ts(truncated_rows(declared, r));
        throw fail_ts("column '" + f.columns[c] + "': not a number: " +
                      io::quote(std::string_view(p, static_cast<std::size_t>(q - p))));
      }
      if ((mask[c] & 2) && std::fabs(v) >= 999999.5 && std::find_if(p, q, [](char ch) {
                                                        return ch == 'e' || ch == 'E';
                                                      }) != q)
        throw fail_ts("column '" + f.columns[c] + "': id written in %g exponent form (" +
                      io::quote(std::string_view(p, static_cast<std::size_t>(q - p))) +
                      "): ids beyond 999999 lose digits; dump the ids with an integer format");
      out[c] = v;
    } else {
      out[c] = 0;
    }
    ++c;
    p = q;
  }
  if (c != nc) {
    if (c > 0 && starts_with(trim(line), "ITEM:")) throw fail_ts(truncated_rows(declared, r));
    throw fail_ts("row has " + std::string(c > nc ? "more" : std::to_string(c)) + " fields, the header names " +
                  std::to_string(nc) + " columns");
  }
}

// The `declared` rows into f.values (f.rows x columns). Grows with the data actually
// present, never by the declared count alone (a header claiming 10^12 rows must not
// allocate them).
void read_rows(LineSource& src, const std::string& path, const FrameError& fail_ts,
               const std::vector<std::uint8_t>& mask, std::int64_t declared, DumpFrame& f) {
  const std::size_t nc = f.columns.size();
  f.rows = 0;
  f.first_row_line = src.line_no() + 1;
  const std::size_t cap_hint = static_cast<std::size_t>(std::min<std::int64_t>(declared, 1 << 16));
  if (f.values.size() < cap_hint * nc) f.values.resize(cap_hint * nc);
  const double frame_budget = static_cast<double>(io::memory_budget());
  std::string_view line;
  for (std::int64_t r = 0; r < declared; ++r) {
    if ((r & 4095) == 4095) common::poll_cancel();  // ~0.2-0.5 ms of rows between polls
    if (!src.next(line)) throw fail_ts(truncated_rows(declared, r));
    // The next frame's header where a row should be (a column not parsed would otherwise
    // meet 'TIMESTEP' first: "not a number").
    if (const auto t = trim(line); starts_with(t, "ITEM:")) throw fail_ts(truncated_rows(declared, r));
    if (static_cast<double>((f.rows + 1) * nc) * sizeof(double) > frame_budget)
      io::check_memory_budget(path, fail_ts.ts + ": a frame of " + std::to_string(declared) + " rows x " +
                                        std::to_string(nc) + " columns",
                              static_cast<double>(declared) * static_cast<double>(nc) * sizeof(double));
    if ((f.rows + 1) * nc > f.values.size())
      f.values.resize(std::max<std::size_t>({64, (f.rows + 1) * nc, f.values.size() * 2}));
    parse_row(line, f.values.data() + f.rows * nc, mask, f, fail_ts, declared, r);
    ++f.rows;
  }
  // Exactly rows x columns (dump_reader.hpp), not the larger size an earlier frame left in
  // the reused buffer; shrinking keeps the capacity, so no reallocation (fuzz finding F5).
  f.values.resize(f.rows * nc);
}

}  // namespace

// A frame: its timestep (strictly after the previous one), the row count, the box, the
// column names and their parse mask, the rows.
bool DumpReader::next(DumpFrame& f) {
  std::string_view line;
  if (!skip_blank_lines(*src_, line)) return false;
  read_timestep(*src_, path_, line, f, frames_read_, last_timestep_, last_header_line_);
  const FrameError fail_ts{path_, *src_, "timestep " + std::to_string(f.timestep)};
  const std::int64_t declared = read_row_count(*src_, fail_ts, f);
  std::vector<std::string_view> tok;
  read_box(*src_, fail_ts, tok, f.box);
  const bool same = read_column_names(*src_, fail_ts, tok, declared, f);
  if (!same || mask_names_ != f.columns) {
    mask_names_ = f.columns;
    build_column_mask(f.columns, selector_, id_selector_, mask_);
  }
  read_rows(*src_, path_, fail_ts, mask_, declared, f);
  return true;
}

}  // namespace forcescape::dem
