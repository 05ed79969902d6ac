// forcescape diagram graph (and the help of `diagram`): one persistence diagram of an edge
// list, written as diagram CSV. `diagram image` is in cmd_diagram_image.cpp (it needs
// OpenCV, so only the full binary has it), `diagram dem` in cmd_diagram_dem.cpp; main.cpp
// dispatches on the input kind.
#include <algorithm>
#include <cstdio>
#include <optional>
#include <stdexcept>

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
#include "forcescape/topology/representatives.hpp"

namespace forcescape::cli {

const char* const kDiagramHelp = R"(usage:
  forcescape diagram image FILE [--dims 0,1] [--connectivity 8|4] [--floor 0] [--out F]
                           [--mask FILE] [--mask-circle X,Y,R] [--mask-polygon X1,Y1,...]
                           [--cycles C.csv [--cycles-top K] [--cycles-dims LIST]]
  forcescape diagram graph FILE.csv [--dims 0,1] [--floor 0] [--out F]
                           [--cycles C.csv [--cycles-top K] [--cycles-dims LIST]]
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
  --mask FILE        keep the non-zero pixels of FILE (the image's size; a mask that is
                     not two-valued, e.g. a JPEG, is cut at half its range, said once)
  --mask-circle X,Y,R  keep the pixels whose centre (x, y), column and row from 0, is
                     within R of (X, Y), the circle included
  --mask-polygon X1,Y1,X2,Y2,...  keep the pixels whose centre is inside the polygon
                     or on its edges (even-odd rule). Masks given together intersect.
                     Masked pixels are outside the complex: they never enter, so a
                     class that only they would end is essential (death = floor).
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
  --cycles C      write representative cycles of the most persistent classes to C: one
                  row per cell (image: the cluster's pixels, dim 0; the edges of the
                  hole's boundary, dim 1; graph: the contacts and particles of the
                  component or loop). Format in docs/representatives.md. Off by default
                  (then nothing of it is computed).
  --cycles-top K  how many classes per dimension, most persistent first (default 10).
  --cycles-dims LIST  the dimensions with cycles (default: the computed ones of 0, 1).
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

CyclesRequest parse_cycles_request(const Args& a, topology::DimSet computed) {
  CyclesRequest r;
  if (!a.has("cycles")) {
    for (const char* o : {"cycles-top", "cycles-dims"})
      if (a.has(o)) throw UsageError(std::string("--") + o + " needs --cycles FILE");
    return r;
  }
  r.path = *a.get("cycles");
  if (r.path.empty()) throw UsageError("--cycles needs a file name");
  if (r.path == a.get_or("out", "-")) throw UsageError("--cycles and --out name the same file ('" + r.path + "')");
  const long long k = a.get_int("cycles-top", 10);
  if (k < 1) throw UsageError("--cycles-top must be at least 1 (got " + std::to_string(k) + ")");
  r.top = static_cast<std::size_t>(k);
  if (auto list = a.get("cycles-dims")) {
    for (int d : parse_int_list(*list, "cycles-dims")) {
      if (d != 0 && d != 1)
        throw UsageError("--cycles-dims: no representative cycles for dimension " + std::to_string(d) +
                         " (dims 0 and 1)");
      if (!computed.has(d))
        throw UsageError("--cycles-dims: dimension " + std::to_string(d) + " is not computed (add it to --dims)");
      r.dims.add(d);
    }
  } else {
    for (int d : {0, 1})
      if (computed.has(d)) r.dims.add(d);
    if (r.dims.empty()) throw UsageError("--cycles: none of the computed dimensions has representatives (dims 0 and 1)");
  }
  return r;
}

std::vector<std::size_t> cycle_points(const topology::Diagram& d, const CyclesRequest& r) {
  std::vector<std::size_t> out;
  for (int k : {0, 1})
    if (r.dims.has(k))
      for (std::size_t i : topology::most_persistent(d, k, r.top)) out.push_back(i);
  std::sort(out.begin(), out.end());
  return out;
}

namespace {
void cycle_prefix(std::string& row, std::size_t i, const topology::PersistencePoint& p) {
  row = std::to_string(i) + ',' + std::to_string(p.dim) + ',' + io::format_double(p.birth) + ',' +
        io::format_double(p.death) + ',' + (p.essential ? "1" : "0");
}
}  // namespace

void write_image_cycles(io::OutputFile& f, const topology::Diagram& d,
                        const std::vector<topology::ImageRepresentative>& reps) {
  auto& os = f.stream();
  os << "point,dim,birth,death,essential,cell,x,y,axis\n";
  const std::int64_t nx = d.shape[0];
  std::string pre;
  for (const auto& rep : reps) {
    cycle_prefix(pre, rep.point, d.points[rep.point]);
    if (rep.dim == 0)
      for (std::int64_t q : rep.pixels) os << pre << ",pixel," << q % nx << ',' << q / nx << ",\n";
    else
      for (const auto& e : rep.edges) os << pre << ",edge," << e.x << ',' << e.y << ',' << (e.axis ? 'y' : 'x') << '\n';
  }
  f.commit();
}

void write_graph_cycles(io::OutputFile& f, const topology::WeightedGraph& g, const topology::Diagram& d,
                        const std::vector<topology::GraphRepresentative>& reps) {
  auto& os = f.stream();
  os << "point,dim,birth,death,essential,cell,u,v\n";
  std::string pre;
  for (const auto& rep : reps) {
    cycle_prefix(pre, rep.point, d.points[rep.point]);
    std::vector<std::pair<std::int64_t, std::int64_t>> pairs;
    for (std::size_t e : rep.contacts)
      pairs.emplace_back(std::min(g.edges[e].u, g.edges[e].v), std::max(g.edges[e].u, g.edges[e].v));
    std::sort(pairs.begin(), pairs.end());
    for (const auto& [u, v] : pairs) os << pre << ",contact," << u << ',' << v << '\n';
    for (std::int64_t u : rep.particles) os << pre << ",particle," << u << ",\n";
  }
  f.commit();
}

int cmd_diagram_graph(const Argv& argv) {
  Args a(argv, {"dims", "floor", "out", "cycles", "cycles-top", "cycles-dims"}, {"summary"});
  if (a.help()) {
    std::fputs(kDiagramHelp, stdout);
    return 0;
  }
  if (a.positional().size() != 1) throw UsageError("diagram graph needs exactly one FILE.csv");
  const std::string path = a.positional()[0];
  topology::FlagOptions opt;
  opt.dims = parse_diagram_dims(a, 2);
  opt.floor = a.get_double("floor", 0);
  const CyclesRequest cycles = parse_cycles_request(a, opt.dims);
  const topology::WeightedGraph g = io::read_edge_list_csv(path);
  io::check_flag_budget(path, g, opt.dims.max_dim());
  topology::Diagram d;
  try {
    d = topology::flag_persistence(g, opt);
  } catch (const std::invalid_argument& e) {
    throw io::InputError::at(path, e.what());
  }
  const io::LocationColumns loc = io::graph_location_columns(g);
  std::optional<io::OutputFile> cf;
  std::vector<topology::GraphRepresentative> reps;
  if (cycles.on()) {
    cf.emplace(cycles.path);
    try {
      reps = topology::graph_representatives(g, d, opt, cycle_points(d, cycles));
    } catch (const std::invalid_argument& e) {
      throw io::InputError::at(path, e.what());
    }
  }
  write_diagram_out(a, d, &loc);
  if (cf) write_graph_cycles(*cf, g, d, reps);
  if (a.flag("summary")) {
    std::fprintf(stderr, "%s: %zu edges\n", path.c_str(), g.edges.size());
    print_diagram_summary(d, opt.dims);
  }
  return 0;
}

// `diagram` alone, `diagram --help`, or an input kind main.cpp does not know.
int cmd_diagram(const Argv& argv) {
  if (const auto rc = group_help(argv, kDiagramHelp)) return *rc;
  throw UsageError("unknown input kind '" + argv[0] + "' (image, graph or dem)");
}

}  // namespace forcescape::cli
