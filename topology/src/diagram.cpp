#include "forcescape/topology/diagram.hpp"

#include <algorithm>

namespace forcescape::topology {

namespace {
inline bool less_inline(const PersistencePoint& a, const PersistencePoint& b) {
  if (a.dim != b.dim) return a.dim < b.dim;
  if (a.birth != b.birth) return a.birth > b.birth;
  if (a.death != b.death) return a.death > b.death;
  if (a.essential != b.essential) return a.essential < b.essential;
  if (a.birth_cell != b.birth_cell) return a.birth_cell < b.birth_cell;
  return a.death_cell < b.death_cell;
}
}  // namespace

bool canonical_less(const PersistencePoint& a, const PersistencePoint& b) { return less_inline(a, b); }

// A lambda, not a function pointer, so the comparison inlines into the sort (2-3x on
// the half-million-point diagrams of noisy megapixel frames).
void Diagram::canonicalize() {
  std::sort(points.begin(), points.end(),
            [](const PersistencePoint& a, const PersistencePoint& b) { return less_inline(a, b); });
}

std::size_t Diagram::count(int dim) const {
  return static_cast<std::size_t>(std::count_if(
      points.begin(), points.end(), [dim](const PersistencePoint& p) { return p.dim == dim; }));
}

std::vector<PersistencePoint> Diagram::of_dim(int dim) const {
  std::vector<PersistencePoint> out;
  for (const auto& p : points)
    if (p.dim == dim) out.push_back(p);
  std::sort(out.begin(), out.end(), canonical_less);
  return out;
}

}  // namespace forcescape::topology
