// Wasserstein and bottleneck distances between persistence diagrams.
//
// W_q(A, B) = ( min over partial matchings M of  sum_{(a,b) in M} d_inf(a,b)^q
//               + sum_{a unmatched} ((b_a - d_a)/2)^q + sum_{b unmatched} (...)^q )^(1/q)
// with the L-infinity ground metric; an unmatched point goes to its nearest diagonal
// point at L-inf distance lifespan/2. q = infinity is the bottleneck distance (max in
// place of the sum). This is the standard diagonal reduction (each diagram augmented by
// the projections of the other, diagonal-to-diagonal cost 0), as in GUDHI/Hera/POT.
//
// Algorithm (exact mode): a transportation problem on identical points merged into
// multiplicities, solved by successive shortest paths (Dijkstra with potentials) on a
// sparse candidate graph (k nearest neighbours in L-inf plus the diagonal), then
// certified optimal by checking the dual constraints u_a + v_b <= d_inf(a,b)^q against
// ALL pairs with a kd-tree (branch and bound on max v per node); violated pairs are
// added and the solve resumes from the current flow and prices. Bottleneck: max-flow
// feasibility tests on the threshold graph (Dinic, kd-tree range queries), bracketed
// from a nearest-neighbour lower bound and finished by binary search over the candidate
// values (exact: the answer is one of the computed distances). Approximate mode stops as
// soon as the primal cost of a feasible matching (upper bound) and a feasible dual
// (lower bound) are
// within the requested relative error. See docs/distances.md.
//
// Determinism: results do not depend on the order of the points (they are merged and
// sorted canonically first). The engine never does I/O and throws
// std::invalid_argument on bad options or non-finite/inverted points.
#pragma once
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "forcescape/topology/diagram.hpp"

namespace forcescape::topology {

struct WassersteinOptions {
  double q = 2;                        // >= 1; std::numeric_limits<double>::infinity() = bottleneck
  double rel_error = 0;                // 0 = exact; > 0 = guaranteed relative error
  bool essentials_separately = false;  // match essential points only among themselves
};

// value: the distance reported. exact mode: value == lower == upper (the optimum).
// approximate mode: lower <= exact <= upper, value = upper (the cost of an actual
// matching) and upper <= (1 + rel_error) * lower.
struct DistanceResult {
  double value = 0, lower = 0, upper = 0;
};

// Points of dimension `dim` of a and b.
DistanceResult wasserstein(const Diagram& a, const Diagram& b, int dim,
                           const WassersteinOptions& opt = {});

// All points of the spans, whatever their dim field. Points with birth == death are
// ignored (they cost nothing and never help).
DistanceResult wasserstein(std::span<const PersistencePoint> a,
                           std::span<const PersistencePoint> b,
                           const WassersteinOptions& opt = {});

// Convenience: bottleneck distance (q = infinity), exact unless rel_error > 0.
DistanceResult bottleneck(const Diagram& a, const Diagram& b, int dim, double rel_error = 0);

// One pair of an optimal matching. a, b: indices of the points of the dimension asked
// for (all points for the span overload) in the order given, counting every point of
// that dimension (zero-lifespan ones included); -1 = the diagonal.
// cost = d_inf(a, b)^q for a matched pair, ((birth - death) / 2)^q for a point paired
// with the diagonal, computed from the points as given.
struct MatchedPair {
  std::int64_t a = -1, b = -1;
  double cost = 0;
};

// An optimal matching and its distance. Every point of A and of B appears in exactly one
// pair; pairs are sorted by a (diagonal-to-b pairs last, by b). total_cost = the sum of
// the costs = W_q^q up to rounding (distance.value^q; the tests require 1e-12 relative).
struct WassersteinMatching {
  DistanceResult distance;         // the same bits as wasserstein() on the same input
  std::vector<MatchedPair> pairs;
  double total_cost = 0;
};

// The optimal matching behind W_q (the distance's own solve; the distance functions above
// never build it, so they cost nothing more). Identical points are interchangeable; the
// tie between them is broken by index: the copies of a merged point take their partners
// in ascending index, matched partners (ascending index of the other side's distinct
// point, in canonical order birth desc, death desc) before the diagonal. Deterministic.
// With essentials_separately, essential points are matched only among themselves.
// Exact mode only: throws std::invalid_argument for rel_error > 0 and for q = inf.
WassersteinMatching wasserstein_matching(const Diagram& a, const Diagram& b, int dim,
                                         const WassersteinOptions& opt = {});
WassersteinMatching wasserstein_matching(std::span<const PersistencePoint> a,
                                         std::span<const PersistencePoint> b,
                                         const WassersteinOptions& opt = {});

// Upper bound on W_q (q = inf: bottleneck) from the generator-identity matching: points
// with the same (birth_cell, death_cell) >= 0 in a and b are matched (or both sent to the
// diagonal if that is cheaper), all others go to the diagonal. Linear time after a sort;
// useful for consecutive frames, which share most generators.
double identity_matching_distance(const Diagram& a, const Diagram& b, int dim, double q = 2);

// Solver statistics of the last call on this thread (benchmarks, tests, docs).
struct WassersteinStats {
  std::size_t points_a = 0, points_b = 0;  // after merging duplicates (distinct points)
  std::size_t edges = 0;                   // candidate edges at the end
  std::size_t rounds = 0;                  // certification rounds
  std::size_t searches = 0;                // Dijkstra searches (augmentations)
  std::size_t settled = 0;                 // nodes settled by all searches
  // Last round: cost of the matching (sum of d^q) and the objective of a dual that is
  // feasible for all pairs (a lower bound). Equal (to rounding) = certified optimal.
  double primal = 0, dual = 0;
};
WassersteinStats last_wasserstein_stats();

}  // namespace forcescape::topology
