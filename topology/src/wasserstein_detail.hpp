// Internals of the distance solvers, private to topology/src: the cost arithmetic, the
// kd-tree (wasserstein_kdtree.cpp), prepared diagrams (wasserstein_prepare.cpp), the
// transport solver (wasserstein_transport.cpp), the bottleneck (bottleneck.cpp), the
// identity shortcut (wasserstein_identity.cpp), the optimal matching
// (wasserstein_matching.cpp), the public entry points (wasserstein.cpp) and the series
// (distance_series.cpp). Outside topology/src only bench/distances/heatmap_pairs.cpp
// includes it (per-pair timings of a heat map).
#pragma once
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "forcescape/topology/diagram.hpp"
#include "forcescape/topology/wasserstein.hpp"

namespace forcescape::topology::detail {

// ---------------------------------------------------------------- cost arithmetic
inline constexpr double kInf = std::numeric_limits<double>::infinity();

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

// The scaled cost min((d / scale)^q, cap) (wasserstein_transport.cpp: "Scaled form").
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

// Static 2D kd-tree over points (x = birth, y = death), leaves of <= 8 points.
// Queries use the L-infinity metric.
class KdTree {
 public:
  struct Node {
    double x0, x1, y0, y1;      // bounding box
    std::int32_t begin, end;    // range in perm()
    std::int32_t left, right;   // children (-1 for a leaf)
  };
  KdTree() = default;
  KdTree(std::span<const double> x, std::span<const double> y);
  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<std::int32_t>& perm() const { return perm_; }
  bool empty() const { return nodes_.empty(); }
  // The k nearest points to (qx, qy) in L-inf (ties by index), appended to out.
  void knn(double qx, double qy, std::size_t k, std::span<const double> x,
           std::span<const double> y, std::vector<std::int32_t>& out) const;
  static double box_dist(const Node& n, double qx, double qy) {
    double dx = qx < n.x0 ? n.x0 - qx : (qx > n.x1 ? qx - n.x1 : 0.0);
    double dy = qy < n.y0 ? n.y0 - qy : (qy > n.y1 ? qy - n.y1 : 0.0);
    return dx > dy ? dx : dy;
  }

 private:
  std::int32_t build(std::span<const double> x, std::span<const double> y, std::int32_t b,
                     std::int32_t e, int depth);
  std::vector<Node> nodes_;
  std::vector<std::int32_t> perm_;
};

// One side of a distance problem: distinct points with multiplicities, canonical order
// (birth desc, death desc), plus a kd-tree over them.
struct PreparedPoints {
  std::vector<double> x, y;         // birth, death
  std::vector<std::int64_t> w;      // multiplicity
  KdTree tree;
  std::int64_t total = 0;
};

// Filters (dim < 0: all points; ess: -1 all, 0 finite only, 1 essential only), validates
// (throws std::invalid_argument), drops zero-lifespan points, merges duplicates.
PreparedPoints prepare(std::span<const PersistencePoint> pts, int dim, int ess);

// Sum of costs with lower/upper bounds on that sum, in scaled form: for finite q the sum
// of d^q is scale^q * value (scale 0: the sum is 0); for q = inf, value is the max (the
// bottleneck distance) and scale is unused.
struct CostBounds {
  double value = 0, lower = 0, upper = 0;
  double scale = 0;
};
// One entry of an optimal transport plan on distinct points: `amount` units of a's
// point `a` go to b's point `b`; -1 on either side = the diagonal.
struct PlanEntry {
  std::int32_t a = -1, b = -1;
  std::int64_t amount = 0;
};
// A warm start along a row of a matrix (the same A, B the next frame): in, candidate
// pairs (a, b) to add to the nearest neighbours and A's potentials u in units of scale^q;
// out (replaced by the solve), the pairs with flow and the final u and scale. The value
// is certified the same way; only its last bits may differ from a cold start's (another
// optimal flow, summed in another order).
struct WarmStart {
  std::vector<std::pair<std::int32_t, std::int32_t>> edges;
  std::vector<double> u;
  double scale = 0;
};
// plan != nullptr: replaced by the flow of the final solve (exact mode: an optimal plan;
// approximate mode: the matching whose cost is the upper bound). Null: no work at all
// beyond the distance.
CostBounds wasserstein_cost(const PreparedPoints& a, const PreparedPoints& b, double q,
                            double rel_error, std::vector<PlanEntry>* plan = nullptr,
                            WarmStart* warm = nullptr);
CostBounds bottleneck_cost(const PreparedPoints& a, const PreparedPoints& b,
                           double rel_error);

// The distance (q-th root of the sum of q-th powers, in scaled form; q = inf: max) of the
// generator-identity matching: points of `dim` with the same (birth_cell, death_cell) >= 0
// matched, the rest to the diagonal. A certified upper bound on W_q.
double identity_matching_value(std::span<const PersistencePoint> a,
                               std::span<const PersistencePoint> b, int dim, double q);

// A diagram's points of one dim, prepared once (series and matrices reuse it).
struct PreparedFrame {
  PreparedPoints all, fin, ess;  // fin/ess only with essentials_separately
  std::vector<PersistencePoint> raw;  // the dim's points (identity matching)
};
PreparedFrame prepare_frame(std::span<const PersistencePoint> pts, int dim, bool separately);
// warm: see WarmStart (used without essentials_separately only).
DistanceResult distance(const PreparedFrame& a, const PreparedFrame& b,
                        const WassersteinOptions& opt, WarmStart* warm = nullptr);
void check_options(const WassersteinOptions& opt);

// Certified brackets without a solve (wasserstein_bracket.cpp), in the units of pw
// (sums of (d / scale)^q).
// The plan a -> c through b: a unit a -> b -> c becomes a -> c, or both to the diagonal
// where that is cheaper; units through the diagonal stay there. out gets it (sorted by
// (a, c), merged); returns its cost, an upper bound on the optimum of (a, c), or inf
// when ab and bc are not complete plans through b.
double compose_plans(const PreparedPoints& a, const PreparedPoints& b, const PreparedPoints& c,
                     std::span<const PlanEntry> ab, std::span<const PlanEntry> bc, const Power& pw,
                     std::vector<PlanEntry>& out);
// The cost of a plan between a and c (sum of amount * cost).
double plan_cost(const PreparedPoints& a, const PreparedPoints& c, std::span<const PlanEntry> plan,
                 const Power& pw);
// out_k = min(c_k, min_i C(src_i, dst_k) - pot_i) over ALL points of src (kd-tree branch
// and bound, the maximum pot per node): the best potentials of dst for src's.
void c_transform(const PreparedPoints& src, std::span<const double> pot, const PreparedPoints& dst,
                 const Power& pw, std::vector<double>& out);
// A lower bound on the optimum of (a, c) from any potentials u of a: u clamped to the
// diagonal costs, v = its c-transform, u' = v's c-transform (u replaced by u'); returns
// sum w_a u'_a + sum w_c v_c, the objective of a dual feasible for all pairs.
double dual_bound(const PreparedPoints& a, const PreparedPoints& c, std::vector<double>& u,
                  const Power& pw);

// distance_matrix's parts (distance_series.cpp), also used by bench/distances'
// heatmap_pairs to time the pairs one by one: every frame prepared once, and next[j] =
// for each point of frame j its nearest points in frame j + 1 (the warm start's carry).
struct MatrixPlan {
  std::vector<PreparedFrame> prep;
  std::vector<std::vector<std::int32_t>> next;
  bool warm = false;  // rows warm-started (not with essentials_separately nor q = inf)
  // Approximate mode on warm rows with q <= 8 (bracket): the consecutive pairs (j, j + 1)
  // solved first (step[j], the first pair of row j), with their plans and warm states;
  // a row's later pairs are bracketed from them before any solve (see solve_row).
  bool bracket = false;
  std::vector<DistanceResult> step;
  std::vector<std::vector<PlanEntry>> step_plan;
  std::vector<WarmStart> step_warm;
};
MatrixPlan plan_matrix(std::span<const Diagram> frames, int dim, const WassersteinOptions& opt,
                       unsigned threads);
// Row i of the matrix: pairs (i, j), j = i+1 .. n-1, in order, each warm-started from the
// one before; pair_done(j, result) after each (unnormalised).
void solve_row(const MatrixPlan& plan, std::size_t i, const WassersteinOptions& opt,
               const std::function<void(std::size_t, const DistanceResult&)>& pair_done);
// Pairs of solve_row on this thread since it started (benchmarks): solved, bracketed.
struct BracketStats {
  std::size_t solved = 0, bracketed = 0;
};
BracketStats bracket_stats();
// The distance from the finite and essential parts' scaled cost sums (ess = {} when not
// split); exact: lower = upper = value.
DistanceResult finish(const CostBounds& fin, const CostBounds& ess, double q, bool exact);

// Statistics of the last solve on this thread (see last_wasserstein_stats).
void reset_stats(std::size_t na, std::size_t nb);
void add_stats(std::size_t rounds, std::size_t searches, std::size_t edges);
WassersteinStats stats_now();

}  // namespace forcescape::topology::detail
