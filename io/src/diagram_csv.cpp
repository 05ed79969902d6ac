// Diagram CSV writer and reader (docs/architecture.md, "File formats").
#include "forcescape/io/diagram_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <ostream>

#include "file_text.hpp"
#include "forcescape/io/csv.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::io {

namespace {
using common::append_double;
using common::append_int;
}  // namespace

LocationColumns grid_location_columns(const topology::Diagram& d) {
  const auto nx = d.shape[0], ny = d.shape[1];
  const bool three_d = d.shape[2] > 1;
  LocationColumns loc;
  loc.header = three_d ? std::vector<std::string>{"birth_x", "birth_y", "birth_z", "death_x",
                                                  "death_y", "death_z"}
                       : std::vector<std::string>{"birth_x", "birth_y", "death_x", "death_y"};
  loc.cells = [nx, ny, three_d](const topology::PersistencePoint& p,
                                std::vector<std::string>& out) {
    for (std::int64_t c : {p.birth_cell, p.death_cell}) {
      if (c < 0) {
        out.insert(out.end(), three_d ? 3 : 2, std::string());
        continue;
      }
      out.push_back(std::to_string(c % nx));
      out.push_back(std::to_string((c / nx) % ny));
      if (three_d) out.push_back(std::to_string(c / (nx * ny)));
    }
  };
  return loc;
}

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
  // Written out in 64 KB pieces: a buffer that stays in cache and is allocated once
  // (growing one string to 1 MB cost its copies and ~250 first-touch page faults).
  constexpr std::size_t kChunk = std::size_t{1} << 16;
  std::string buf;
  buf.reserve(kChunk + 4096);
  buf = "dim,birth,death,essential";
  if (loc)
    for (const auto& h : loc->header) buf += "," + h;
  buf += '\n';
  std::vector<std::string> extra;
  for (const auto& p : d.points) {
    append_int(buf, p.dim);
    buf += ',';
    append_double(buf, p.birth);
    buf += ',';
    append_double(buf, p.death);
    buf += p.essential ? ",1" : ",0";
    if (loc) {
      extra.clear();
      loc->cells(p, extra);
      for (const auto& e : extra) {
        buf += ',';
        buf += e;
      }
    }
    buf += '\n';
    if (buf.size() >= kChunk) {
      out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
      buf.clear();
    }
  }
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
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
