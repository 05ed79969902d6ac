// The public entry points of the diagram distances: wasserstein(), bottleneck(),
// last_wasserstein_stats(), and the distance of two prepared frames (series, matrices),
// with the essentials split and the results put together from the scaled cost sums.
// The solvers: wasserstein_transport.cpp (W_q), bottleneck.cpp (q = inf); see
// docs/distances.md.
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "forcescape/topology/wasserstein.hpp"
#include "wasserstein_detail.hpp"

namespace forcescape::topology {
namespace detail {

DistanceResult finish(const CostBounds& fin, const CostBounds& ess, double q, bool exact) {
  DistanceResult r;
  if (std::isinf(q)) {
    r.value = std::max(fin.value, ess.value);
    r.lower = std::max(fin.lower, ess.lower);
    r.upper = std::max(fin.upper, ess.upper);
  } else {
    // sum = fin.scale^q fin.x + ess.scale^q ess.x, in units of the larger scale m:
    // W = m (fin.x (fin.scale/m)^q + ess.x (ess.scale/m)^q)^(1/q).
    const double m = std::max(fin.scale, ess.scale);
    auto root = [&](double f, double e) {
      if (!(m > 0)) return 0.0;
      double s = 0;
      for (auto [x, sc] : {std::pair{f, fin.scale}, std::pair{e, ess.scale}})
        if (x > 0 && sc > 0) s += sc == m ? x : x * std::pow(sc / m, q);
      return m * root_q(s, q);
    };
    r.value = root(fin.value, ess.value);
    r.lower = root(fin.lower, ess.lower);
    r.upper = root(fin.upper, ess.upper);
  }
  if (exact) r.lower = r.upper = r.value;
  r.lower = std::min(r.lower, r.value);
  return r;
}

DistanceResult distance(const PreparedFrame& a, const PreparedFrame& b,
                        const WassersteinOptions& opt, WarmStart* warm) {
  check_options(opt);
  const bool exact = opt.rel_error == 0;
  if (!opt.essentials_separately)
    return finish(wasserstein_cost(a.all, b.all, opt.q, opt.rel_error, nullptr, warm), {}, opt.q, exact);
  const auto fin = wasserstein_cost(a.fin, b.fin, opt.q, opt.rel_error);
  const auto st = stats_now();
  const auto ess = wasserstein_cost(a.ess, b.ess, opt.q, opt.rel_error);
  add_stats(st.rounds, st.searches, st.edges);
  return finish(fin, ess, opt.q, exact);
}

}  // namespace detail

namespace {
DistanceResult compute(std::span<const PersistencePoint> a, std::span<const PersistencePoint> b,
                       int dim, const WassersteinOptions& opt) {
  detail::check_options(opt);
  // W_q is homogeneous of degree 1. Far from 1 the q-th powers of the costs over- or
  // underflow (1e200 squared is inf, 1e-200 squared is 0), so rescale by a power of two
  // (exact) to magnitude ~1, solve, and scale the result back.
  double maxabs = 0;
  for (auto pts : {a, b})
    for (const auto& p : pts)
      if (dim < 0 || p.dim == dim) maxabs = std::max({maxabs, std::fabs(p.birth), std::fabs(p.death)});
  if (maxabs > 0 && std::isfinite(maxabs)) {
    const int e = std::ilogb(maxabs);
    if (e > 60 || e < -60) {
      auto scaled = [&](std::span<const PersistencePoint> pts) {
        std::vector<PersistencePoint> out(pts.begin(), pts.end());
        for (auto& p : out) {
          p.birth = std::ldexp(p.birth, -e);
          p.death = std::ldexp(p.death, -e);
        }
        return out;
      };
      const auto sa = scaled(a), sb = scaled(b);
      DistanceResult r = compute(sa, sb, dim, opt);
      r.value = std::ldexp(r.value, e);
      r.lower = std::ldexp(r.lower, e);
      r.upper = std::ldexp(r.upper, e);
      return r;
    }
  }
  const auto pa = detail::prepare_frame(a, dim, opt.essentials_separately);
  const auto pb = detail::prepare_frame(b, dim, opt.essentials_separately);
  return detail::distance(pa, pb, opt);
}
}  // namespace

DistanceResult wasserstein(const Diagram& a, const Diagram& b, int dim,
                           const WassersteinOptions& opt) {
  return compute(a.points, b.points, dim, opt);
}

DistanceResult wasserstein(std::span<const PersistencePoint> a,
                           std::span<const PersistencePoint> b, const WassersteinOptions& opt) {
  return compute(a, b, -1, opt);
}

DistanceResult bottleneck(const Diagram& a, const Diagram& b, int dim, double rel_error) {
  WassersteinOptions opt;
  opt.q = std::numeric_limits<double>::infinity();
  opt.rel_error = rel_error;
  return wasserstein(a, b, dim, opt);
}

WassersteinStats last_wasserstein_stats() { return detail::stats_now(); }

}  // namespace forcescape::topology
