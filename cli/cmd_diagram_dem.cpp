// forcescape diagram dem: the flag-complex persistence diagram of one frame of a
// LAMMPS/LIGGGHTS dump pair (docs/cli.md, "The command contract"). Every contact is an edge, weight = magnitude
// of the chosen force; vertices = particles at their strongest contact.
#include <cstdio>
#include <stdexcept>

#include "args.hpp"
#include "commands.hpp"
#include "dem_options.hpp"
#include "forcescape/dem/contact_detection.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/lammps_import.hpp"
#include "forcescape/dem/source_options.hpp"
#include "forcescape/io/budget.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/io/output_file.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "forcescape/topology/measures.hpp"

namespace forcescape::cli {
namespace {

constexpr const char* kHelp = R"(usage:
  forcescape diagram dem --atoms A --contacts C --frame K --columns MAP
                         [--weight normal|tangential|total|COLUMN] [--dims 0,1] [--out F]
  forcescape diagram dem --h5md run.h5 [--h5md-group G] [--h5md-contacts NAME] [--columns MAP]
                         --frame K ...

Superlevel flag-complex persistence of frame K (0-based, in file order) of a dump pair:
A a `dump custom` atom file, C a `dump local` contact file (plain or .gz), frames
matched by timestep. Every contact is an edge weighted by the magnitude of the chosen
force (default normal); a particle enters at its strongest contact, a triangle
(tetrahedron) at its weakest edge. Strong contacts enter first; classes alive at the
floor (0) are essential.

--h5md F: an H5MD 1.1 file instead of the dump pair (particles group --h5md-group, contact
  pairs /connectivity/--h5md-contacts; see forcescape measures --help and docs/dem.md);
  --columns is optional there (the file's quantities by their names).

--columns MAP: which contact column holds what (see forcescape measures dem --help),
  e.g. LIGGGHTS from c_pgl[7]: id1=1,id2=2,fnx=7,fny=8,fnz=9,ftx=10,fty=11,ftz=12

options:
  --weight W         normal (default), tangential, total, or a contact column (name as in
                     ITEM: ENTRIES or 1-based position; its absolute value)
  --dims LIST        dimensions, up to 2 (default 0,1)
  --wall-types LIST, --wall-ids LIST   mark wall particles (by type / id)
  --exclude-walls    leave out contacts touching a wall particle
  --cutoff X         leave out contacts with weight below X
  --floor X          where the filtration stops (default 0)
  --skip-unmatched   skip frames whose timestep the other file lacks
  --detect-contacts  no contact file: contacts from positions and radii (CGAL kd-tree,
                     periodic-aware), normal force from overlaps by --force-model
                     linear|hertz with --kn K [--gamma-n G --density RHO]; Ft = 0
  --out F            write the CSV to F (default stdout)
Extra columns: birth_u,birth_v,death_u,death_v = particle ids of the contact at which
the class is born / dies (empty for an essential class's death).
)";

}  // namespace

int cmd_diagram_dem(const Argv& argv) {
  const auto parsed = dem_graph_args(argv, OptionTable{{"frame", "out"}, {"summary"}}, kHelp);
  if (!parsed) return 0;  // --help
  const Args& a = *parsed;
  if (!a.has("frame")) throw UsageError("--frame is required");
  auto [spec, go] = dem_graph_input(a);
  const long long frame = a.get_int("frame", 0);
  if (frame < 0) throw UsageError("--frame must be >= 0");
  const dem::GraphViewOptions& gv = go.view;
  const topology::FlagOptions& fo = go.flag;

  dem::FrameSource reader(std::move(spec));
  const std::string& atoms = reader.spec().particles;
  const std::string& contacts = reader.network_file();
  dem::ContactNetwork net;
  for (long long k = 0; k <= frame; ++k)
    if (!(k < frame ? reader.skip(net) : reader.next(net)))
      throw io::InputError::at(atoms, "frame " + std::to_string(frame) + ": the dump pair has only " +
                                          std::to_string(k) + " frames");
  topology::WeightedGraph g;
  try {
    dem::graph_view(net, gv, g);
  } catch (const std::invalid_argument& e) {
    throw io::InputError::at(contacts, "timestep " + std::to_string(net.timestep) + ": " + e.what());
  }
  // The refusal names the frame (issue 14.5: it named the contact file only).
  io::check_flag_budget(contacts + ": timestep " + std::to_string(net.timestep), g, fo.dims.max_dim());
  const topology::Diagram d = topology::flag_persistence(g, fo);
  io::LocationColumns loc;
  loc.header = {"birth_u", "birth_v", "death_u", "death_v"};
  loc.cells = [&g](const topology::PersistencePoint& p, std::vector<std::string>& out) {
    for (std::int64_t c : {p.birth_cell, p.death_cell}) {
      if (c < 0) {
        out.insert(out.end(), 2, std::string());
      } else {
        const auto& e = g.edges[static_cast<std::size_t>(c)];
        out.push_back(std::to_string(e.u));
        out.push_back(std::to_string(e.v));
      }
    }
  };
  io::OutputFile f(a.get_or("out", "-"));
  io::write_diagram_csv(f.stream(), d, &loc);
  f.commit();
  if (a.flag("summary")) {
    std::fprintf(stderr, "timestep %lld: %zu particles, %zu contacts, %zu edges\n",
                 static_cast<long long>(net.timestep), net.particles.size(), net.contacts.size(),
                 g.edges.size());
    for (int k = 0; k <= fo.dims.max_dim(); ++k)
      if (fo.dims.has(k))
        std::fprintf(stderr, "dim %d: %zu points, total persistence %s\n", k, d.count(k),
                     io::format_double(topology::total_persistence(d, k)).c_str());
  }
  return 0;
}

}  // namespace forcescape::cli
