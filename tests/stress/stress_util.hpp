// Helpers shared by the stress tests: seeded inputs and exact comparisons.
#pragma once
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/topology/diagram.hpp"

namespace stress {

using forcescape::topology::Diagram;
using forcescape::topology::PersistencePoint;

// The diagram as the CLI writes it: byte comparisons of outputs.
inline std::string csv(const Diagram& d) {
  std::ostringstream s;
  forcescape::io::write_diagram_csv(s, d);
  return s.str();
}

// Distance in units in the last place between two finite doubles of the same sign.
inline double ulps(double a, double b) {
  if (a == b) return 0;
  const double u = std::nextafter(std::fabs(b), std::numeric_limits<double>::infinity()) - std::fabs(b);
  return std::fabs(a - b) / u;
}

inline bool all_finite_superlevel(const Diagram& d) {
  for (const auto& p : d.points)
    if (!std::isfinite(p.birth) || !std::isfinite(p.death) || p.birth < p.death) return false;
  return true;
}

}  // namespace stress
