// Certified brackets of W_q^q without a solve (the approximate heat map, issue 13.4).
//
// Along a row of a matrix (A = frame i fixed, B = frame j - 1, C = frame j), the pair
// (A, C) is bracketed from what the row already has:
//   upper: the cost of an actual matching, the previous pair's plan A -> B composed with
//          the consecutive plan B -> C (a unit a -> b -> c becomes a -> c, or both ends to
//          the diagonal where that is cheaper; a unit through the diagonal stays there);
//   lower: the objective of a dual feasible for ALL pairs, from A's potentials u of the
//          previous pair: v = the c-transform of u (v_c = min(c_c, min_a C_ac - u_a)),
//          then u' = the c-transform of v. Each c-transform is a branch and bound over a
//          kd-tree with the maximum potential per node, exact (no tolerance: certified
//          to the rounding of the costs and potentials, as the solver's certificate).
// When upper <= (1 + e)^q lower the pair needs no solve (distance_series.cpp).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "forcescape/common/cancel.hpp"
#include "wasserstein_detail.hpp"

namespace forcescape::topology::detail {

namespace {
double diag_cost(const PreparedPoints& p, std::int32_t i, const Power& pw) {
  return pw(0.5 * (p.x[static_cast<std::size_t>(i)] - p.y[static_cast<std::size_t>(i)]));
}
}  // namespace

double compose_plans(const PreparedPoints& a, const PreparedPoints& b, const PreparedPoints& c,
                     std::span<const PlanEntry> ab, std::span<const PlanEntry> bc, const Power& pw,
                     std::vector<PlanEntry>& out) {
  out.clear();
  const std::size_t nb = b.x.size();
  // Units arriving at each b (from a or the diagonal) and leaving it (to c or the
  // diagonal), in plan order: CSR by b.
  std::vector<std::int32_t> in_off(nb + 1, 0), out_off(nb + 1, 0);
  for (const auto& e : ab)
    if (e.b >= 0) {
      if (static_cast<std::size_t>(e.b) >= nb) return kInf;
      ++in_off[static_cast<std::size_t>(e.b) + 1];
    }
  for (const auto& e : bc)
    if (e.a >= 0) {
      if (static_cast<std::size_t>(e.a) >= nb) return kInf;
      ++out_off[static_cast<std::size_t>(e.a) + 1];
    }
  for (std::size_t k = 0; k < nb; ++k) {
    in_off[k + 1] += in_off[k];
    out_off[k + 1] += out_off[k];
  }
  std::vector<std::pair<std::int32_t, std::int64_t>> in(static_cast<std::size_t>(in_off[nb])),
      outs(static_cast<std::size_t>(out_off[nb]));
  {
    std::vector<std::int32_t> fi(in_off.begin(), in_off.end() - 1), fo(out_off.begin(), out_off.end() - 1);
    for (const auto& e : ab)
      if (e.b >= 0) in[static_cast<std::size_t>(fi[static_cast<std::size_t>(e.b)]++)] = {e.a, e.amount};
    for (const auto& e : bc)
      if (e.a >= 0) outs[static_cast<std::size_t>(fo[static_cast<std::size_t>(e.a)]++)] = {e.b, e.amount};
  }
  for (const auto& e : ab)
    if (e.b < 0 && e.a >= 0 && e.amount > 0) out.push_back({e.a, -1, e.amount});
  for (const auto& e : bc)
    if (e.a < 0 && e.b >= 0 && e.amount > 0) out.push_back({-1, e.b, e.amount});
  for (std::size_t k = 0; k < nb; ++k) {
    if (k % 256 == 0) common::poll_cancel();
    auto i = static_cast<std::size_t>(in_off[k]), o = static_cast<std::size_t>(out_off[k]);
    const auto ie = static_cast<std::size_t>(in_off[k + 1]), oe = static_cast<std::size_t>(out_off[k + 1]);
    std::int64_t left_in = i < ie ? in[i].second : 0, left_out = o < oe ? outs[o].second : 0;
    while (i < ie && o < oe) {
      const std::int64_t m = std::min(left_in, left_out);
      const std::int32_t s = in[i].first, t = outs[o].first;
      if (m > 0 && (s >= 0 || t >= 0)) out.push_back({s, t, m});
      left_in -= m;
      left_out -= m;
      if (left_in == 0 && ++i < ie) left_in = in[i].second;
      if (left_out == 0 && ++o < oe) left_out = outs[o].second;
    }
    if (i < ie || o < oe) return kInf;  // not two complete plans through b
  }
  // A unit a -> c costs min(C_ac, c_a + c_c): split where the diagonal is cheaper.
  const std::size_t n0 = out.size();
  for (std::size_t k = 0; k < n0; ++k) {
    const PlanEntry e = out[k];  // (a copy: push_back below may move out's storage)
    if (e.a < 0 || e.b < 0) continue;
    const auto ia = static_cast<std::size_t>(e.a), ic = static_cast<std::size_t>(e.b);
    if (ia >= a.x.size() || ic >= c.x.size()) return kInf;
    if (!(pw(linf(a.x[ia], a.y[ia], c.x[ic], c.y[ic])) < diag_cost(a, e.a, pw) + diag_cost(c, e.b, pw))) {
      out[k].b = -1;
      out.push_back({-1, e.b, e.amount});
    }
  }
  std::sort(out.begin(), out.end(), [](const PlanEntry& l, const PlanEntry& r) {
    return l.a < r.a || (l.a == r.a && l.b < r.b);
  });
  std::size_t w = 0;
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (w > 0 && out[w - 1].a == out[k].a && out[w - 1].b == out[k].b) {
      out[w - 1].amount += out[k].amount;
    } else {
      out[w++] = out[k];
    }
  }
  out.resize(w);
  return plan_cost(a, c, out, pw);
}

double plan_cost(const PreparedPoints& a, const PreparedPoints& c, std::span<const PlanEntry> plan,
                 const Power& pw) {
  double sum = 0;
  for (const auto& e : plan) {
    double cost;
    if (e.a >= 0 && e.b >= 0) {
      const auto ia = static_cast<std::size_t>(e.a), ic = static_cast<std::size_t>(e.b);
      cost = pw(linf(a.x[ia], a.y[ia], c.x[ic], c.y[ic]));
    } else if (e.a >= 0) {
      cost = diag_cost(a, e.a, pw);
    } else if (e.b >= 0) {
      cost = diag_cost(c, e.b, pw);
    } else {
      continue;
    }
    sum += static_cast<double>(e.amount) * cost;
  }
  return sum;
}

void c_transform(const PreparedPoints& src, std::span<const double> pot, const PreparedPoints& dst,
                 const Power& pw, std::vector<double>& out) {
  const std::size_t nd = dst.x.size();
  out.resize(nd);
  for (std::size_t k = 0; k < nd; ++k) out[k] = diag_cost(dst, static_cast<std::int32_t>(k), pw);
  if (src.tree.empty()) return;
  const auto& nodes = src.tree.nodes();
  const auto& perm = src.tree.perm();
  std::vector<double> maxp(nodes.size(), -kInf);
  for (std::size_t k = nodes.size(); k-- > 0;) {  // children come after their parent
    const auto& n = nodes[k];
    if (n.left < 0) {
      for (auto i = n.begin; i < n.end; ++i) maxp[k] = std::max(maxp[k], pot[static_cast<std::size_t>(perm[static_cast<std::size_t>(i)])]);
    } else {
      maxp[k] = std::max(maxp[static_cast<std::size_t>(n.left)], maxp[static_cast<std::size_t>(n.right)]);
    }
  }
  std::vector<std::pair<std::int32_t, double>> stack;
  for (std::size_t k = 0; k < nd; ++k) {
    if (k % 256 == 0) common::poll_cancel();
    const double qx = dst.x[k], qy = dst.y[k];
    double best = out[k];
    stack.assign(1, {0, pw(KdTree::box_dist(nodes[0], qx, qy)) - maxp[0]});
    while (!stack.empty()) {
      const auto [ni, bound] = stack.back();
      stack.pop_back();
      if (!(bound < best)) continue;
      const auto& n = nodes[static_cast<std::size_t>(ni)];
      if (n.left < 0) {
        for (auto i = n.begin; i < n.end; ++i) {
          const auto p = static_cast<std::size_t>(perm[static_cast<std::size_t>(i)]);
          best = std::min(best, pw(linf(src.x[p], src.y[p], qx, qy)) - pot[p]);
        }
        continue;
      }
      const auto l = static_cast<std::size_t>(n.left), r = static_cast<std::size_t>(n.right);
      const double bl = pw(KdTree::box_dist(nodes[l], qx, qy)) - maxp[l];
      const double br = pw(KdTree::box_dist(nodes[r], qx, qy)) - maxp[r];
      if (bl <= br) {  // the more promising child first (popped first)
        stack.push_back({n.right, br});
        stack.push_back({n.left, bl});
      } else {
        stack.push_back({n.left, bl});
        stack.push_back({n.right, br});
      }
    }
    out[k] = best;
  }
}

double dual_bound(const PreparedPoints& a, const PreparedPoints& c, std::vector<double>& u,
                  const Power& pw) {
  if (u.size() != a.x.size()) u.assign(a.x.size(), 0.0);
  for (std::size_t k = 0; k < u.size(); ++k) {
    const double ca = diag_cost(a, static_cast<std::int32_t>(k), pw);
    if (!(u[k] <= ca)) u[k] = ca;  // also replaces NaN
  }
  std::vector<double> v;
  c_transform(a, u, c, pw, v);  // v_c = min(c_c, min_a C_ac - u_a): feasible with u
  c_transform(c, v, a, pw, u);  // u'_a = min(c_a, min_c C_ac - v_c) >= u_a: feasible with v
  double lb = 0;
  for (std::size_t k = 0; k < u.size(); ++k) lb += static_cast<double>(a.w[k]) * u[k];
  for (std::size_t k = 0; k < v.size(); ++k) lb += static_cast<double>(c.w[k]) * v[k];
  return lb;
}

}  // namespace forcescape::topology::detail
