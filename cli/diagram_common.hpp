// What `diagram image` (cmd_diagram_image.cpp, full binary only) shares with `diagram
// graph` (cmd_diagram.cpp, both binaries): the help text, --dims, --out and --summary.
// Light on purpose: no imaging header, so the light front end never sees OpenCV types.
#pragma once
#include "args.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/topology/diagram.hpp"
#include "forcescape/topology/dim_set.hpp"

namespace forcescape::cli {

extern const char* const kDiagramHelp;  // `forcescape diagram --help`

// --dims LIST (default 0,1), each in 0..max_dim; UsageError otherwise.
topology::DimSet parse_diagram_dims(const Args& a, int max_dim);
// The diagram CSV to --out F, or to stdout.
void write_diagram_out(const Args& a, const topology::Diagram& d, const io::LocationColumns* loc);
// --summary: counts and total persistence per dimension on stderr.
void print_diagram_summary(const topology::Diagram& d, topology::DimSet dims);

}  // namespace forcescape::cli
