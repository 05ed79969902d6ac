// Exact bottleneck distance (W_inf) between persistence diagrams.
//
// For a threshold r, a point with lifespan/2 > r must be matched to a point of the
// other diagram within L-inf distance r; every other point may go to the diagonal.
// Feasibility of r therefore asks for a matching of the threshold graph covering both
// "must" sets; by the Mendelsohn-Dulmage theorem that exists iff one matching covers the
// must set of A and another covers the must set of B. Each is a max-flow on distinct
// points with multiplicities (Dinic). The distance is the smallest feasible r; it is one
// of the computed candidate values (a lifespan/2 or a pair distance), so bisection over
// the bit patterns of non-negative doubles finds it exactly (<= 64 feasibility tests).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "forcescape/topology/wasserstein_detail.hpp"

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
  std::int64_t run(std::int32_t s, std::int32_t t) {
    std::int64_t total = 0;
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
    for (std::size_t k = 0; k < q.size(); ++k)
      for (auto e = head_[q[k]]; e >= 0; e = next_[e])
        if (cap_[e] > 0 && level_[to_[e]] < 0) {
          level_[to_[e]] = level_[q[k]] + 1;
          q.push_back(to_[e]);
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

std::uint64_t bits(double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}
double from_bits(std::uint64_t u) {
  double x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

}  // namespace

CostBounds bottleneck_cost(const PreparedPoints& a, const PreparedPoints& b, double rel_error) {
  reset_stats(a.x.size(), b.x.size());
  double hi = 0;  // everything to the diagonal is always feasible
  for (const auto* p : {&a, &b})
    for (std::size_t i = 0; i < p->x.size(); ++i) hi = std::max(hi, 0.5 * (p->x[i] - p->y[i]));
  std::size_t tests = 1;
  if (hi == 0 || feasible(a, b, 0.0)) return {0, 0, 0};
  // invariant: lo infeasible, hi feasible (non-negative doubles order like their bits)
  std::uint64_t lo_b = 0, hi_b = bits(hi);
  while (hi_b - lo_b > 1) {
    const double lo = from_bits(lo_b), h = from_bits(hi_b);
    if (rel_error > 0 && h <= (1 + rel_error) * lo) break;
    std::uint64_t mid = lo_b + (hi_b - lo_b) / 2;
    // Bisect in value while the bracket spans many binades (faster than bit bisection
    // there, and exact either way).
    if (lo > 0 && h > 4 * lo) mid = std::clamp(bits(std::sqrt(lo * h)), lo_b + 1, hi_b - 1);
    ++tests;
    if (feasible(a, b, from_bits(mid)))
      hi_b = mid;
    else
      lo_b = mid;
  }
  add_stats(tests, 0, 0);
  const double v = from_bits(hi_b);
  return {v, rel_error > 0 ? from_bits(lo_b) : v, v};
}

}  // namespace forcescape::topology::detail
