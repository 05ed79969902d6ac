// Diagram CSV (docs/architecture.md, "File formats"): header "dim,birth,death,essential"
// and optional further columns; one row per point, numbers written so they round-trip.
#pragma once
#include <climits>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "forcescape/common/number_format.hpp"
#include "forcescape/topology/diagram.hpp"
#include "forcescape/topology/weighted_graph.hpp"

namespace forcescape::io {

// Extra columns describing where a point is born and dies. `header` lists their names;
// for one point, either `ints(point, out)` stores exactly header.size() integers in
// out[0..) (kEmptyCell for an empty field; the writer formats them straight into its
// buffer: what every location column is, and 4-5x cheaper than strings), or, when ints
// is not set, `cells(point, out)` appends exactly header.size() strings.
struct LocationColumns {
  static constexpr std::int64_t kEmptyCell = INT64_MIN;
  static constexpr std::size_t kMaxInts = 8;  // header.size() <= kMaxInts when ints is set
  std::vector<std::string> header;
  std::function<void(const topology::PersistencePoint&, std::int64_t* out)> ints;
  std::function<void(const topology::PersistencePoint&, std::vector<std::string>&)> cells;
};

// Grid locations as birth_x,birth_y[,birth_z],death_x,death_y[,death_z] (empty cells for
// an essential point's death). Uses d.shape.
LocationColumns grid_location_columns(const topology::Diagram& d);
// Graph locations as birth_u,birth_v,death_u,death_v: the ends of the edge (an index
// into g.edges) at which the point is born and dies, smaller id first (empty cells for
// an essential point's death), as `diagram graph` writes them. Keeps a reference to g.
LocationColumns graph_location_columns(const topology::WeightedGraph& g);

// Writes d (canonical order) to out. Throws std::runtime_error on a write failure.
void write_diagram_csv(std::ostream& out, const topology::Diagram& d,
                       const LocationColumns* loc = nullptr);

// Reads a diagram CSV. Requires the columns dim,birth,death (essential optional, default
// 0) by header name; rejects non-finite values, birth < death, bad dims. Throws
// InputError naming the file and line.
topology::Diagram read_diagram_csv(const std::string& path);
// The same, the points left in file order (not canonicalised): for outputs that name
// points by their row, e.g. `forcescape distance --matching`.
topology::Diagram read_diagram_csv_file_order(const std::string& path);

// Number formatting (shortest text that round-trips a double) is common's:
// common/include/forcescape/common/number_format.hpp.
using common::format_double;
using common::format_or_empty;
using common::format_finite_or_empty;

}  // namespace forcescape::io
