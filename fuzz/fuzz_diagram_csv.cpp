// Fuzzes io::read_diagram_csv and what is computed from diagrams read from files (what
// `forcescape distance A.csv B.csv` does): total persistence, counts, and on small
// diagrams W2 and the bottleneck distance of A to itself (exactly 0), to the empty
// diagram and to B (>= 0, never NaN, symmetric). The input is A, optionally followed by
// a line "%%" and B.
#include <cmath>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>

#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/topology/measures.hpp"
#include "forcescape/topology/wasserstein.hpp"
#include "fuzz_util.hpp"

using namespace forcescape;

namespace {

bool read(const std::string& path, topology::Diagram& d) {
  try {
    d = io::read_diagram_csv(path);
  } catch (const io::InputError& e) {
    fuzz::check_message(e.what(), {path});
    return false;
  }
  for (const auto& p : d.points) {
    if (!std::isfinite(p.birth) || !std::isfinite(p.death)) fuzz::finding("non-finite point accepted");
    if (p.birth < p.death) fuzz::finding("point with birth < death accepted");
    if (p.dim < 0) fuzz::finding("negative dim accepted");
  }
  return true;
}

int max_dim(const topology::Diagram& d) {
  int m = -1;
  for (const auto& p : d.points) m = std::max(m, p.dim);
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto parts = fuzz::split_parts({reinterpret_cast<const char*>(data), size}, 2);
  const std::string pa = fuzz::write_temp("diagram-a", parts[0], ".csv");
  topology::Diagram a, b;
  if (!read(pa, a)) return 0;
  bool have_b = false;
  if (!parts[1].empty()) {
    const std::string pb = fuzz::write_temp("diagram-b", parts[1], ".csv");
    have_b = read(pb, b);
  }
  const topology::Diagram empty;
  const double inf = std::numeric_limits<double>::infinity();
  const int top = std::min(std::max(max_dim(a), max_dim(b)), 3);
  for (int dim = 0; dim <= top; ++dim) {
    const double tp = topology::total_persistence(a, dim);
    if (std::isnan(tp) || tp < 0) fuzz::finding("total persistence NaN or negative");
    if (a.count(dim) > 300 || b.count(dim) > 300) continue;
    for (double q : {2.0, 1.0, inf}) {
      topology::WassersteinOptions o;
      o.q = q;
      if (topology::wasserstein(a, a, dim, o).value != 0) fuzz::finding("W_q(A, A) != 0");
      const double to_empty = topology::wasserstein(a, empty, dim, o).value;
      if (std::isnan(to_empty) || to_empty < 0) fuzz::finding("W_q(A, empty) NaN or negative");
      if (!have_b) continue;
      const double ab = topology::wasserstein(a, b, dim, o).value;
      const double ba = topology::wasserstein(b, a, dim, o).value;
      if (std::isnan(ab) || ab < 0) fuzz::finding("W_q(A, B) NaN or negative");
      if (std::isfinite(ab) && std::fabs(ab - ba) > 1e-9 * std::max(1.0, std::fabs(ab)))
        fuzz::finding("W_q(A, B) != W_q(B, A)");
    }
  }
  return 0;
}
