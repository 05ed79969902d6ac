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

#include "forcescape/common/cancel.hpp"
#include "forcescape/topology/wasserstein.hpp"
#include "wasserstein_detail.hpp"

namespace forcescape::topology::detail {

namespace {
thread_local WassersteinStats g_stats;
}  // namespace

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
  CostBounds solve(double rel_error, double scale, bool bottleneck_scale = false,
                   WarmStart* warm = nullptr) {
    if (bottleneck_scale)
      cap_ = 4.0 * (static_cast<double>(P_[0]->total) + static_cast<double>(P_[1]->total) + 1);
    std::vector<std::pair<std::int32_t, std::int32_t>> cand;
    // Warm (a row of a matrix): the previous matching carried over supplies the far
    // partners, so 2 nearest neighbours do (10 cold): 1.3x on the heat map.
    const double s0 = neighbours(warm ? kWarmNeighbours : kNeighbours, cand);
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
    if (warm) {
      for (auto [a, b] : warm->edges)
        if (a >= 0 && b >= 0 && static_cast<std::size_t>(a) < n_[0] && static_cast<std::size_t>(b) < n_[1])
          cand.emplace_back(a, b);
      if (warm->u.size() == n_[0] && warm->scale > 0) {
        // A's potentials of the previous pair, in this pair's units (both scales are
        // powers of two below q = 8: exact at q = 1, 2), at most c_a.
        const double f = std::pow(warm->scale / scale, pw_.q);
        warm_u_.resize(n_[0]);
        for (std::size_t i = 0; i < n_[0]; ++i) warm_u_[i] = std::min(c_[0][i], warm->u[i] * f);
        if (!std::all_of(warm_u_.begin(), warm_u_.end(), [](double x) { return std::isfinite(x); }))
          warm_u_.clear();
      }
    }
    initial_edges(cand);
    initialise();
    const double target = rel_error > 0 ? std::pow(1 + rel_error, pw_.q) : 1.0;
    approximate_ = rel_error > 0;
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
    if (warm) {  // what the next pair of the row starts from
      warm->edges.clear();
      for (std::size_t e = 0; e < ea_.size(); ++e)
        if (flow_[e] > 0) warm->edges.emplace_back(ea_[e], eb_[e]);
      warm->u = pot_[0];
      warm->scale = scale;
    }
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
    // Rank neighbours: a of rank i (canonical order, birth desc) and the b of the same
    // quantile, +- kRankNeighbours. Where a diagram's mass shifts as a whole (a change of
    // force scale between frames; the essential classes of 3D packings, 70% of their dim-1
    // points, all on the line death = floor, where the optimal matching is monotone in
    // birth) nearest neighbours miss the partners, and every certification round added
    // only a few of them: 1.5x on the A_mu0p1 heat map (docs/distances.md).
    if (n_[0] > 0 && n_[1] > 0) {
      const auto ca = static_cast<std::int64_t>(n_[0]), cb = static_cast<std::int64_t>(n_[1]);
      const auto r = static_cast<std::int64_t>(kRankNeighbours);
      for (std::int64_t i = 0; i < ca; ++i) {
        const std::int64_t c = (2 * i + 1) * cb / (2 * ca);
        for (std::int64_t j = std::max<std::int64_t>(0, c - r); j <= std::min(cb - 1, c + r); ++j)
          cand.emplace_back(static_cast<std::int32_t>(i), static_cast<std::int32_t>(j));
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
      if (warm_u_.empty()) {
        for (auto k = off_[1][b]; k < off_[1][b + 1]; ++k) v = std::min(v, 0.5 * cost_[adj_[1][k]]);
      } else {  // v = the best v for the warm u (then u = the best u for that v, below)
        for (auto k = off_[1][b]; k < off_[1][b + 1]; ++k) {
          const auto e = adj_[1][k];
          v = std::min(v, cost_[e] - warm_u_[ea_[e]]);
        }
      }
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
        while (resid_[s][i] > 0) {
          common::poll_cancel();  // one search: about 1-100 us; the solver owns no raw state
          search(s, static_cast<std::int32_t>(i));
        }
  }

  struct HeapItem {
    double d;
    std::int32_t side, i;
    bool operator>(const HeapItem& o) const {
      return d > o.d || (d == o.d && (side > o.side || (side == o.side && i > o.i)));
    }
  };

  using Heap = std::priority_queue<HeapItem, std::vector<HeapItem>, std::greater<>>;
  // Where a shortest path ends: its length, and node term on side term_side (s: term goes
  // to the diagonal; t: term absorbs).
  struct PathEnd {
    double best = kInf;
    int term_side = -1;
    std::int32_t term = -1;
  };

  // One shortest augmenting path from the unsaturated node r on side s: Dijkstra on the
  // reduced costs, the duals of the settled nodes updated, the path's bottleneck amount
  // pushed along it, the touched labels reset.
  void search(int s, std::int32_t r) {
    ++g_stats.searches;
    touched_.clear();
    settled_.clear();
    const PathEnd pe = shortest_path(s, r);
    g_stats.settled += settled_.size();
    update_settled_duals(s, pe.best);
    push_along_path(s, r, pe, path_amount(s, r, pe));
    for (auto [side, i] : touched_) {
      dist_[side][i] = kInf;
      pred_[side][i] = -1;
      done_[side][i] = 0;
    }
  }

  void reach(Heap& heap, int side, std::int32_t i, double d, std::int32_t e) {
    if (d < dist_[side][i]) {
      if (dist_[side][i] == kInf) touched_.emplace_back(side, i);
      dist_[side][i] = d;
      pred_[side][i] = e;
      heap.push({d, side, i});
    }
  }

  // Dijkstra from r (side s) over the edges (s -> t: any edge, by its reduced cost; t -> s:
  // edges with flow, at no cost) up to the nearest end: a node of s to the diagonal, or a
  // node of t with room (resid_ or diagonal flow).
  PathEnd shortest_path(int s, std::int32_t r) {
    const int t = 1 - s;
    Heap heap;
    reach(heap, s, r, 0.0, -1);
    PathEnd pe;
    while (!heap.empty()) {
      const HeapItem h = heap.top();
      heap.pop();
      if (h.d >= pe.best) break;
      if (h.d > dist_[h.side][h.i] || done_[h.side][h.i]) continue;
      done_[h.side][h.i] = 1;
      settled_.emplace_back(h.side, h.i);
      if (h.side == s) {
        const double td = h.d + std::max(0.0, c_[s][h.i] - pot_[s][h.i]);
        if (td < pe.best) {
          pe.best = td;
          pe.term_side = s;
          pe.term = h.i;
        }
        for (auto k = off_[s][h.i]; k < off_[s][h.i + 1]; ++k) {
          const auto e = adj_[s][k];
          const auto j = end(t, e);
          if (done_[t][j]) continue;
          const double nd = h.d + std::max(0.0, cost_[e] - pot_[s][h.i] - pot_[t][j]);
          if (nd < dist_[t][j]) {
            reach(heap, t, j, nd, e);
            if ((resid_[t][j] > 0 || diag_[t][j] > 0) && nd < pe.best) {
              pe.best = nd;
              pe.term_side = t;
              pe.term = j;
            }
          }
        }
      } else {
        for (const auto e : fl_[t][h.i]) {
          const auto j = end(s, e);
          if (!done_[s][j]) reach(heap, s, j, h.d, e);
        }
      }
    }
    return pe;
  }

  // Dual update on settled nodes: keeps feasibility, makes the path tight.
  void update_settled_duals(int s, double best) {
    for (auto [side, i] : settled_) {
      const double d = dist_[side][i];
      if (d < best) pot_[side][i] += (side == s ? 1.0 : -1.0) * (best - d);
    }
  }

  // Bottleneck amount along the path.
  std::int64_t path_amount(int s, std::int32_t r, const PathEnd& pe) const {
    const int t = 1 - s;
    std::int64_t delta = resid_[s][r];
    if (pe.term_side == t) delta = std::min(delta, resid_[t][pe.term] > 0 ? resid_[t][pe.term] : diag_[t][pe.term]);
    int side = pe.term_side;
    std::int32_t i = pe.term;
    while (!(side == s && i == r)) {
      const auto e = pred_[side][i];
      if (side == s) delta = std::min(delta, flow_[e]);
      i = end(1 - side, e);
      side = 1 - side;
    }
    return delta;
  }

  // Apply: delta units from r along the path to its end.
  void push_along_path(int s, std::int32_t r, const PathEnd& pe, std::int64_t delta) {
    const int t = 1 - s;
    const std::int32_t term = pe.term;
    if (pe.term_side == s) {
      diag_[s][term] += delta;
      pot_[s][term] = c_[s][term];  // exact tightness of the diagonal (rounding)
    } else if (resid_[t][term] > 0) {
      resid_[t][term] -= delta;
    } else {
      diag_[t][term] -= delta;
    }
    int side = pe.term_side;
    std::int32_t i = term;
    while (!(side == s && i == r)) {
      const auto e = pred_[side][i];
      set_flow(e, flow_[e] + (side == t ? delta : -delta));
      i = end(1 - side, e);
      side = 1 - side;
    }
    resid_[s][r] -= delta;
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
    uprime_.assign(n_[0], 0.0);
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
      if (a % 256 == 0) common::poll_cancel();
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
      uprime_[a] = ua;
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
    return approximate_ ? std::max(lb, second_transform()) : lb;
  }

  // Approximate mode: the lower bound of (u', v') with v'_b = min(c_b, min_a C_ab - u'_a),
  // the best v for u' (u' lowered v's partners' slack; v' takes it back), found by a
  // branch and bound over A's kd-tree with the maximum u' per node. Feasible for all
  // pairs by construction, and v' >= v, so never below the first bound. On the A_mu0p1
  // heat map's hard pairs it halves the gap at the first round (3.3% against 7% of W^q)
  // and the 1% stop comes 2-3x sooner.
  double second_transform() {
    const KdTree& ta = P_[0]->tree;
    double lb = 0;
    for (std::size_t a = 0; a < n_[0]; ++a) lb += static_cast<double>(P_[0]->w[a]) * uprime_[a];
    if (ta.empty()) {
      for (std::size_t b = 0; b < n_[1]; ++b) lb += static_cast<double>(P_[1]->w[b]) * c_[1][b];
      return lb;
    }
    const auto& nodes = ta.nodes();
    maxv_.assign(nodes.size(), -kInf);
    for (std::size_t k = nodes.size(); k-- > 0;) {
      const auto& nd = nodes[k];
      if (nd.left < 0) {
        for (auto i = nd.begin; i < nd.end; ++i) maxv_[k] = std::max(maxv_[k], uprime_[ta.perm()[i]]);
      } else {
        maxv_[k] = std::max(maxv_[nd.left], maxv_[nd.right]);
      }
    }
    std::vector<std::int32_t> stack;
    for (std::size_t b = 0; b < n_[1]; ++b) {
      if (b % 256 == 0) common::poll_cancel();
      const double bx = P_[1]->x[b], by = P_[1]->y[b];
      double best = c_[1][b];
      stack.assign(1, 0);
      while (!stack.empty()) {
        const auto k = stack.back();
        stack.pop_back();
        const auto& nd = nodes[k];
        if (!(pw_(KdTree::box_dist(nd, bx, by)) - maxv_[k] < best)) continue;
        if (nd.left >= 0) {
          stack.push_back(nd.left);
          stack.push_back(nd.right);
          continue;
        }
        for (auto i = nd.begin; i < nd.end; ++i) {
          const auto a = ta.perm()[i];
          best = std::min(best, pt_cost(a, static_cast<std::int32_t>(b)) - uprime_[a]);
        }
      }
      lb += static_cast<double>(P_[1]->w[b]) * best;
    }
    return lb;
  }

  static constexpr std::size_t kMaxAddPerPoint = 4;
  static constexpr std::size_t kNeighbours = 10;  // initial k-NN in each direction
  static constexpr std::size_t kRankNeighbours = 5;  // initial rank neighbours, each side
  static constexpr std::size_t kWarmNeighbours = 2;  // k-NN when warm-started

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
  std::vector<double> uprime_;  // certify's u' (for second_transform)
  std::vector<double> warm_u_;  // A's potentials from the previous pair (empty: cold start)
  bool approximate_ = false;    // rel_error > 0: the tighter lower bound is worth its pass
};

}  // namespace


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
                            double rel_error, std::vector<PlanEntry>* plan, WarmStart* warm) {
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
    const CostBounds r = tp.solve(rel_error, scale, by_bottleneck, warm);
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
}  // namespace forcescape::topology::detail
