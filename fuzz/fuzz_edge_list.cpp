// Fuzzes io::read_edge_list_csv (docs/architecture.md, edge-list CSV) and, on small graphs, the
// flag-complex engine. The reader must reject what the contract calls errors: a graph it
// returns must have no defect (find_defect) and persistence must accept it.
#include <cstdint>
#include <string>

#include "forcescape/io/edge_list_csv.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "fuzz_util.hpp"

using namespace forcescape;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_temp("edges", {reinterpret_cast<const char*>(data), size}, ".csv");
  topology::WeightedGraph g;
  try {
    g = io::read_edge_list_csv(path);
  } catch (const io::InputError& e) {
    fuzz::check_message(e.what(), {path});
    return 0;
  }
  if (auto defect = topology::find_defect(g)) {
    std::fprintf(stderr, "edge %zu: %s\n", defect->edge, defect->what.c_str());
    fuzz::finding("read_edge_list_csv accepted a graph with a defect");
  }
  if (g.edges.size() <= 400) {
    topology::FlagOptions opt;
    opt.dims = {0, 1, 2};
    topology::Diagram d = topology::flag_persistence(g, opt);
    for (const auto& p : d.points)
      if (!(p.birth >= p.death)) fuzz::finding("flag point with birth < death");
  }
  return 0;
}
