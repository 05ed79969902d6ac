// Exact and approximate Wasserstein distances between persistence diagrams.
//
// The problem (diagonal reduction, Edelsbrunner-Harer; Kerber-Morozov-Nigmetov) as a
// transportation LP on distinct points a (multiplicity w_a) and b (w_b):
//   min  sum C_ab x_ab + sum c_a x_a0 + sum c_b x_0b
//   s.t. sum_b x_ab + x_a0 = w_a,  sum_a x_ab + x_0b = w_b,  x >= 0,
// C_ab = d_inf(a,b)^q, c = (lifespan/2)^q. The diagonal has unlimited capacity, so the
// x_a0, x_0b are slacks and the dual is
//   max  sum w_a u_a + sum w_b v_b   s.t. u_a <= c_a, v_b <= c_b, u_a + v_b <= C_ab.
// We keep a dual-feasible (u, v) and a partial flow satisfying complementary slackness,
// and run successive shortest paths (Dijkstra on reduced costs, early exit at the first
// terminal) from unsaturated points of either side. A path ends where the unit can go:
// to the diagonal, at a point whose unit currently sits on the diagonal, or at an
// unsaturated point of the other side. When everything is saturated the flow is optimal
// on the candidate graph; it is optimal for the full problem iff (u, v) is feasible for
// ALL pairs, which a kd-tree with max-v per node checks in near-linear time. Violating
// pairs are added, the offending v_b lowered (keeping feasibility) and the flows that lose
// complementary slackness cancelled; the solve resumes from there.
//
// Scaled form: d^q over- and underflows for large q (53.5^300 = inf, 0.5^1100 = 0), so
// every cost is (d / s)^q with s a lower bound on W_q itself (max over points of
// min(lifespan/2, distance to the nearest point of the other diagram that can take it),
// rounded down to a power of two: exact, and bit-identical results at q = 1, 2): the
// optimum of the scaled problem is then >= 1, and the few costs that would overflow are
// capped at a value far above it (a matching using one cannot be optimal; if it is, the
// scale is raised and the problem solved again). W_q = s * (scaled optimum)^(1/q).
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
#include "forcescape/topology/wasserstein_detail.hpp"

namespace forcescape::topology {
namespace detail {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
thread_local WassersteinStats g_stats;

// d^q for the common degrees without pow's rounding.
inline double raw_power(double d, double q, int kind) {
  switch (kind) {
    case 1: return d;
    case 2: return d * d;
    case 3: return d * d * d;
    default: return std::pow(d, q);
  }
}
inline int power_kind(double q) { return q == 1 ? 1 : q == 2 ? 2 : q == 3 ? 3 : 0; }

// The q-th root (W from a sum of q-th powers), as the results have always been rounded.
inline double root_q(double s, double q) {
  return s <= 0 ? 0.0 : (q == 1 ? s : q == 2 ? std::sqrt(s) : std::pow(s, 1 / q));
}

// The scaled cost min((d / scale)^q, cap) (see the file comment).
struct Power {
  double q;
  int kind;  // 1, 2, 3, 0 = general
  double scale = 1, inv = 1, cap = kInf;
  bool pow2 = true;  // scale a power of two: d * inv is exact; else d / scale (rounded once)
  explicit Power(double qq, double sc = 1, double cp = kInf)
      : q(qq), kind(power_kind(qq)), scale(sc), inv(1 / sc), cap(cp),
        pow2(std::ldexp(1.0, std::ilogb(sc)) == sc) {}
  double operator()(double d) const {
    const double v = raw_power(pow2 ? d * inv : d / scale, q, kind);
    return v < cap ? v : cap;
  }
};

// W = m * (sum_i (t_i / m)^q)^(1/q), m = max t_i: a sum of q-th powers that neither
// overflows nor loses its largest terms (used where the terms are known, not solved for).
inline double scaled_norm(const std::vector<double>& terms, double q) {
  double m = 0;
  for (double t : terms) m = std::max(m, t);
  if (!(m > 0)) return 0;
  if (std::isinf(q)) return m;
  const int kind = power_kind(q);
  double sum = 0;
  for (double t : terms)
    if (t > 0) sum += raw_power(t / m, q, kind);
  return m * root_q(sum, q);
}

inline double linf(double ax, double ay, double bx, double by) {
  double dx = std::fabs(ax - bx), dy = std::fabs(ay - by);
  return dx > dy ? dx : dy;
}
}  // namespace

// ---------------------------------------------------------------- kd-tree
KdTree::KdTree(std::span<const double> x, std::span<const double> y) {
  const auto n = static_cast<std::int32_t>(x.size());
  perm_.resize(x.size());
  std::iota(perm_.begin(), perm_.end(), 0);
  if (n > 0) {
    nodes_.reserve(2 * x.size() / 4 + 2);
    build(x, y, 0, n, 0);
  }
}

std::int32_t KdTree::build(std::span<const double> x, std::span<const double> y,
                           std::int32_t b, std::int32_t e, int depth) {
  Node nd{kInf, -kInf, kInf, -kInf, b, e, -1, -1};
  for (std::int32_t i = b; i < e; ++i) {
    const auto p = perm_[i];
    nd.x0 = std::min(nd.x0, x[p]);
    nd.x1 = std::max(nd.x1, x[p]);
    nd.y0 = std::min(nd.y0, y[p]);
    nd.y1 = std::max(nd.y1, y[p]);
  }
  const auto id = static_cast<std::int32_t>(nodes_.size());
  nodes_.push_back(nd);
  if (e - b > 8) {
    const bool by_x = (nd.x1 - nd.x0) >= (nd.y1 - nd.y0);
    (void)depth;
    const std::int32_t m = b + (e - b) / 2;
    std::nth_element(perm_.begin() + b, perm_.begin() + m, perm_.begin() + e,
                     [&](std::int32_t i, std::int32_t j) {
                       const double vi = by_x ? x[i] : y[i], vj = by_x ? x[j] : y[j];
                       return vi < vj || (vi == vj && i < j);
                     });
    const auto l = build(x, y, b, m, depth + 1);
    const auto r = build(x, y, m, e, depth + 1);
    nodes_[id].left = l;
    nodes_[id].right = r;
  }
  return id;
}

void KdTree::knn(double qx, double qy, std::size_t k, std::span<const double> x,
                 std::span<const double> y, std::vector<std::int32_t>& out) const {
  if (nodes_.empty() || k == 0) return;
  // max-heap of (dist, index): the current k best
  std::vector<std::pair<double, std::int32_t>> best;
  best.reserve(k + 1);
  auto worst = [&] { return best.size() < k ? kInf : best.front().first; };
  // explicit stack of (node, bound)
  std::vector<std::pair<std::int32_t, double>> stack{{0, box_dist(nodes_[0], qx, qy)}};
  while (!stack.empty()) {
    auto [ni, bd] = stack.back();
    stack.pop_back();
    if (bd > worst()) continue;
    const Node& nd = nodes_[ni];
    if (nd.left < 0) {
      for (std::int32_t i = nd.begin; i < nd.end; ++i) {
        const auto p = perm_[i];
        const double d = linf(qx, qy, x[p], y[p]);
        std::pair<double, std::int32_t> c{d, p};
        if (best.size() < k) {
          best.push_back(c);
          std::push_heap(best.begin(), best.end());
        } else if (c < best.front()) {
          std::pop_heap(best.begin(), best.end());
          best.back() = c;
          std::push_heap(best.begin(), best.end());
        }
      }
      continue;
    }
    const double dl = box_dist(nodes_[nd.left], qx, qy);
    const double dr = box_dist(nodes_[nd.right], qx, qy);
    if (dl <= dr) {
      stack.push_back({nd.right, dr});
      stack.push_back({nd.left, dl});
    } else {
      stack.push_back({nd.left, dl});
      stack.push_back({nd.right, dr});
    }
  }
  for (const auto& [d, p] : best) out.push_back(p);
}

// ---------------------------------------------------------------- preparation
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

// ---------------------------------------------------------------- the solver
namespace {

class Transport {
 public:
  Transport(const PreparedPoints& a, const PreparedPoints& b, double q)
      : P_{&a, &b}, pw_(q) {
    // Far above any optimum that matters (the scaled optimum is a few times the number of
    // points at most when the scale is right), far below overflow of sums of such costs.
    cap_ = 1e300 / (4.0 * (static_cast<double>(a.total) + static_cast<double>(b.total) + 1));
    for (int s = 0; s < 2; ++s) {
      const auto n = P_[s]->x.size();
      n_[s] = n;
      c_[s].resize(n);
      pot_[s].assign(n, 0.0);
      diag_[s].assign(n, 0);
      resid_[s] = P_[s]->w;
      dist_[s].assign(n, kInf);
      pred_[s].assign(n, -1);
      done_[s].assign(n, 0);
      fl_[s].resize(n);
    }
  }

  double cap() const { return cap_; }

  // The flow (after solve): edges with positive flow, then the points on the diagonal.
  // Equal diagrams (solve returned at once) give the identity plan.
  void plan(std::vector<PlanEntry>& out) const {
    if (identical_) {
      for (std::size_t i = 0; i < n_[0]; ++i)
        out.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(i), P_[0]->w[i]});
      return;
    }
    for (std::size_t e = 0; e < ea_.size(); ++e)
      if (flow_[e] > 0) out.push_back({ea_[e], eb_[e], flow_[e]});
    for (int s = 0; s < 2; ++s)
      for (std::size_t i = 0; i < n_[s]; ++i)
        if (diag_[s][i] > 0) {
          const auto k = static_cast<std::int32_t>(i);
          out.push_back(s == 0 ? PlanEntry{k, -1, diag_[s][i]} : PlanEntry{-1, k, diag_[s][i]});
        }
  }

  // scale > 0: the scale to use; 0: derived from the nearest neighbours (the usual case).
  // bottleneck_scale: scale is the bottleneck distance B, so the scaled optimum is at most
  // the number of points n (B's matching: at most n terms, each <= 1) and every cost can be
  // capped at 4 (n + 1): no cost range wider than that, hence no potentials of 1e70 next
  // to costs of 1e-100 (their cancellation lost the optimum at q = 20, 50 on 10^4 points).
  // The bounds returned are of the scaled sum: sum of d^q = scale^q * value.
  CostBounds solve(double rel_error, double scale, bool bottleneck_scale = false) {
    if (bottleneck_scale)
      cap_ = 4.0 * (static_cast<double>(P_[0]->total) + static_cast<double>(P_[1]->total) + 1);
    std::vector<std::pair<std::int32_t, std::int32_t>> cand;
    const double s0 = neighbours(kNeighbours, cand);
    if (scale == 0) {
      // s0 = 0: every point has a twin of at least its multiplicity in the other
      // diagram both ways, i.e. the diagrams are equal (W = 0, nothing to solve).
      if (!(s0 > 0)) {
        identical_ = true;
        return CostBounds{0, 0, 0, 0};
      }
      scale = std::ldexp(1.0, std::clamp(std::ilogb(s0), -1000, 1000));
    }
    pw_ = Power(pw_.q, scale, cap_);
    for (int s = 0; s < 2; ++s)
      for (std::size_t i = 0; i < n_[s]; ++i) c_[s][i] = pw_(0.5 * (P_[s]->x[i] - P_[s]->y[i]));
    initial_edges(cand);
    initialise();
    const double target = rel_error > 0 ? std::pow(1 + rel_error, pw_.q) : 1.0;
    CostBounds r;
    r.scale = scale;
    for (std::size_t round = 1;; ++round) {
      augment_all();
      ++g_stats.rounds;
      const double ub = primal();
      std::vector<std::pair<std::int32_t, std::int32_t>> viol;
      const double lb = std::min(ub, certify(viol));
      r = {ub, lb, ub, scale};
      g_stats.primal = ub;
      g_stats.dual = lb;
      if (viol.empty()) {
        r.lower = ub;  // certified optimal
        break;
      }
      // (a capped cost in the matching: not the cost of a real matching, keep going)
      if (rel_error > 0 && ub < cap_ && ub <= target * lb) break;
      repair(viol);
      (void)round;
    }
    g_stats.edges = ea_.size();
    return r;
  }

 private:
  // Node on side s of edge e, and the other end.
  std::int32_t end(int s, std::size_t e) const { return s == 0 ? ea_[e] : eb_[e]; }
  double pt_cost(std::int32_t a, std::int32_t b) const {
    return pw_(linf(P_[0]->x[a], P_[0]->y[a], P_[1]->x[b], P_[1]->y[b]));
  }

  // Changes the flow of edge e, keeping the per-node lists of positive-flow edges.
  void set_flow(std::int32_t e, std::int64_t f) {
    const std::int64_t old = flow_[e];
    flow_[e] = f;
    if ((old > 0) == (f > 0)) return;
    for (int s = 0; s < 2; ++s) {
      auto& l = fl_[s][end(s, e)];
      if (f > 0) {
        l.push_back(e);
      } else {
        auto it = std::find(l.begin(), l.end(), e);
        *it = l.back();
        l.pop_back();
      }
    }
  }

  void add_edge(std::int32_t a, std::int32_t b) {
    ea_.push_back(a);
    eb_.push_back(b);
    cost_.push_back(pt_cost(a, b));
    flow_.push_back(0);
  }

  // k nearest neighbours both ways, as candidate pairs (a, b). Returns a lower bound on
  // the bottleneck distance, hence on W_q: every unit of a point x goes to the diagonal
  // (lifespan/2) or to a point of the other diagram; if x's twin there (distance 0) has a
  // smaller multiplicity, one unit of x goes further than the twin.
  double neighbours(std::size_t k, std::vector<std::pair<std::int32_t, std::int32_t>>& cand) {
    std::vector<std::int32_t> nb;
    double s0 = 0;
    for (int s = 0; s < 2; ++s) {
      const int t = 1 - s;
      for (std::size_t i = 0; i < n_[s]; ++i) {
        nb.clear();
        const double x = P_[s]->x[i], y = P_[s]->y[i];
        P_[t]->tree.knn(x, y, k, P_[t]->x, P_[t]->y, nb);
        double near = kInf;
        for (auto j : nb) {
          const auto a = s == 0 ? static_cast<std::int32_t>(i) : j;
          const auto b = s == 0 ? j : static_cast<std::int32_t>(i);
          cand.emplace_back(a, b);
          const double d = linf(x, y, P_[t]->x[j], P_[t]->y[j]);
          if (d > 0 || P_[t]->w[j] >= P_[s]->w[i]) near = std::min(near, d);
        }
        s0 = std::max(s0, std::min(0.5 * (x - y), near));
      }
    }
    return s0;
  }

  // The candidate pairs kept only when C_ab < c_a + c_b (otherwise sending both to the
  // diagonal is never worse, so the edge is never needed).
  void initial_edges(std::vector<std::pair<std::int32_t, std::int32_t>>& cand) {
    cand.erase(std::remove_if(cand.begin(), cand.end(),
                              [&](const auto& e) {
                                return !(pt_cost(e.first, e.second) <
                                         c_[0][e.first] + c_[1][e.second]);
                              }),
               cand.end());
    std::sort(cand.begin(), cand.end());
    cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
    for (auto [a, b] : cand) add_edge(a, b);
    rebuild_adjacency();
  }

  void rebuild_adjacency() {
    for (int s = 0; s < 2; ++s) {
      off_[s].assign(n_[s] + 1, 0);
      for (std::size_t e = 0; e < ea_.size(); ++e) ++off_[s][end(s, e) + 1];
      for (std::size_t i = 0; i < n_[s]; ++i) off_[s][i + 1] += off_[s][i];
      adj_[s].resize(ea_.size());
      std::vector<std::int32_t> fill(off_[s].begin(), off_[s].end() - 1);
      for (std::size_t e = 0; e < ea_.size(); ++e)
        adj_[s][fill[end(s, e)]++] = static_cast<std::int32_t>(e);
    }
  }

  // A feasible dual and a greedy complementary-slack flow: v_b = min(c_b, min_a C_ab/2),
  // u_a = min(c_a, min_b C_ab - v_b); tight edges and tight diagonals are then filled.
  void initialise() {
    for (std::size_t b = 0; b < n_[1]; ++b) {
      double v = c_[1][b];
      for (auto k = off_[1][b]; k < off_[1][b + 1]; ++k) v = std::min(v, 0.5 * cost_[adj_[1][k]]);
      pot_[1][b] = v;
    }
    for (std::size_t a = 0; a < n_[0]; ++a) {
      double u = c_[0][a];
      for (auto k = off_[0][a]; k < off_[0][a + 1]; ++k) {
        const auto e = adj_[0][k];
        u = std::min(u, cost_[e] - pot_[1][eb_[e]]);
      }
      pot_[0][a] = u;
      for (auto k = off_[0][a]; k < off_[0][a + 1] && resid_[0][a] > 0; ++k) {
        const auto e = adj_[0][k];
        const auto b = eb_[e];
        if (resid_[1][b] > 0 && cost_[e] - pot_[1][b] == u) {
          const auto f = std::min(resid_[0][a], resid_[1][b]);
          set_flow(e, flow_[e] + f);
          resid_[0][a] -= f;
          resid_[1][b] -= f;
        }
      }
      if (resid_[0][a] > 0 && u == c_[0][a]) {
        diag_[0][a] += resid_[0][a];
        resid_[0][a] = 0;
      }
    }
    augmenting_row_reduction();
    for (std::size_t b = 0; b < n_[1]; ++b)
      if (resid_[1][b] > 0 && pot_[1][b] == c_[1][b]) {
        diag_[1][b] += resid_[1][b];
        resid_[1][b] = 0;
      }
  }

  // Jonker-Volgenant's augmenting row reduction (an auction with zero increment), for
  // single points of A still unassigned: bid for the best b (or the diagonal), raise u_a
  // to the second best and lower v_b accordingly, displacing b's previous partner. Keeps
  // dual feasibility and complementary slackness; bounded number of bids.
  void augmenting_row_reduction() {
    std::vector<std::int32_t> queue;
    for (std::size_t a = 0; a < n_[0]; ++a)
      if (resid_[0][a] == 1 && P_[0]->w[a] == 1) queue.push_back(static_cast<std::int32_t>(a));
    std::size_t budget = 5 * queue.size() + 16;
    for (std::size_t qi = 0; qi < queue.size() && budget > 0; ++qi, --budget) {
      const auto a = queue[qi];
      if (resid_[0][a] != 1) continue;
      double best = c_[0][a], second = kInf;
      std::int32_t e1 = -1;
      for (auto k = off_[0][a]; k < off_[0][a + 1]; ++k) {
        const auto e = adj_[0][k];
        const double r = cost_[e] - pot_[1][eb_[e]];
        if (r < best) {
          second = best;
          best = r;
          e1 = e;
        } else if (r < second) {
          second = r;
        }
      }
      if (e1 < 0) {  // the diagonal is best
        pot_[0][a] = c_[0][a];
        diag_[0][a] += 1;
        resid_[0][a] = 0;
        continue;
      }
      const auto b = eb_[e1];
      if (resid_[1][b] > 0) {  // b has room: plain assignment
        pot_[0][a] = best;
      } else {
        if (P_[1]->w[b] != 1) {
          pot_[0][a] = best;  // leave multiplicities to the shortest paths
          continue;
        }
        pot_[0][a] = second;
        pot_[1][b] = std::min(pot_[1][b], cost_[e1] - second);
        if (!fl_[1][b].empty()) {
          const auto e2 = fl_[1][b].back();
          const auto a2 = ea_[e2];
          set_flow(e2, 0);
          resid_[0][a2] += 1;
          resid_[1][b] += 1;
          if (P_[0]->w[a2] == 1) queue.push_back(a2);
        } else {
          diag_[1][b] -= 1;
          resid_[1][b] += 1;
        }
      }
      set_flow(e1, flow_[e1] + 1);
      resid_[0][a] = 0;
      resid_[1][b] -= 1;
    }
  }

  void augment_all() {
    for (int s = 0; s < 2; ++s)
      for (std::size_t i = 0; i < n_[s]; ++i)
        while (resid_[s][i] > 0) search(s, static_cast<std::int32_t>(i));
  }

  struct HeapItem {
    double d;
    std::int32_t side, i;
    bool operator>(const HeapItem& o) const {
      return d > o.d || (d == o.d && (side > o.side || (side == o.side && i > o.i)));
    }
  };

  // One shortest augmenting path from the unsaturated node r on side s.
  void search(int s, std::int32_t r) {
    ++g_stats.searches;
    const int t = 1 - s;
    std::priority_queue<HeapItem, std::vector<HeapItem>, std::greater<>> heap;
    touched_.clear();
    settled_.clear();
    auto reach = [&](int side, std::int32_t i, double d, std::int32_t e) {
      if (d < dist_[side][i]) {
        if (dist_[side][i] == kInf) touched_.emplace_back(side, i);
        dist_[side][i] = d;
        pred_[side][i] = e;
        heap.push({d, side, i});
      }
    };
    reach(s, r, 0.0, -1);
    double best = kInf;
    int term_side = -1;  // s: node term goes to the diagonal; t: node term absorbs
    std::int32_t term = -1;
    while (!heap.empty()) {
      const HeapItem h = heap.top();
      heap.pop();
      if (h.d >= best) break;
      if (h.d > dist_[h.side][h.i] || done_[h.side][h.i]) continue;
      done_[h.side][h.i] = 1;
      settled_.emplace_back(h.side, h.i);
      if (h.side == s) {
        const double td = h.d + std::max(0.0, c_[s][h.i] - pot_[s][h.i]);
        if (td < best) {
          best = td;
          term_side = s;
          term = h.i;
        }
        for (auto k = off_[s][h.i]; k < off_[s][h.i + 1]; ++k) {
          const auto e = adj_[s][k];
          const auto j = end(t, e);
          if (done_[t][j]) continue;
          const double nd = h.d + std::max(0.0, cost_[e] - pot_[s][h.i] - pot_[t][j]);
          if (nd < dist_[t][j]) {
            reach(t, j, nd, e);
            if ((resid_[t][j] > 0 || diag_[t][j] > 0) && nd < best) {
              best = nd;
              term_side = t;
              term = j;
            }
          }
        }
      } else {
        for (const auto e : fl_[t][h.i]) {
          const auto j = end(s, e);
          if (!done_[s][j]) reach(s, j, h.d, e);
        }
      }
    }
    g_stats.settled += settled_.size();
    // Dual update on settled nodes: keeps feasibility, makes the path tight.
    for (auto [side, i] : settled_) {
      const double d = dist_[side][i];
      if (d < best) pot_[side][i] += (side == s ? 1.0 : -1.0) * (best - d);
    }
    // Bottleneck amount along the path.
    std::int64_t delta = resid_[s][r];
    if (term_side == t) delta = std::min(delta, resid_[t][term] > 0 ? resid_[t][term] : diag_[t][term]);
    {
      int side = term_side;
      std::int32_t i = term;
      while (!(side == s && i == r)) {
        const auto e = pred_[side][i];
        if (side == s) delta = std::min(delta, flow_[e]);
        i = end(1 - side, e);
        side = 1 - side;
      }
    }
    // Apply.
    if (term_side == s) {
      diag_[s][term] += delta;
      pot_[s][term] = c_[s][term];  // exact tightness of the diagonal (rounding)
    } else if (resid_[t][term] > 0) {
      resid_[t][term] -= delta;
    } else {
      diag_[t][term] -= delta;
    }
    {
      int side = term_side;
      std::int32_t i = term;
      while (!(side == s && i == r)) {
        const auto e = pred_[side][i];
        set_flow(e, flow_[e] + (side == t ? delta : -delta));
        i = end(1 - side, e);
        side = 1 - side;
      }
    }
    resid_[s][r] -= delta;
    for (auto [side, i] : touched_) {
      dist_[side][i] = kInf;
      pred_[side][i] = -1;
      done_[side][i] = 0;
    }
  }

  double primal() const {
    double sum = 0;
    for (std::size_t e = 0; e < ea_.size(); ++e)
      if (flow_[e] > 0) sum += static_cast<double>(flow_[e]) * cost_[e];
    for (int s = 0; s < 2; ++s)
      for (std::size_t i = 0; i < n_[s]; ++i)
        if (diag_[s][i] > 0) sum += static_cast<double>(diag_[s][i]) * c_[s][i];
    return sum;
  }

  // Checks u_a + v_b <= C_ab for all pairs; collects violators (pairs not yet edges) and
  // returns the dual objective of (u', v) with u'_a = min(u_a, min_b C_ab - v_b), which
  // is feasible for the whole problem: a lower bound on the optimum.
  double certify(std::vector<std::pair<std::int32_t, std::int32_t>>& viol) {
    const KdTree& tr = P_[1]->tree;
    double lb = 0;
    for (std::size_t b = 0; b < n_[1]; ++b) lb += static_cast<double>(P_[1]->w[b]) * pot_[1][b];
    if (tr.empty()) {
      for (std::size_t a = 0; a < n_[0]; ++a) lb += static_cast<double>(P_[0]->w[a]) * pot_[0][a];
      return lb;
    }
    // max v per kd-node (children come after parents in node order)
    const auto& nodes = tr.nodes();
    maxv_.assign(nodes.size(), -kInf);
    for (std::size_t k = nodes.size(); k-- > 0;) {
      const auto& nd = nodes[k];
      if (nd.left < 0) {
        for (auto i = nd.begin; i < nd.end; ++i)
          maxv_[k] = std::max(maxv_[k], pot_[1][tr.perm()[i]]);
      } else {
        maxv_[k] = std::max(maxv_[nd.left], maxv_[nd.right]);
      }
    }
    std::vector<std::int32_t> stack;
    std::vector<std::int32_t> mine;
    for (std::size_t a = 0; a < n_[0]; ++a) {
      const double ax = P_[0]->x[a], ay = P_[0]->y[a], u = pot_[0][a];
      double ua = u;
      stack.assign(1, 0);
      mine.clear();
      while (!stack.empty()) {
        const auto k = stack.back();
        stack.pop_back();
        const auto& nd = nodes[k];
        const double bound = pw_(KdTree::box_dist(nd, ax, ay)) - maxv_[k];
        if (!(bound < u)) continue;
        if (nd.left >= 0) {
          stack.push_back(nd.left);
          stack.push_back(nd.right);
          continue;
        }
        for (auto i = nd.begin; i < nd.end; ++i) {
          const auto b = tr.perm()[i];
          const double slack = pt_cost(static_cast<std::int32_t>(a), b) - pot_[1][b];
          if (slack < u) {  // no tolerance: certified to rounding of C, u, v
            mine.push_back(b);
            ua = std::min(ua, slack);
          }
        }
      }
      lb += static_cast<double>(P_[0]->w[a]) * ua;
      if (mine.size() > kMaxAddPerPoint) {
        // the most violated first (ties by index): bounded growth per round
        auto key = [&](std::int32_t b) {
          return pt_cost(static_cast<std::int32_t>(a), b) - pot_[1][b];
        };
        std::partial_sort(mine.begin(), mine.begin() + kMaxAddPerPoint, mine.end(),
                          [&](std::int32_t l, std::int32_t r) {
                            const double kl = key(l), kr = key(r);
                            return kl < kr || (kl == kr && l < r);
                          });
        mine.resize(kMaxAddPerPoint);
      }
      for (auto b : mine) {
        // Existing edges are feasible up to rounding; only new pairs count.
        bool exists = false;
        for (auto k2 = off_[0][a]; k2 < off_[0][a + 1]; ++k2)
          if (eb_[adj_[0][k2]] == b) exists = true;
        if (!exists) viol.emplace_back(static_cast<std::int32_t>(a), b);
      }
    }
    return lb;
  }

  static constexpr std::size_t kMaxAddPerPoint = 4;
  static constexpr std::size_t kNeighbours = 10;  // initial k-NN in each direction

  // Adds the violating pairs, lowers v_b to make them feasible and cancels b's flows,
  // which are no longer complementary-slack.
  void repair(const std::vector<std::pair<std::int32_t, std::int32_t>>& viol) {
    std::vector<double> newv(n_[1], kInf);
    for (auto [a, b] : viol) {
      add_edge(a, b);
      newv[b] = std::min(newv[b], cost_.back() - pot_[0][a]);
    }
    rebuild_adjacency();
    for (std::size_t b = 0; b < n_[1]; ++b) {
      if (!(newv[b] < pot_[1][b])) continue;
      pot_[1][b] = newv[b];
      while (!fl_[1][b].empty()) {
        const auto e = fl_[1][b].back();
        resid_[0][ea_[e]] += flow_[e];
        resid_[1][b] += flow_[e];
        set_flow(e, 0);
      }
      resid_[1][b] += diag_[1][b];
      diag_[1][b] = 0;
    }
  }

  const PreparedPoints* P_[2];
  bool identical_ = false;  // solve found the diagrams equal (nothing solved)
  Power pw_;
  double cap_ = kInf;
  std::size_t n_[2]{};
  std::vector<double> c_[2], pot_[2], dist_[2];
  std::vector<std::int64_t> diag_[2], resid_[2];
  std::vector<std::int32_t> pred_[2];
  std::vector<char> done_[2];
  std::vector<std::int32_t> ea_, eb_;
  std::vector<double> cost_;
  std::vector<std::int64_t> flow_;
  std::vector<std::int32_t> off_[2], adj_[2];
  std::vector<std::vector<std::int32_t>> fl_[2];  // per node: edges with positive flow
  std::vector<std::pair<int, std::int32_t>> touched_, settled_;
  std::vector<double> maxv_;
};

}  // namespace

void check_options(const WassersteinOptions& opt) {
  if (!(opt.q >= 1)) throw std::invalid_argument("wasserstein: q must be >= 1 (or inf)");
  if (!(opt.rel_error >= 0) || !std::isfinite(opt.rel_error))
    throw std::invalid_argument("wasserstein: rel_error must be finite and >= 0");
}

void reset_stats(std::size_t na, std::size_t nb);
WassersteinStats stats_now();

// Up to this q the nearest-neighbour lower bound is the scale (cheap); above it, the exact
// bottleneck distance (one more solve, but a bounded range of costs).
constexpr double kNearestNeighbourScaleMaxQ = 8;

namespace {
// Equal diagrams (W = 0): every point goes to its twin, same index on both sides.
void identity_plan(const PreparedPoints& a, std::vector<PlanEntry>& plan) {
  for (std::size_t i = 0; i < a.x.size(); ++i)
    plan.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(i), a.w[i]});
}
}  // namespace

CostBounds wasserstein_cost(const PreparedPoints& a, const PreparedPoints& b, double q,
                            double rel_error, std::vector<PlanEntry>* plan) {
  if (std::isinf(q)) return bottleneck_cost(a, b, rel_error);
  double scale = 0;  // derived from the nearest neighbours
  // Large q: the range of (d/s)^q over the candidate pairs is too wide for the potentials
  // (1e-150 .. 1e70 at q = 50); the bottleneck distance as the scale bounds it.
  bool by_bottleneck = q > kNearestNeighbourScaleMaxQ;
  if (by_bottleneck) {
    scale = bottleneck_cost(a, b, 0).value;
    if (!(scale > 0)) {
      if (plan) identity_plan(a, *plan);
      return CostBounds{0, 0, 0, 0};
    }
  }
  for (int attempt = 0;; ++attempt) {
    reset_stats(a.x.size(), b.x.size());
    Transport tp(a, b, q);
    const CostBounds r = tp.solve(rel_error, scale, by_bottleneck);
    if (plan) {  // the last solve's flow is the one returned
      plan->clear();
      tp.plan(*plan);
    }
    // Below the cap, no capped cost is in the matching: its cost is its true cost, and
    // the bounds hold for the true problem. At or above it the nearest-neighbour scale
    // was too small for this pair (W_q / s)^q overflowing: very large q, or a bottleneck
    // far above the nearest-neighbour bound. Then the scale is the bottleneck distance B
    // itself: B <= W_q <= n^(1/q) B, so the scaled optimum lies in [1, n], far below the
    // cap, and the next solve is final.
    if (r.scale == 0 || r.upper < tp.cap() || attempt == 2) return r;
    if (!by_bottleneck) {
      scale = bottleneck_cost(a, b, 0).value;
      by_bottleneck = true;
    } else {
      if (!(r.lower > 1)) return r;
      scale = r.scale * std::pow(r.lower, 1 / q);
    }
    if (!(scale > 0) || !std::isfinite(scale)) return r;
  }
}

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

WassersteinStats stats_now() { return g_stats; }
void reset_stats(std::size_t na, std::size_t nb) {
  g_stats = {};
  g_stats.points_a = na;
  g_stats.points_b = nb;
}
void add_stats(std::size_t rounds, std::size_t searches, std::size_t edges) {
  g_stats.rounds += rounds;
  g_stats.searches += searches;
  g_stats.edges += edges;
}

}  // namespace detail

namespace {
DistanceResult finish(const detail::CostBounds& fin, const detail::CostBounds& ess, double q,
                      bool exact) {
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
      return m * detail::root_q(s, q);
    };
    r.value = root(fin.value, ess.value);
    r.lower = root(fin.lower, ess.lower);
    r.upper = root(fin.upper, ess.upper);
  }
  if (exact) r.lower = r.upper = r.value;
  r.lower = std::min(r.lower, r.value);
  return r;
}

}  // namespace

namespace detail {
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

DistanceResult distance(const PreparedFrame& a, const PreparedFrame& b,
                        const WassersteinOptions& opt) {
  check_options(opt);
  const bool exact = opt.rel_error == 0;
  if (!opt.essentials_separately)
    return finish(wasserstein_cost(a.all, b.all, opt.q, opt.rel_error), {}, opt.q, exact);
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

double identity_matching_distance(const Diagram& a, const Diagram& b, int dim, double q) {
  return detail::identity_matching_value(a.points, b.points, dim, q);
}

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
void expand(const std::vector<detail::PlanEntry>& plan,
            const std::vector<std::vector<std::int64_t>>& ma,
            const std::vector<std::vector<std::int64_t>>& mb,
            const std::vector<PersistencePoint>& pa, const std::vector<PersistencePoint>& pb,
            std::vector<MatchedPair>& out) {
  const auto n = plan.size();
  std::vector<std::int64_t> left(n);
  for (std::size_t k = 0; k < n; ++k) left[k] = plan[k].amount;
  std::vector<char> used_a(pa.size(), 0), used_b(pb.size(), 0);
  // 1. by location
  {
    std::vector<std::pair<std::pair<std::int32_t, std::int32_t>, std::size_t>> entries;
    for (std::size_t k = 0; k < n; ++k)
      if (plan[k].a >= 0 && plan[k].b >= 0) entries.push_back({{plan[k].a, plan[k].b}, k});
    std::sort(entries.begin(), entries.end());
    auto find_entry = [&](std::int32_t a, std::int32_t b) -> std::ptrdiff_t {
      auto it = std::lower_bound(entries.begin(), entries.end(),
                                 std::pair{std::pair{a, b}, std::size_t{0}});
      return it != entries.end() && it->first == std::pair{a, b} ? static_cast<std::ptrdiff_t>(it->second) : -1;
    };
    bool any_cells = false;
    for (const auto* v : {&pa, &pb})
      for (const auto& p : *v) any_cells = any_cells || p.birth_cell >= 0 || p.death_cell >= 0;
    // (key, distinct point, index) of the unused copies with a key
    using Copy = std::tuple<std::pair<std::int64_t, std::int64_t>, std::int32_t, std::int64_t>;
    std::vector<Copy> ca, cb;
    for (int phase = 0; any_cells && !entries.empty() && phase < 3; ++phase) {
      auto key = [&](const PersistencePoint& p) {
        return phase == 0 ? std::pair{p.birth_cell, p.death_cell}
                          : phase == 1 ? std::pair{p.birth_cell, std::int64_t{0}}
                                       : std::pair{p.death_cell, std::int64_t{0}};
      };
      auto keyed = [&](const PersistencePoint& p) {
        return phase == 0 ? (p.birth_cell >= 0 || p.death_cell >= 0)
                          : phase == 1 ? p.birth_cell >= 0 : p.death_cell >= 0;
      };
      auto collect = [&](const std::vector<std::vector<std::int64_t>>& mem,
                         const std::vector<PersistencePoint>& pts, const std::vector<char>& used,
                         std::vector<Copy>& c) {
        c.clear();
        for (std::size_t d = 0; d < mem.size(); ++d)
          for (auto idx : mem[d])
            if (!used[idx] && keyed(pts[idx])) c.emplace_back(key(pts[idx]), static_cast<std::int32_t>(d), idx);
        std::sort(c.begin(), c.end());
      };
      collect(ma, pa, used_a, ca);
      collect(mb, pb, used_b, cb);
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
            const auto k = find_entry(std::get<1>(ca[x]), std::get<1>(cb[y]));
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
  }
  // 2. by index
  std::vector<std::size_t> ord(n);
  std::vector<std::int64_t> start_a(n, 0), start_b(n, 0);
  std::vector<std::vector<std::int64_t>> ra(ma.size()), rb(mb.size());
  for (std::size_t d = 0; d < ma.size(); ++d)
    for (auto idx : ma[d])
      if (!used_a[idx]) ra[d].push_back(idx);
  for (std::size_t d = 0; d < mb.size(); ++d)
    for (auto idx : mb[d])
      if (!used_b[idx]) rb[d].push_back(idx);
  auto last = [](std::int32_t i) { return i < 0 ? std::numeric_limits<std::int64_t>::max() : i; };
  auto hand_out = [&](auto first, auto second, const auto& members, std::vector<std::int64_t>& start) {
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
  };
  hand_out([](const detail::PlanEntry& e) { return e.a; }, [](const detail::PlanEntry& e) { return e.b; },
           ra, start_a);
  hand_out([](const detail::PlanEntry& e) { return e.b; }, [](const detail::PlanEntry& e) { return e.a; },
           rb, start_b);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& e = plan[k];
    for (std::int64_t u = 0; u < left[k]; ++u)
      out.push_back({e.a < 0 ? -1 : ra[e.a][start_a[k] + u], e.b < 0 ? -1 : rb[e.b][start_b[k] + u], 0});
  }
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
  m.distance = finish(part[0], part[1], opt.q, true);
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

WassersteinStats last_wasserstein_stats() { return detail::stats_now(); }

}  // namespace forcescape::topology
