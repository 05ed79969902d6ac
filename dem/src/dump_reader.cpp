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

bool DumpReader::next(DumpFrame& f) {
  std::string_view line;
  // Skip blank lines between frames.
  for (;;) {
    if (!src_->next(line)) return false;
    if (!trim(line).empty()) break;
  }
  // A header that does not parse names the frame it starts: its index, and the
  // timestep of the frame before (issue 14.5: "a.dump:23: expected 'ITEM: TIMESTEP'"
  // did not say which frame).
  const auto fail_line = [&](const std::string& what) {
    return io::InputError::at(path_, src_->line_no(),
                              "frame " + std::to_string(frames_read_) +
                                  (frames_read_ > 0 ? " (after timestep " + std::to_string(last_timestep_) + ")" : "") +
                                  ": " + what);
  };
  if (trim(line) != "ITEM: TIMESTEP")
    throw fail_line("expected 'ITEM: TIMESTEP', found " + io::quote(trim(line)) +
                    " (not a LAMMPS/LIGGGHTS text dump, or a frame has more rows than declared)");
  f.header_line = src_->line_no();
  if (!src_->next(line) || !parse_i64(line, f.timestep))
    throw fail_line("expected a timestep after 'ITEM: TIMESTEP'");
  const std::string ts = "timestep " + std::to_string(f.timestep);
  // Timesteps strictly increase in a dump (a restart that repeats steps, or two runs
  // concatenated, would pair and difference the wrong frames).
  if (frames_read_ > 0 && f.timestep <= last_timestep_)
    throw fail_line("timestep " + std::to_string(f.timestep) +
                    (f.timestep == last_timestep_ ? " again" : " after timestep " + std::to_string(last_timestep_)) +
                    " (frame at line " + std::to_string(last_header_line_) +
                    "): timesteps must be strictly increasing in a dump; remove the repeated frames");
  last_timestep_ = f.timestep;
  last_header_line_ = f.header_line;
  ++frames_read_;
  const auto fail_ts = [&](const std::string& what) {
    return io::InputError::at(path_, ts + " (line " + std::to_string(src_->line_no()) + "): " + what);
  };

  if (!src_->next(line)) throw fail_ts("truncated frame: file ends in the header");
  line = trim(line);
  if (line == "ITEM: NUMBER OF ATOMS") f.kind = DumpKind::atoms;
  else if (line == "ITEM: NUMBER OF ENTRIES") f.kind = DumpKind::local;
  else throw fail_ts("expected 'ITEM: NUMBER OF ATOMS' or 'ITEM: NUMBER OF ENTRIES'");
  std::int64_t declared = 0;
  if (!src_->next(line) || !parse_i64(line, declared) || declared < 0)
    throw fail_ts("expected a non-negative row count");

  if (!src_->next(line)) throw fail_ts("truncated frame: file ends in the header");
  line = trim(line);
  if (!starts_with(line, "ITEM: BOX BOUNDS")) throw fail_ts("expected 'ITEM: BOX BOUNDS'");
  std::vector<std::string_view> tok;
  split_ws(line.substr(16), tok);
  bool triclinic = false;
  for (auto t : tok)
    if (t == "xy" || t == "xz" || t == "yz") triclinic = true;
  if (triclinic)
    throw fail_ts("triclinic box (BOX BOUNDS xy xz yz) is not supported; only orthogonal boxes");
  for (int k = 0; k < 3; ++k)
    f.box.periodic[k] = (k < static_cast<int>(tok.size()) && tok[static_cast<std::size_t>(k)] == "pp");
  for (int k = 0; k < 3; ++k) {
    if (!src_->next(line)) throw fail_ts("truncated frame: file ends in the box bounds");
    split_ws(line, tok);
    double lo = 0, hi = 0;
    if (tok.size() != 2 || !parse_num(tok[0], lo) || !parse_num(tok[1], hi))
      throw fail_ts(tok.size() == 3 ? "triclinic box (three numbers per bound) is not supported"
                                    : "expected '<lo> <hi>' box bounds");
    if (!std::isfinite(lo) || !std::isfinite(hi) || hi < lo) throw fail_ts("bad box bounds");
    f.box.lo[k] = lo;
    f.box.hi[k] = hi;
  }

  if (!src_->next(line)) throw fail_ts("truncated frame: file ends in the header");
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
  if (!same || mask_names_ != f.columns) {
    mask_names_ = f.columns;
    std::vector<bool> want = selector_ ? selector_(f.columns) : std::vector<bool>(f.columns.size(), true);
    std::vector<bool> ids = id_selector_ ? id_selector_(f.columns) : std::vector<bool>(f.columns.size(), false);
    want.resize(f.columns.size(), false);
    ids.resize(f.columns.size(), false);
    mask_.assign(f.columns.size(), 0);
    for (std::size_t k = 0; k < mask_.size(); ++k)
      mask_[k] = static_cast<std::uint8_t>((want[k] || ids[k] ? 1 : 0) | (ids[k] ? 2 : 0));
  }
  const std::size_t nc = f.columns.size();

  // Rows: grow with the data actually present, never by the declared count alone (a
  // header claiming 10^12 rows must not allocate them).
  f.rows = 0;
  f.first_row_line = src_->line_no() + 1;
  const std::size_t cap_hint = static_cast<std::size_t>(std::min<std::int64_t>(declared, 1 << 16));
  if (f.values.size() < cap_hint * nc) f.values.resize(cap_hint * nc);
  const double frame_budget = static_cast<double>(io::memory_budget());
  for (std::int64_t r = 0; r < declared; ++r) {
    if ((r & 4095) == 4095) common::poll_cancel();  // ~0.2-0.5 ms of rows between polls
    if (!src_->next(line))
      throw fail_ts("truncated frame: " + std::to_string(declared) + " rows declared, " +
                    std::to_string(r) + " present");
    // The next frame's header where a row should be (a column not parsed would otherwise
    // meet 'TIMESTEP' first: "not a number").
    if (const auto t = trim(line); starts_with(t, "ITEM:"))
      throw fail_ts("truncated frame: " + std::to_string(declared) + " rows declared, " +
                    std::to_string(r) + " present");
    if (static_cast<double>((f.rows + 1) * nc) * sizeof(double) > frame_budget)
      io::check_memory_budget(path_, ts + ": a frame of " + std::to_string(declared) + " rows x " +
                                         std::to_string(nc) + " columns",
                              static_cast<double>(declared) * static_cast<double>(nc) * sizeof(double));
    if ((f.rows + 1) * nc > f.values.size())
      f.values.resize(std::max<std::size_t>({64, (f.rows + 1) * nc, f.values.size() * 2}));
    double* out = f.values.data() + f.rows * nc;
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
      if (mask_[c] & 1) {
        double v = 0;
        const char* b = (*p == '+') ? p + 1 : p;
        auto res = std::from_chars(b, q, v);
        if (res.ec != std::errc() || res.ptr != q) {
          if (starts_with(std::string_view(p, static_cast<std::size_t>(q - p)), "ITEM:"))
            throw fail_ts("truncated frame: " + std::to_string(declared) + " rows declared, " +
                          std::to_string(r) + " present");
          throw fail_ts("column '" + f.columns[c] + "': not a number: " +
                        io::quote(std::string_view(p, static_cast<std::size_t>(q - p))));
        }
        if ((mask_[c] & 2) && std::fabs(v) >= 999999.5 && std::find_if(p, q, [](char ch) {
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
      if (c > 0 && starts_with(trim(line), "ITEM:"))
        throw fail_ts("truncated frame: " + std::to_string(declared) + " rows declared, " +
                      std::to_string(r) + " present");
      throw fail_ts("row has " + std::string(c > nc ? "more" : std::to_string(c)) +
                    " fields, the header names " + std::to_string(nc) + " columns");
    }
    ++f.rows;
  }
  // Exactly rows x columns (dump_reader.hpp), not the larger size an earlier frame left in
  // the reused buffer; shrinking keeps the capacity, so no reallocation (fuzz finding F5).
  f.values.resize(f.rows * nc);
  return true;
}

}  // namespace forcescape::dem
