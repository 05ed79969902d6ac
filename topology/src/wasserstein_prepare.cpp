// One side of a distance problem, prepared once: the points of a dim validated, the
// zero-lifespan ones dropped, identical ones merged into multiplicities in canonical
// order (birth desc, death desc), a kd-tree over them; and the option check.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "wasserstein_detail.hpp"

namespace forcescape::topology::detail {

PreparedPoints prepare(std::span<const PersistencePoint> pts, int dim, int ess) {
  std::vector<std::pair<double, double>> v;
  v.reserve(pts.size());
  for (const auto& p : pts) {
    if (dim >= 0 && p.dim != dim) continue;
    if (ess == 0 && p.essential) continue;
    if (ess == 1 && !p.essential) continue;
    if (!std::isfinite(p.birth) || !std::isfinite(p.death))
      throw std::invalid_argument("wasserstein: non-finite point in a diagram");
    if (p.birth < p.death)
      throw std::invalid_argument("wasserstein: point with birth < death (superlevel diagrams)");
    if (p.birth == p.death) continue;
    v.emplace_back(p.birth, p.death);
  }
  std::sort(v.begin(), v.end(), [](const auto& l, const auto& r) {
    return l.first > r.first || (l.first == r.first && l.second > r.second);
  });
  PreparedPoints out;
  for (std::size_t i = 0; i < v.size();) {
    std::size_t j = i;
    while (j < v.size() && v[j] == v[i]) ++j;
    out.x.push_back(v[i].first);
    out.y.push_back(v[i].second);
    out.w.push_back(static_cast<std::int64_t>(j - i));
    i = j;
  }
  out.total = static_cast<std::int64_t>(v.size());
  out.tree = KdTree(out.x, out.y);
  return out;
}
PreparedFrame prepare_frame(std::span<const PersistencePoint> pts, int dim, bool separately) {
  PreparedFrame f;
  if (separately) {
    f.fin = prepare(pts, dim, 0);
    f.ess = prepare(pts, dim, 1);
  } else {
    f.all = prepare(pts, dim, -1);
  }
  for (const auto& p : pts)
    if (dim < 0 || p.dim == dim) f.raw.push_back(p);
  return f;
}

void check_options(const WassersteinOptions& opt) {
  if (!(opt.q >= 1)) throw std::invalid_argument("wasserstein: q must be >= 1 (or inf)");
  if (!(opt.rel_error >= 0) || !std::isfinite(opt.rel_error))
    throw std::invalid_argument("wasserstein: rel_error must be finite and >= 0");
}
}  // namespace forcescape::topology::detail
