// The optimal matching behind W_q (wasserstein_matching): the distance's own solve with
// its final flow on merged points, expanded to the points as given (copies of a merged
// point taken in a fixed order, docs/distances.md).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <queue>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "forcescape/topology/wasserstein.hpp"
#include "wasserstein_detail.hpp"

namespace forcescape::topology {

namespace {

// The dim-D points (dim < 0: all) of one side, by their index in the given order, and
// for each distinct point of prepare(pts, dim, ess) the indices it merges, ascending.
// prepare() itself makes the PreparedPoints, so they are the distance's own.
std::vector<std::vector<std::int64_t>> members_of(const std::vector<PersistencePoint>& pts,
                                                  const detail::PreparedPoints& prep, int ess) {
  std::vector<std::int64_t> idx;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto& p = pts[i];
    if ((ess == 0 && p.essential) || (ess == 1 && !p.essential) || p.birth == p.death) continue;
    idx.push_back(static_cast<std::int64_t>(i));
  }
  std::sort(idx.begin(), idx.end(), [&](std::int64_t l, std::int64_t r) {
    const auto &a = pts[l], &b = pts[r];
    if (a.birth != b.birth) return a.birth > b.birth;
    if (a.death != b.death) return a.death > b.death;
    return l < r;
  });
  std::vector<std::vector<std::int64_t>> out(prep.x.size());
  std::size_t k = 0;
  for (std::size_t d = 0; d < prep.x.size(); ++d)
    for (std::int64_t m = 0; m < prep.w[d]; ++m, ++k) {
      if (k >= idx.size() || pts[idx[k]].birth != prep.x[d] || pts[idx[k]].death != prep.y[d])
        throw std::logic_error("wasserstein_matching: merged points out of step");
      out[d].push_back(idx[k]);
    }
  if (k != idx.size()) throw std::logic_error("wasserstein_matching: merged points out of step");
  return out;
}

// Expands a plan on distinct points into pairs of individual points. Any split of an
// entry's units among the copies of its two points is optimal (copies are identical in
// value), so the split follows the locations, then the index:
//  1. copies with the same (birth_cell, death_cell) on both sides (the same generator,
//     unchanged or moved) are paired first, then copies sharing the birth cell, then the
//     death cell, wherever the plan has an entry between their two points with units left;
//  2. the remaining units leaving a distinct point of A are its remaining copies in
//     ascending index, handed out over its entries in ascending order of the B point (the
//     diagonal last); the same on B's side over ascending A points; entry k then pairs its
//     A copies with its B copies in order.
// Without cells (-1, e.g. diagram CSVs) only step 2 applies: ties by index.
using Members = std::vector<std::vector<std::int64_t>>;
// (key, distinct point, index) of an unused copy with a key
using Copy = std::tuple<std::pair<std::int64_t, std::int64_t>, std::int32_t, std::int64_t>;

// The plan's entries between two points (not the diagonal), by (a, b): find(a, b) is the
// entry's index in the plan, or -1.
struct EntryIndex {
  std::vector<std::pair<std::pair<std::int32_t, std::int32_t>, std::size_t>> entries;
  explicit EntryIndex(const std::vector<detail::PlanEntry>& plan) {
    for (std::size_t k = 0; k < plan.size(); ++k)
      if (plan[k].a >= 0 && plan[k].b >= 0) entries.push_back({{plan[k].a, plan[k].b}, k});
    std::sort(entries.begin(), entries.end());
  }
  std::ptrdiff_t find(std::int32_t a, std::int32_t b) const {
    auto it = std::lower_bound(entries.begin(), entries.end(), std::pair{std::pair{a, b}, std::size_t{0}});
    return it != entries.end() && it->first == std::pair{a, b} ? static_cast<std::ptrdiff_t>(it->second) : -1;
  }
};

// The location key of a copy in phase 0 (both cells), 1 (birth cell), 2 (death cell),
// and whether it has one.
std::pair<std::int64_t, std::int64_t> location_key(const PersistencePoint& p, int phase) {
  return phase == 0 ? std::pair{p.birth_cell, p.death_cell}
                    : phase == 1 ? std::pair{p.birth_cell, std::int64_t{0}}
                                 : std::pair{p.death_cell, std::int64_t{0}};
}
bool has_location_key(const PersistencePoint& p, int phase) {
  return phase == 0 ? (p.birth_cell >= 0 || p.death_cell >= 0) : phase == 1 ? p.birth_cell >= 0 : p.death_cell >= 0;
}

// The unused copies of one side with a key in this phase, sorted.
void collect_copies(const Members& mem, const std::vector<PersistencePoint>& pts, const std::vector<char>& used,
                    int phase, std::vector<Copy>& c) {
  c.clear();
  for (std::size_t d = 0; d < mem.size(); ++d)
    for (auto idx : mem[d])
      if (!used[idx] && has_location_key(pts[idx], phase))
        c.emplace_back(location_key(pts[idx], phase), static_cast<std::int32_t>(d), idx);
  std::sort(c.begin(), c.end());
}

// Copies of A and B with the same key paired (the first free pair of each group with an
// entry that has units left, in key order).
void pair_same_keys(const std::vector<Copy>& ca, const std::vector<Copy>& cb, const EntryIndex& index,
                    std::vector<std::int64_t>& left, std::vector<char>& used_a, std::vector<char>& used_b,
                    std::vector<MatchedPair>& out) {
  std::size_t i = 0, j = 0;
  while (i < ca.size() && j < cb.size()) {
    const auto& ki = std::get<0>(ca[i]);
    const auto& kj = std::get<0>(cb[j]);
    if (ki < kj) { ++i; continue; }
    if (kj < ki) { ++j; continue; }
    std::size_t i1 = i, j1 = j;
    while (i1 < ca.size() && std::get<0>(ca[i1]) == ki) ++i1;
    while (j1 < cb.size() && std::get<0>(cb[j1]) == ki) ++j1;
    for (std::size_t x = i; x < i1; ++x)
      for (std::size_t y = j; y < j1; ++y) {
        const auto ia = std::get<2>(ca[x]), ib = std::get<2>(cb[y]);
        if (used_a[ia] || used_b[ib]) continue;
        const auto k = index.find(std::get<1>(ca[x]), std::get<1>(cb[y]));
        if (k < 0 || left[k] == 0) continue;
        --left[k];
        used_a[ia] = used_b[ib] = 1;
        out.push_back({ia, ib, 0});
        break;
      }
    i = i1;
    j = j1;
  }
}

// 1. by location: the same (birth_cell, death_cell), then the birth cell, then the death
// cell (when any point has cells and the plan has entries between points).
void pair_by_location(const std::vector<detail::PlanEntry>& plan, const Members& ma, const Members& mb,
                      const std::vector<PersistencePoint>& pa, const std::vector<PersistencePoint>& pb,
                      std::vector<std::int64_t>& left, std::vector<char>& used_a, std::vector<char>& used_b,
                      std::vector<MatchedPair>& out) {
  const EntryIndex index(plan);
  bool any_cells = false;
  for (const auto* v : {&pa, &pb})
    for (const auto& p : *v) any_cells = any_cells || p.birth_cell >= 0 || p.death_cell >= 0;
  std::vector<Copy> ca, cb;
  for (int phase = 0; any_cells && !index.entries.empty() && phase < 3; ++phase) {
    collect_copies(ma, pa, used_a, phase, ca);
    collect_copies(mb, pb, used_b, phase, cb);
    pair_same_keys(ca, cb, index, left, used_a, used_b, out);
  }
}

// Side `first` of the plan (A: e.a, B: e.b): over its entries in ascending order of the
// point, then of the other side's point (the diagonal, -1, last), the first copy each
// entry takes among the point's remaining copies (start[k]); the units must cover them.
template <class First, class Second>
void hand_out(const std::vector<detail::PlanEntry>& plan, const std::vector<std::int64_t>& left, First first,
              Second second, const Members& members, std::vector<std::size_t>& ord, std::vector<std::int64_t>& start) {
  auto last = [](std::int32_t i) { return i < 0 ? std::numeric_limits<std::int64_t>::max() : i; };
  std::iota(ord.begin(), ord.end(), std::size_t{0});
  std::sort(ord.begin(), ord.end(), [&](std::size_t l, std::size_t r) {
    const auto fl = last(first(plan[l])), fr = last(first(plan[r]));
    if (fl != fr) return fl < fr;
    return last(second(plan[l])) < last(second(plan[r]));
  });
  std::int32_t cur = -1;
  std::int64_t used = 0;
  for (auto k : ord) {
    const auto i = first(plan[k]);
    if (i < 0) continue;
    if (i != cur) {
      if (cur >= 0 && used != static_cast<std::int64_t>(members[cur].size()))
        throw std::logic_error("wasserstein_matching: plan does not cover a point");
      cur = i;
      used = 0;
    }
    start[k] = used;
    used += left[k];
  }
  if (cur >= 0 && used != static_cast<std::int64_t>(members[cur].size()))
    throw std::logic_error("wasserstein_matching: plan does not cover a point");
}

// The copies not used by step 1, per distinct point, ascending.
Members remaining(const Members& m, const std::vector<char>& used) {
  Members r(m.size());
  for (std::size_t d = 0; d < m.size(); ++d)
    for (auto idx : m[d])
      if (!used[idx]) r[d].push_back(idx);
  return r;
}

// 2. by index: the remaining copies handed out on each side, then entry k pairs its A
// copies with its B copies in order.
void pair_by_index(const std::vector<detail::PlanEntry>& plan, const Members& ma, const Members& mb,
                   const std::vector<std::int64_t>& left, const std::vector<char>& used_a,
                   const std::vector<char>& used_b, std::vector<MatchedPair>& out) {
  const auto n = plan.size();
  std::vector<std::size_t> ord(n);
  std::vector<std::int64_t> start_a(n, 0), start_b(n, 0);
  const Members ra = remaining(ma, used_a), rb = remaining(mb, used_b);
  hand_out(plan, left, [](const detail::PlanEntry& e) { return e.a; }, [](const detail::PlanEntry& e) { return e.b; },
           ra, ord, start_a);
  hand_out(plan, left, [](const detail::PlanEntry& e) { return e.b; }, [](const detail::PlanEntry& e) { return e.a; },
           rb, ord, start_b);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& e = plan[k];
    for (std::int64_t u = 0; u < left[k]; ++u)
      out.push_back({e.a < 0 ? -1 : ra[e.a][start_a[k] + u], e.b < 0 ? -1 : rb[e.b][start_b[k] + u], 0});
  }
}

void expand(const std::vector<detail::PlanEntry>& plan, const Members& ma, const Members& mb,
            const std::vector<PersistencePoint>& pa, const std::vector<PersistencePoint>& pb,
            std::vector<MatchedPair>& out) {
  std::vector<std::int64_t> left(plan.size());
  for (std::size_t k = 0; k < plan.size(); ++k) left[k] = plan[k].amount;
  std::vector<char> used_a(pa.size(), 0), used_b(pb.size(), 0);
  pair_by_location(plan, ma, mb, pa, pb, left, used_a, used_b, out);
  pair_by_index(plan, ma, mb, left, used_a, used_b, out);
}

WassersteinMatching matching(std::span<const PersistencePoint> a, std::span<const PersistencePoint> b,
                             int dim, const WassersteinOptions& opt) {
  detail::check_options(opt);
  if (opt.rel_error != 0)
    throw std::invalid_argument(
        "wasserstein_matching: exact mode only (rel_error = 0): an approximate solve does not end "
        "with an optimal matching");
  if (std::isinf(opt.q))
    throw std::invalid_argument(
        "wasserstein_matching: q = inf (bottleneck) is not supported: give a finite q");
  std::vector<PersistencePoint> pa, pb;
  for (const auto& p : a)
    if (dim < 0 || p.dim == dim) pa.push_back(p);
  for (const auto& p : b)
    if (dim < 0 || p.dim == dim) pb.push_back(p);
  // The same power-of-two rescaling as the distance (exact), so the same solve.
  double maxabs = 0;
  for (const auto* v : {&pa, &pb})
    for (const auto& p : *v) maxabs = std::max({maxabs, std::fabs(p.birth), std::fabs(p.death)});
  int e = 0;
  if (maxabs > 0 && std::isfinite(maxabs) && (std::ilogb(maxabs) > 60 || std::ilogb(maxabs) < -60))
    e = std::ilogb(maxabs);
  auto scaled = [&](const std::vector<PersistencePoint>& v) {
    std::vector<PersistencePoint> out = v;
    if (e != 0)
      for (auto& p : out) {
        p.birth = std::ldexp(p.birth, -e);
        p.death = std::ldexp(p.death, -e);
      }
    return out;
  };
  const auto sa = scaled(pa), sb = scaled(pb);
  WassersteinMatching m;
  detail::CostBounds part[2];
  const std::vector<int> kinds = opt.essentials_separately ? std::vector<int>{0, 1} : std::vector<int>{-1};
  std::vector<detail::PlanEntry> plan;
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    const auto A = detail::prepare(sa, -1, kinds[k]);
    const auto B = detail::prepare(sb, -1, kinds[k]);
    const auto ma = members_of(sa, A, kinds[k]), mb = members_of(sb, B, kinds[k]);
    part[k] = detail::wasserstein_cost(A, B, opt.q, 0, &plan);
    expand(plan, ma, mb, sa, sb, m.pairs);
  }
  m.distance = detail::finish(part[0], part[1], opt.q, true);
  m.distance.value = std::ldexp(m.distance.value, e);
  m.distance.lower = std::ldexp(m.distance.lower, e);
  m.distance.upper = std::ldexp(m.distance.upper, e);
  // Zero-lifespan points (dropped by the solver: they cost nothing) to the diagonal.
  for (std::size_t i = 0; i < pa.size(); ++i)
    if (pa[i].birth == pa[i].death) m.pairs.push_back({static_cast<std::int64_t>(i), -1, 0});
  for (std::size_t j = 0; j < pb.size(); ++j)
    if (pb[j].birth == pb[j].death) m.pairs.push_back({-1, static_cast<std::int64_t>(j), 0});
  // Costs from the points as given (unscaled).
  const int kind = detail::power_kind(opt.q);
  for (auto& pr : m.pairs) {
    double d = 0;
    if (pr.a >= 0 && pr.b >= 0)
      d = detail::linf(pa[pr.a].birth, pa[pr.a].death, pb[pr.b].birth, pb[pr.b].death);
    else if (pr.a >= 0)
      d = 0.5 * (pa[pr.a].birth - pa[pr.a].death);
    else
      d = 0.5 * (pb[pr.b].birth - pb[pr.b].death);
    pr.cost = d > 0 ? detail::raw_power(d, opt.q, kind) : 0.0;
  }
  std::sort(m.pairs.begin(), m.pairs.end(), [](const MatchedPair& l, const MatchedPair& r) {
    const auto la = l.a < 0 ? std::numeric_limits<std::int64_t>::max() : l.a;
    const auto ra = r.a < 0 ? std::numeric_limits<std::int64_t>::max() : r.a;
    return la != ra ? la < ra : l.b < r.b;
  });
  for (const auto& pr : m.pairs) m.total_cost += pr.cost;
  return m;
}

}  // namespace

WassersteinMatching wasserstein_matching(const Diagram& a, const Diagram& b, int dim,
                                         const WassersteinOptions& opt) {
  return matching(a.points, b.points, dim, opt);
}

WassersteinMatching wasserstein_matching(std::span<const PersistencePoint> a,
                                         std::span<const PersistencePoint> b,
                                         const WassersteinOptions& opt) {
  return matching(a, b, -1, opt);
}

}  // namespace forcescape::topology
