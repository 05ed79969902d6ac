// Exact bottleneck distance (W_inf) between persistence diagrams.
//
// For a threshold r, a point with lifespan/2 > r must be matched to a point of the
// other diagram within L-inf distance r; every other point may go to the diagonal.
// Feasibility of r therefore asks for a matching of the threshold graph covering both
// "must" sets; by the Mendelsohn-Dulmage theorem that exists iff one matching covers the
// must set of A and another covers the must set of B. Each is a max-flow on distinct
// points with multiplicities (Dinic). The distance is the smallest feasible r; it is one
// of the computed candidate values (a lifespan/2 or a pair distance). Start from a lower
// bound (max over points of min(half-lifespan, nearest-neighbour distance)), bisect in
// value until the bracket is within 0.1%, then binary-search the sorted candidate values
// inside it: exact, with about 10 + log2(#candidates) max-flows on sparse graphs.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "wasserstein_detail.hpp"

namespace forcescape::topology::detail {
namespace {

constexpr std::int64_t kBig = std::numeric_limits<std::int64_t>::max() / 4;

class Dinic {
 public:
  explicit Dinic(std::size_t n) : head_(n, -1), level_(n), it_(n) {}
  void edge(std::int32_t u, std::int32_t v, std::int64_t cap) {
    to_.push_back(v), cap_.push_back(cap), next_.push_back(head_[u]), head_[u] = static_cast<std::int32_t>(to_.size() - 1);
    to_.push_back(u), cap_.push_back(0), next_.push_back(head_[v]), head_[v] = static_cast<std::int32_t>(to_.size() - 1);
  }
  // Greedy start for the layered graph s -> left -> right -> t built by covers(): each
  // right node's first arc is its arc to t (arcs are prepended).
  std::int64_t greedy(std::int32_t s) {
    std::int64_t total = 0;
    for (auto e = head_[s]; e >= 0; e = next_[e]) {
      if (e & 1) continue;
      for (auto e2 = head_[to_[e]]; e2 >= 0 && cap_[e] > 0; e2 = next_[e2]) {
        if (e2 & 1) continue;
        const auto e3 = head_[to_[e2]];
        const std::int64_t f = std::min(cap_[e], cap_[e3]);
        if (f <= 0) continue;
        for (auto x : {e, e2, e3}) cap_[x] -= f, cap_[x ^ 1] += f;
        total += f;
      }
    }
    return total;
  }
  std::int64_t run(std::int32_t s, std::int32_t t) {
    std::int64_t total = greedy(s);
    while (bfs(s, t)) {
      for (std::size_t i = 0; i < head_.size(); ++i) it_[i] = head_[i];
      while (std::int64_t f = dfs(s, t, kBig)) total += f;
    }
    return total;
  }

 private:
  bool bfs(std::int32_t s, std::int32_t t) {
    std::fill(level_.begin(), level_.end(), -1);
    std::vector<std::int32_t> q{s};
    level_[s] = 0;
    for (std::size_t k = 0; k < q.size(); ++k) {
      // nodes at t's level or beyond cannot be on a shortest augmenting path
      if (level_[t] >= 0 && level_[q[k]] >= level_[t]) break;
      for (auto e = head_[q[k]]; e >= 0; e = next_[e])
        if (cap_[e] > 0 && level_[to_[e]] < 0) {
          level_[to_[e]] = level_[q[k]] + 1;
          q.push_back(to_[e]);
        }
    }
    return level_[t] >= 0;
  }
  // Iterative-depth is at most 4 here (s -> a -> b -> t), so recursion is fine.
  std::int64_t dfs(std::int32_t u, std::int32_t t, std::int64_t f) {
    if (u == t) return f;
    for (auto& e = it_[u]; e >= 0; e = next_[e]) {
      const auto v = to_[e];
      if (cap_[e] <= 0 || level_[v] != level_[u] + 1) continue;
      if (std::int64_t g = dfs(v, t, std::min(f, cap_[e]))) {
        cap_[e] -= g;
        cap_[e ^ 1] += g;
        return g;
      }
    }
    return 0;
  }
  std::vector<std::int32_t> head_, level_, it_, to_, next_;
  std::vector<std::int64_t> cap_;
};

inline double linf(double ax, double ay, double bx, double by) {
  double dx = std::fabs(ax - bx), dy = std::fabs(ay - by);
  return dx > dy ? dx : dy;
}

// Do all must-points of `m` (half-lifespan > r) fit into points of `o` within r?
bool covers(const PreparedPoints& m, const PreparedPoints& o, double r) {
  std::int64_t need = 0;
  std::vector<std::int32_t> must;
  for (std::size_t i = 0; i < m.x.size(); ++i)
    if (0.5 * (m.x[i] - m.y[i]) > r) {
      must.push_back(static_cast<std::int32_t>(i));
      need += m.w[i];
    }
  if (need == 0) return true;
  if (need > o.total) return false;
  const auto nm = static_cast<std::int32_t>(must.size());
  const auto no = static_cast<std::int32_t>(o.x.size());
  const std::int32_t s = nm + no, t = s + 1;
  Dinic g(static_cast<std::size_t>(t) + 1);
  std::vector<char> used(o.x.size(), 0);
  std::vector<std::int32_t> stack;
  const auto& nodes = o.tree.nodes();
  for (std::int32_t k = 0; k < nm; ++k) {
    const auto i = must[k];
    const double qx = m.x[i], qy = m.y[i];
    g.edge(s, k, m.w[i]);
    if (nodes.empty()) continue;
    stack.assign(1, 0);
    while (!stack.empty()) {
      const auto& nd = nodes[stack.back()];
      stack.pop_back();
      if (KdTree::box_dist(nd, qx, qy) > r) continue;
      if (nd.left >= 0) {
        stack.push_back(nd.left);
        stack.push_back(nd.right);
        continue;
      }
      for (auto p = nd.begin; p < nd.end; ++p) {
        const auto j = o.tree.perm()[p];
        if (linf(qx, qy, o.x[j], o.y[j]) <= r) {
          g.edge(k, nm + j, kBig);
          used[j] = 1;
        }
      }
    }
  }
  for (std::int32_t j = 0; j < no; ++j)
    if (used[j]) g.edge(nm + j, t, o.w[j]);
  return g.run(s, t) == need;
}

bool feasible(const PreparedPoints& a, const PreparedPoints& b, double r) {
  return covers(a, b, r) && covers(b, a, r);
}

// Largest over all points of min(half-lifespan, distance to the nearest point of the
// other diagram): every point pays at least that much, so the distance is >= it.
double lower_bound(const PreparedPoints& a, const PreparedPoints& b) {
  double lo = 0;
  std::vector<std::int32_t> nb;
  for (const auto* p : {&a, &b}) {
    const auto* o = p == &a ? &b : &a;
    for (std::size_t i = 0; i < p->x.size(); ++i) {
      double m = 0.5 * (p->x[i] - p->y[i]);
      if (m <= lo) continue;
      nb.clear();
      o->tree.knn(p->x[i], p->y[i], 1, o->x, o->y, nb);
      if (!nb.empty()) m = std::min(m, linf(p->x[i], p->y[i], o->x[nb[0]], o->y[nb[0]]));
      lo = std::max(lo, m);
    }
  }
  return lo;
}

// All candidate values (half-lifespans and pair distances) in (lo, hi], sorted, unique.
std::vector<double> candidates(const PreparedPoints& a, const PreparedPoints& b, double lo,
                               double hi) {
  std::vector<double> c;
  for (const auto* p : {&a, &b})
    for (std::size_t i = 0; i < p->x.size(); ++i) {
      const double h = 0.5 * (p->x[i] - p->y[i]);
      if (h > lo && h <= hi) c.push_back(h);
    }
  const auto& nodes = b.tree.nodes();
  std::vector<std::int32_t> stack;
  for (std::size_t i = 0; i < a.x.size() && !nodes.empty(); ++i) {
    stack.assign(1, 0);
    while (!stack.empty()) {
      const auto& nd = nodes[stack.back()];
      stack.pop_back();
      if (KdTree::box_dist(nd, a.x[i], a.y[i]) > hi) continue;
      if (nd.left >= 0) {
        stack.push_back(nd.left);
        stack.push_back(nd.right);
        continue;
      }
      for (auto k = nd.begin; k < nd.end; ++k) {
        const auto j = b.tree.perm()[k];
        const double d = linf(a.x[i], a.y[i], b.x[j], b.y[j]);
        if (d > lo && d <= hi) c.push_back(d);
      }
    }
  }
  std::sort(c.begin(), c.end());
  c.erase(std::unique(c.begin(), c.end()), c.end());
  return c;
}

}  // namespace

CostBounds bottleneck_cost(const PreparedPoints& a, const PreparedPoints& b, double rel_error) {
  reset_stats(a.x.size(), b.x.size());
  double hi = 0;  // everything to the diagonal is always feasible
  for (const auto* p : {&a, &b})
    for (std::size_t i = 0; i < p->x.size(); ++i) hi = std::max(hi, 0.5 * (p->x[i] - p->y[i]));
  if (hi == 0) return {0, 0, 0};
  // The bound is itself a candidate value: if feasible, it is the answer.
  double lo = lower_bound(a, b);
  std::size_t tests = 1;
  if (feasible(a, b, lo)) {
    add_stats(tests, 0, 0);
    return {lo, lo, lo};
  }
  // Grow from the lower bound (feasibility tests at large r are dense graphs; the answer is
  // usually within a small factor of the bound).
  for (double r = 2 * lo; lo > 0 && r < hi; r *= 2) {
    ++tests;
    if (feasible(a, b, r)) {
      hi = r;
      break;
    }
    lo = r;
  }
  // invariant: lo infeasible, hi feasible. Bisect in value until the bracket is narrow
  // (or within the requested error), then binary-search the candidate values inside it.
  while (hi > lo * (1 + 1e-3) && tests < 200) {
    if (rel_error > 0 && hi <= (1 + rel_error) * lo) break;
    const double mid = lo > 0 && hi > 4 * lo ? std::sqrt(lo * hi) : 0.5 * (lo + hi);
    if (!(mid > lo && mid < hi)) break;
    ++tests;
    if (feasible(a, b, mid))
      hi = mid;
    else
      lo = mid;
  }
  if (rel_error > 0 && hi <= (1 + rel_error) * lo) {
    add_stats(tests, 0, 0);
    return {hi, lo, hi};
  }
  const auto cand = candidates(a, b, lo, hi);
  // the answer is the first feasible candidate; hi is feasible, so one exists <= hi
  std::size_t l = 0, r = cand.size();  // answer index in [l, r); r = "none found"
  while (l < r) {
    const std::size_t m = l + (r - l) / 2;
    ++tests;
    if (feasible(a, b, cand[m]))
      r = m;
    else
      l = m + 1;
  }
  add_stats(tests, 0, 0);
  const double v = l < cand.size() ? cand[l] : hi;
  return {v, v, v};
}

}  // namespace forcescape::topology::detail
