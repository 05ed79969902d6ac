// What `diagram image` (cmd_diagram_image.cpp, full binary only) shares with `diagram
// graph` (cmd_diagram.cpp, both binaries): the help text, --dims, --out and --summary.
// Light on purpose: no imaging header, so the light front end never sees OpenCV types.
#pragma once
#include "args.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/output_file.hpp"
#include "forcescape/topology/diagram.hpp"
#include "forcescape/topology/dim_set.hpp"
#include "forcescape/topology/representatives.hpp"

namespace forcescape::cli {

extern const char* const kDiagramHelp;  // `forcescape diagram --help`

// --dims LIST (default 0,1), each in 0..max_dim; UsageError otherwise.
topology::DimSet parse_diagram_dims(const Args& a, int max_dim);
// The diagram CSV to --out F, or to stdout.
void write_diagram_out(const Args& a, const topology::Diagram& d, const io::LocationColumns* loc);
// --summary: counts and total persistence per dimension on stderr.
void print_diagram_summary(const topology::Diagram& d, topology::DimSet dims);

// --cycles FILE [--cycles-top K] [--cycles-dims LIST] (docs/representatives.md): which
// classes get representative cycles. `computed` = the diagram's --dims; dims with
// representatives are 0 and 1. UsageError (one line) for K < 1, a dimension not computed
// or without representatives, --cycles-top/--cycles-dims without --cycles.
struct CyclesRequest {
  std::string path;  // empty: off (nothing is computed)
  std::size_t top = 10;
  topology::DimSet dims;
  bool on() const { return !path.empty(); }
};
CyclesRequest parse_cycles_request(const Args& a, topology::DimSet computed);
// The K most persistent points of each asked dimension, in diagram order.
std::vector<std::size_t> cycle_points(const topology::Diagram& d, const CyclesRequest& r);
// One row per cell of each class into f (opened on r.path before the diagram is written,
// so that a refused path fails first), committed.
void write_image_cycles(io::OutputFile& f, const topology::Diagram& d,
                        const std::vector<topology::ImageRepresentative>& reps);
void write_graph_cycles(io::OutputFile& f, const topology::WeightedGraph& g, const topology::Diagram& d,
                        const std::vector<topology::GraphRepresentative>& reps);

}  // namespace forcescape::cli
