// Fuzzes io::read_diagram_csv and what is computed from a diagram read from a file:
// total persistence, counts, and on small diagrams W2 and the bottleneck distance of the
// diagram to itself (must be exactly 0) and to the empty diagram (finite, >= 0).
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/topology/measures.hpp"
#include "forcescape/topology/wasserstein.hpp"
#include "fuzz_util.hpp"

using namespace forcescape;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_temp("diagram", {reinterpret_cast<const char*>(data), size}, ".csv");
  topology::Diagram d;
  try {
    d = io::read_diagram_csv(path);
  } catch (const io::InputError& e) {
    fuzz::check_message(e.what(), {path});
    return 0;
  }
  int max_dim = -1;
  for (const auto& p : d.points) {
    if (!std::isfinite(p.birth) || !std::isfinite(p.death)) fuzz::finding("non-finite point accepted");
    if (p.birth < p.death) fuzz::finding("point with birth < death accepted");
    if (p.dim < 0) fuzz::finding("negative dim accepted");
    if (p.dim > max_dim) max_dim = p.dim;
  }
  const topology::Diagram empty;
  for (int dim = 0; dim <= std::min(max_dim, 3); ++dim) {
    const double tp = topology::total_persistence(d, dim);
    if (std::isnan(tp) || tp < 0) fuzz::finding("total persistence NaN or negative");
    if (d.count(dim) > 300) continue;
    const double inf = std::numeric_limits<double>::infinity();
    for (double q : {2.0, inf}) {
      topology::WassersteinOptions o;
      o.q = q;
      const double self = topology::wasserstein(d, d, dim, o).value;
      if (self != 0) fuzz::finding("W_q(D, D) != 0");
      const double to_empty = topology::wasserstein(d, empty, dim, o).value;
      if (std::isnan(to_empty) || to_empty < 0) fuzz::finding("W_q(D, empty) NaN or negative");
    }
  }
  return 0;
}
