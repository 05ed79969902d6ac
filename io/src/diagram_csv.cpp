// Diagram CSV writer and reader (docs/architecture.md, "File formats").
#include "forcescape/io/diagram_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <memory>
#include <ostream>
#include <stdexcept>

#include "file_text.hpp"
#include "forcescape/io/csv.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::io {

LocationColumns grid_location_columns(const topology::Diagram& d) {
  const auto nx = d.shape[0], ny = d.shape[1];
  const bool three_d = d.shape[2] > 1;
  LocationColumns loc;
  loc.header = three_d ? std::vector<std::string>{"birth_x", "birth_y", "birth_z", "death_x",
                                                  "death_y", "death_z"}
                       : std::vector<std::string>{"birth_x", "birth_y", "death_x", "death_y"};
  loc.ints = [nx, ny, three_d](const topology::PersistencePoint& p, std::int64_t* out) {
    for (std::int64_t c : {p.birth_cell, p.death_cell}) {
      if (c < 0) {
        *out++ = LocationColumns::kEmptyCell;
        *out++ = LocationColumns::kEmptyCell;
        if (three_d) *out++ = LocationColumns::kEmptyCell;
        continue;
      }
      *out++ = c % nx;
      *out++ = (c / nx) % ny;
      if (three_d) *out++ = c / (nx * ny);
    }
  };
  return loc;
}

LocationColumns graph_location_columns(const topology::WeightedGraph& g) {
  LocationColumns loc;
  loc.header = {"birth_u", "birth_v", "death_u", "death_v"};
  loc.ints = [&g](const topology::PersistencePoint& p, std::int64_t* out) {
    for (std::int64_t c : {p.birth_cell, p.death_cell}) {
      if (c < 0) {
        *out++ = LocationColumns::kEmptyCell;
        *out++ = LocationColumns::kEmptyCell;
        continue;
      }
      const auto& e = g.edges[static_cast<std::size_t>(c)];
      *out++ = std::min(e.u, e.v);
      *out++ = std::max(e.u, e.v);
    }
  };
  return loc;
}

namespace {

// The rows go into one 64 KB buffer, allocated once, that stays in cache and is handed
// to the stream when full (growing one string to 1 MB cost its copies and ~250
// first-touch page faults). Numbers are std::to_chars straight into it: the same
// shortest round-trip text as common::append_double / append_int, without a string
// append per field (with std::to_string cells through a vector<string>, writing was 17%
// of `diagram graph` on the 50,000-disk packing).
class RowBuffer {
 public:
  static constexpr std::size_t kChunk = std::size_t{1} << 16;
  // Room for one row of numbers: dim, two doubles (<= 24 chars each), essential and
  // kMaxInts integers (<= 20 chars each) with their commas.
  static constexpr std::size_t kRowMax = 32 + 2 * 32 + 4 + LocationColumns::kMaxInts * 24;

  explicit RowBuffer(std::ostream& out) : out_(out), buf_(new char[kChunk + 2 * kRowMax]), p_(buf_.get()) {}
  char* p() { return p_; }
  void set(char* p) { p_ = p; }
  // Called between rows: hands the buffer over once it holds kChunk bytes.
  void row_done() {
    if (static_cast<std::size_t>(p_ - buf_.get()) >= kChunk) flush();
  }
  // Bytes of any length (header names, string cells): afterwards at least kRowMax bytes
  // are still free, for the rest of a row.
  void put(std::string_view s) {
    if (static_cast<std::size_t>(p_ - buf_.get()) + s.size() > kChunk + kRowMax) {
      flush();
      if (s.size() > kChunk + kRowMax) {
        out_.write(s.data(), static_cast<std::streamsize>(s.size()));
        return;
      }
    }
    std::memcpy(p_, s.data(), s.size());
    p_ += s.size();
  }
  void flush() {
    out_.write(buf_.get(), static_cast<std::streamsize>(p_ - buf_.get()));
    p_ = buf_.get();
  }

 private:
  std::ostream& out_;
  std::unique_ptr<char[]> buf_;
  char* p_;
};

}  // namespace

void write_diagram_csv(std::ostream& out, const topology::Diagram& diagram,
                       const LocationColumns* loc) {
  // Engines return canonical diagrams: only a diagram built by hand pays for a sorted copy.
  const bool canonical = std::is_sorted(diagram.points.begin(), diagram.points.end(), topology::canonical_less);
  topology::Diagram sorted;
  if (!canonical) {
    sorted = diagram;
    sorted.canonicalize();
  }
  const topology::Diagram& d = canonical ? diagram : sorted;
  const bool ints = loc && loc->ints;
  const std::size_t n_ints = ints ? loc->header.size() : 0;
  if (n_ints > LocationColumns::kMaxInts)
    throw std::logic_error("write_diagram_csv: more than LocationColumns::kMaxInts integer columns");
  RowBuffer buf(out);
  buf.put("dim,birth,death,essential");
  if (loc)
    for (const auto& h : loc->header) {
      buf.put(",");
      buf.put(h);
    }
  buf.put("\n");
  std::vector<std::string> extra;
  // Integer cells are gathered kBlock points ahead of their formatting: the lookups they
  // make (a graph point's two edges, anywhere in a 2 MB edge array) then miss the cache
  // side by side instead of one at a time between conversions (they were 85% of the
  // writer's time on the 50,000-disk packing).
  constexpr std::size_t kBlock = 256;
  std::vector<std::int64_t> cells(ints ? kBlock * n_ints : 0);
  const std::size_t n = d.points.size();
  for (std::size_t i0 = 0; i0 < n; i0 += kBlock) {
    const std::size_t i1 = std::min(n, i0 + kBlock);
    if (ints)
      for (std::size_t i = i0; i < i1; ++i) loc->ints(d.points[i], cells.data() + (i - i0) * n_ints);
    for (std::size_t i = i0; i < i1; ++i) {
      const auto& p = d.points[i];
      // kRowMax bytes are free here (row_done keeps at most kChunk in the buffer).
      char* w = buf.p();
      w = std::to_chars(w, w + 24, static_cast<std::int64_t>(p.dim)).ptr;
      *w++ = ',';
      w = std::to_chars(w, w + 32, p.birth).ptr;
      *w++ = ',';
      w = std::to_chars(w, w + 32, p.death).ptr;
      *w++ = ',';
      *w++ = p.essential ? '1' : '0';
      if (ints) {
        const std::int64_t* cell = cells.data() + (i - i0) * n_ints;
        for (std::size_t k = 0; k < n_ints; ++k) {
          *w++ = ',';
          if (cell[k] != LocationColumns::kEmptyCell) w = std::to_chars(w, w + 24, cell[k]).ptr;
        }
      } else if (loc) {
        buf.set(w);
        extra.clear();
        loc->cells(p, extra);
        for (const auto& e : extra) {
          buf.put(",");
          buf.put(e);
        }
        w = buf.p();
      }
      *w++ = '\n';
      buf.set(w);
      buf.row_done();
    }
  }
  buf.flush();
  out.flush();
  if (!out) throw std::runtime_error("write failed (disk full or closed output?)");
}

namespace {
topology::Diagram read_diagram(const std::string& path, bool canonical) {
  const detail::FileText file = detail::read_file_text(path);
  const std::string_view text = file.view();
  topology::Diagram d;
  std::vector<std::string_view> f;
  int c_dim = -1, c_birth = -1, c_death = -1, c_ess = -1;
  std::size_t n_cols = 0;
  bool have_header = false;
  for_each_line(text, [&](std::int64_t line_no, std::string_view line) {
    split_csv_line(line, f);
    if (!have_header) {
      c_dim = unique_column(f, "dim", path, line_no);
      c_birth = unique_column(f, "birth", path, line_no);
      c_death = unique_column(f, "death", path, line_no);
      c_ess = unique_column(f, "essential", path, line_no);
      if (c_dim < 0 || c_birth < 0 || c_death < 0)
        throw InputError::at(path, line_no,
                             "header must name the columns dim,birth,death[,essential] (found " + quote(line) + ")");
      n_cols = f.size();
      have_header = true;
      return;
    }
    if (f.size() != n_cols)
      throw InputError::at(path, line_no,
                           "expected " + std::to_string(n_cols) + " fields, found " +
                               std::to_string(f.size()));
    auto dim = parse_int64(f[c_dim]);
    if (!dim || *dim < 0 || *dim > 31)
      throw InputError::at(path, line_no, "dim " + quote(f[c_dim]) + " is not an integer in 0..31");
    auto birth = parse_double(f[c_birth]);
    auto death = parse_double(f[c_death]);
    if (!birth || !std::isfinite(*birth))
      throw InputError::at(path, line_no, "birth " + quote(f[c_birth]) + " " + number_problem(f[c_birth]));
    if (!death || !std::isfinite(*death))
      throw InputError::at(path, line_no, "death " + quote(f[c_death]) + " " + number_problem(f[c_death]));
    if (*birth < *death)
      throw InputError::at(path, line_no, "birth < death (the superlevel convention needs birth >= death)");
    bool essential = false;
    if (c_ess >= 0) {
      auto e = parse_int64(f[c_ess]);
      if (!e || (*e != 0 && *e != 1))
        throw InputError::at(path, line_no, "essential " + quote(f[c_ess]) + " is not 0 or 1");
      essential = *e == 1;
    }
    topology::PersistencePoint p;
    p.dim = static_cast<std::int32_t>(*dim);
    p.birth = *birth;
    p.death = *death;
    p.essential = essential;
    d.points.push_back(p);
  });
  if (!have_header) throw InputError::at(path, "empty file (expected a header dim,birth,death,essential)");
  if (canonical) d.canonicalize();
  return d;
}
}  // namespace

topology::Diagram read_diagram_csv(const std::string& path) { return read_diagram(path, true); }

topology::Diagram read_diagram_csv_file_order(const std::string& path) {
  return read_diagram(path, false);
}

}  // namespace forcescape::io
