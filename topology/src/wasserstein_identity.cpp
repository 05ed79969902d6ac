// The generator-identity matching: points with the same (birth_cell, death_cell) matched
// (or both sent to the diagonal when that is cheaper), the rest to the diagonal. A
// certified upper bound on W_q in linear time after a sort (consecutive frames share most
// generators).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "forcescape/topology/wasserstein.hpp"
#include "wasserstein_detail.hpp"

namespace forcescape::topology {
namespace detail {

double identity_matching_value(std::span<const PersistencePoint> a,
                               std::span<const PersistencePoint> b, int dim, double q) {
  const bool inf = std::isinf(q);
  const int kind = inf ? 1 : power_kind(q);
  using Key = std::pair<std::int64_t, std::int64_t>;
  std::vector<std::pair<Key, std::pair<double, double>>> ka, kb;
  std::vector<double> terms;  // the matching's distances (the sum of q-th powers is scaled)
  auto diag = [&](const PersistencePoint& p) { terms.push_back(0.5 * (p.birth - p.death)); };
  auto split = [&](std::span<const PersistencePoint> pts, auto& keyed) {
    for (const auto& p : pts) {
      if (p.dim != dim || p.birth == p.death) continue;
      if (p.birth_cell >= 0 && p.death_cell >= 0)
        keyed.push_back({{p.birth_cell, p.death_cell}, {p.birth, p.death}});
      else
        diag(p);
    }
    std::sort(keyed.begin(), keyed.end());
  };
  split(a, ka);
  split(b, kb);
  std::size_t i = 0, j = 0;
  while (i < ka.size() || j < kb.size()) {
    if (j == kb.size() || (i < ka.size() && ka[i].first < kb[j].first)) {
      diag({ka[i].second.first, ka[i].second.second});
      ++i;
    } else if (i == ka.size() || kb[j].first < ka[i].first) {
      diag({kb[j].second.first, kb[j].second.second});
      ++j;
    } else {
      const auto& p = ka[i].second;
      const auto& o = kb[j].second;
      const double d = linf(p.first, p.second, o.first, o.second);
      const double cp = 0.5 * (p.first - p.second), co = 0.5 * (o.first - o.second);
      // d^q <= cp^q + co^q, compared in units of the largest of the three
      const double m = std::max({d, cp, co});
      const bool match = inf ? d <= std::max(cp, co)
                             : m == 0 || raw_power(d / m, q, kind) <=
                                             raw_power(cp / m, q, kind) + raw_power(co / m, q, kind);
      if (match) {
        terms.push_back(d);
      } else {
        diag({p.first, p.second});
        diag({o.first, o.second});
      }
      ++i;
      ++j;
    }
  }
  return scaled_norm(terms, q);
}

}  // namespace detail

double identity_matching_distance(const Diagram& a, const Diagram& b, int dim, double q) {
  return detail::identity_matching_value(a.points, b.points, dim, q);
}

}  // namespace forcescape::topology
