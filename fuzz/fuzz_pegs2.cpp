// Fuzzes dem::read_pegs2 (PeGS2 particle_positions.txt + Adjacency_list.txt). The input
// holds the two files separated by a line "%%". Networks it returns must be consistent.
#include <cstdint>
#include <string>

#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/pegs2_import.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "fuzz_util.hpp"

using namespace forcescape;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto parts = fuzz::split_parts({reinterpret_cast<const char*>(data), size}, 2);
  const std::string pos = fuzz::write_temp("positions", parts[0], ".txt");
  const std::string adj = fuzz::write_temp("adjacency", parts[1], ".txt");
  try {
    auto nets = dem::read_pegs2(pos, adj);
    topology::WeightedGraph g;
    for (const auto& net : nets) {
      for (const auto& c : net.contacts) {
        if (c.i < 0 || c.i >= static_cast<std::int32_t>(net.particles.size()))
          fuzz::finding("contact index i out of range");
        if (c.j >= static_cast<std::int32_t>(net.particles.size())) fuzz::finding("contact index j out of range");
        if (c.j < 0 && !c.wall) fuzz::finding("contact without second particle not marked wall");
      }
      try {
        dem::graph_view(net, {}, g);
      } catch (const std::invalid_argument&) {
        continue;
      }
      if (auto defect = topology::find_defect(g)) {
        std::fprintf(stderr, "edge %zu: %s\n", defect->edge, defect->what.c_str());
        fuzz::finding("graph_view of a PeGS2 network has a defect");
      }
      if (g.edges.size() <= 300) (void)topology::flag_persistence(g, {});
    }
  } catch (const io::InputError& e) {
    fuzz::check_message(e.what(), {pos, adj});
  }
  return 0;
}
