// forcescape diagram graph (and the help of `diagram`): one persistence diagram of an edge
// list, written as diagram CSV. `diagram image` is in cmd_diagram_image.cpp (it needs
// OpenCV, so only the full binary has it), `diagram dem` in cmd_diagram_dem.cpp; main.cpp
// dispatches on the input kind.
#include <cstdio>

#include "args.hpp"
#include "commands.hpp"
#include "diagram_common.hpp"
#include "forcescape/io/budget.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/edge_list_csv.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/io/output_file.hpp"
#include "forcescape/io/log.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "forcescape/topology/measures.hpp"

namespace forcescape::cli {

const char* const kDiagramHelp = R"(usage:
  forcescape diagram image FILE [--dims 0,1] [--connectivity 8|4] [--floor 0] [--out F]
  forcescape diagram graph FILE.csv [--dims 0,1] [--floor 0] [--out F]
  forcescape diagram dem --atoms A --contacts C --frame K --columns MAP [...]   (see
                         forcescape diagram dem --help)

Superlevel persistence: bright pixels / strong contacts enter first. Each point of the
diagram is a class (dim 0: a cluster; dim 1: a loop/hole; dim 2: a void) born at the level
`birth` and gone at `death` (birth >= death). A class still alive when the filtration
reaches the floor is essential: death = floor, essential = 1. Zero-lifespan points are
left out.

image: an 8- or 16-bit grey PNG/TIFF (colour: luminance, or --channel). Raw pixel values,
  no preprocessing (use `forcescape preprocess` first for the thesis' pipeline).
  --connectivity 8   pixels are squares; regions touching at a corner are one cluster
                     (GUDHI's top_dimensional_cells). Default.
  --connectivity 4   pixels are points joined to their 4 neighbours.
  Extra columns: birth_x,birth_y,death_x,death_y (pixel where the class is born/dies).
graph: an edge list u,v,weight (weights >= 0, e.g. normal forces). Flag complex:
  particle = strongest contact, triangle/tetrahedron = weakest of its contacts.
  --dims up to 2 (dim 2 needs tetrahedra). Extra columns: birth_u,birth_v,death_u,death_v
  (the contact at which the class is born/dies).

options:
  --dims LIST     dimensions to compute, e.g. 0 or 0,1 (default 0,1). Only those are built.
  --floor X       where the filtration stops (default 0).
  --channel C     image colour channel: luminance|red|green|blue (default luminance).
  --out F         write the CSV to F (default stdout).
  --summary       print counts and total persistence per dimension on stderr.
)";

topology::DimSet parse_diagram_dims(const Args& a, int max_dim) {
  topology::DimSet dims;
  for (int d : parse_int_list(a.get_or("dims", "0,1"), "dims")) {
    if (d < 0 || d > max_dim)
      throw UsageError("--dims: dimension " + std::to_string(d) + " is not in 0.." +
                       std::to_string(max_dim));
    dims.add(d);
  }
  return dims;
}

void write_diagram_out(const Args& a, const topology::Diagram& d, const io::LocationColumns* loc) {
  io::OutputFile f(a.get_or("out", "-"));
  io::write_diagram_csv(f.stream(), d, loc);
  f.commit();
}

void print_diagram_summary(const topology::Diagram& d, topology::DimSet dims) {
  for (int k = 0; k <= dims.max_dim(); ++k) {
    if (!dims.has(k)) continue;
    std::size_t ess = 0;
    for (const auto& p : d.points) ess += (p.dim == k && p.essential);
    std::fprintf(stderr, "dim %d: %zu points (%zu essential), total persistence %s\n", k,
                 d.count(k), ess, io::format_double(topology::total_persistence(d, k)).c_str());
  }
}

int cmd_diagram_graph(const Argv& argv) {
  Args a(argv, {"dims", "floor", "out"}, {"summary"});
  if (a.help()) {
    std::fputs(kDiagramHelp, stdout);
    return 0;
  }
  if (a.positional().size() != 1) throw UsageError("diagram graph needs exactly one FILE.csv");
  const std::string path = a.positional()[0];
  topology::FlagOptions opt;
  opt.dims = parse_diagram_dims(a, 2);
  opt.floor = a.get_double("floor", 0);
  const topology::WeightedGraph g = io::read_edge_list_csv(path);
  io::check_flag_budget(path, g, opt.dims.max_dim());
  topology::Diagram d;
  try {
    d = topology::flag_persistence(g, opt);
  } catch (const std::invalid_argument& e) {
    throw io::InputError::at(path, e.what());
  }
  io::LocationColumns loc;
  loc.header = {"birth_u", "birth_v", "death_u", "death_v"};
  loc.cells = [&g](const topology::PersistencePoint& p, std::vector<std::string>& out) {
    for (std::int64_t c : {p.birth_cell, p.death_cell}) {
      if (c < 0) {
        out.insert(out.end(), 2, std::string());
      } else {
        const auto& e = g.edges[static_cast<std::size_t>(c)];
        out.push_back(std::to_string(std::min(e.u, e.v)));
        out.push_back(std::to_string(std::max(e.u, e.v)));
      }
    }
  };
  write_diagram_out(a, d, &loc);
  if (a.flag("summary")) {
    std::fprintf(stderr, "%s: %zu edges\n", path.c_str(), g.edges.size());
    print_diagram_summary(d, opt.dims);
  }
  return 0;
}

// `diagram` alone, `diagram --help`, or an input kind main.cpp does not know.
int cmd_diagram(const Argv& argv) {
  if (argv.empty() || argv[0] == "--help" || argv[0] == "-h") {
    std::fputs(kDiagramHelp, argv.empty() ? stderr : stdout);
    return argv.empty() ? 2 : 0;
  }
  throw UsageError("unknown input kind '" + argv[0] + "' (image, graph or dem)");
}

}  // namespace forcescape::cli
