// Fuzzes the LAMMPS/LIGGGHTS import end to end: an atom dump and a contact dump matched
// by timestep (dem::DumpPairReader) -> ContactNetwork -> weighted graph -> flag
// persistence on small frames. The input holds three parts separated by a line "%%":
// the --columns MAP, the atom dump, the contact dump.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "forcescape/dem/column_map.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/lammps_import.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "fuzz_util.hpp"

using namespace forcescape;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto parts = fuzz::split_parts({reinterpret_cast<const char*>(data), size}, 3);
  std::string map_text(parts[0]);
  while (!map_text.empty() && (map_text.back() == '\n' || map_text.back() == '\r')) map_text.pop_back();
  dem::ColumnMap map;
  try {
    map = dem::ColumnMap::parse(map_text);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const std::string atoms = fuzz::write_temp("atoms", parts[1], ".dump");
  const std::string contacts = fuzz::write_temp("contacts", parts[2], ".dump");
  try {
    dem::ImportOptions opt;
    opt.skip_unmatched = (size % 2) == 1;
    dem::DumpPairReader reader(atoms, contacts, map, opt);
    dem::ContactNetwork net;
    topology::WeightedGraph g;
    for (int frame = 0; frame < 1000 && reader.next(net); ++frame) {
      for (const auto& c : net.contacts) {
        if (c.j >= 0 && c.id1 >= c.id2) fuzz::finding("contact with id1 >= id2");
        if (c.i < 0 || c.i >= static_cast<std::int32_t>(net.particles.size()))
          fuzz::finding("contact index i out of range");
        if (c.j >= static_cast<std::int32_t>(net.particles.size())) fuzz::finding("contact index j out of range");
      }
      for (auto w : {dem::WeightKind::normal, dem::WeightKind::tangential, dem::WeightKind::total}) {
        dem::GraphViewOptions gv;
        gv.weight = w;
        try {
          dem::graph_view(net, gv, g);
        } catch (const std::invalid_argument& e) {
          continue;  // documented: a weight that is not finite (e.g. |F| overflowing)
        }
        if (auto defect = topology::find_defect(g)) {
          std::fprintf(stderr, "edge %zu: %s\n", defect->edge, defect->what.c_str());
          fuzz::finding("graph_view produced a graph with a defect");
        }
        if (g.edges.size() <= 300) {
          topology::FlagOptions fo;
          fo.dims = {0, 1};
          (void)topology::flag_persistence(g, fo);
        }
      }
    }
  } catch (const io::InputError& e) {
    fuzz::check_message(e.what(), {atoms, contacts});
  }
  return 0;
}
