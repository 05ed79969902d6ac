// Timing and the anchors of docs/performance.md, run on the same inputs in the same run:
// GUDHI 3.7.1 (libgudhi-dev; the constructions of tests/topology/gudhi_oracle.hpp) for
// the persistence rows, Hera (libhera-dev; tests/distances/hera_wasserstein.cpp) and POT
// (python3-pot through /usr/bin/python3; pot_batch.py) for the distance rows.
//
// Times are CPU time of the process that computes (CLOCK_PROCESS_CPUTIME_ID, through
// bench/common/measure.hpp): the machine is shared and loaded, wall time measures the
// neighbours. Everything timed runs on one thread (forcescape with threads = 1, OpenCV set to one thread, GUDHI without TBB, Hera,
// POT's network simplex).
#pragma once
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "forcescape/topology/diagram.hpp"
#include "forcescape/topology/dim_set.hpp"
#include "forcescape/topology/weighted_graph.hpp"

namespace forcescape::perf {

// CPU milliseconds of f: one run; when it took under 1 s (or always3), the median of 3 runs.
double time_ms(const std::function<void()>& f, bool always3 = false);

// Runs f in a forked child; returns what f returned, or nothing when the child failed or
// had not finished after limit_s seconds of wall time (it is then killed).
std::optional<std::vector<double>> in_child(const std::function<std::vector<double>()>& f, int limit_s);

struct Anchor {
  bool ok = false;
  double ms = 0;     // CPU time of the anchor's computation (not its start-up)
  double value = 0;  // distance anchors: the value it returned
  bool agrees = false;  // persistence anchors: the same diagram as forcescape, point for point
  std::string note;     // why it did not run
};

// GUDHI Bitmap_cubical_complex (pixels as top cells) + Persistent_cohomology over Z/2 on
// the superlevel filtration of values (nx x ny, x fastest); agreement with `engine`
// (dims, floor 0) point for point. Time: building the complex + persistence.
Anchor gudhi_cubical(const std::vector<double>& values, std::int64_t nx, std::int64_t ny,
                     topology::DimSet dims, const topology::Diagram& engine);

// GUDHI Simplex_tree (vertices, edges, expansion) + Persistent_cohomology of the flag
// complex of g, truncated at floor; agreement with `engine`.
Anchor gudhi_flag(const topology::WeightedGraph& g, topology::DimSet dims, double floor,
                  const topology::Diagram& engine);

// Hera's auction W_2 (hera::wasserstein_dist, internal_p = infinity, delta = relative
// error) of the points of dimension dim, in a child given limit_s seconds (wall).
Anchor hera_w2(const topology::Diagram& a, const topology::Diagram& b, int dim, double delta, int limit_s);

// POT exact W_2 (ot.emd2 on gudhi.wasserstein's dense (n+1) x (m+1) matrix), many pairs
// in one Python process (pot_batch.py). run() fills results (index = order of add()).
class PotBatch {
 public:
  std::size_t add(const topology::Diagram& a, const topology::Diagram& b, int dim);
  void run();
  const Anchor& operator[](std::size_t i) const { return results_[i]; }
  std::string status() const { return status_; }  // empty when POT ran

 private:
  std::vector<std::vector<double>> pairs_;  // na, nb, then (birth, death) pairs
  std::vector<Anchor> results_;
  std::string status_;
};

}  // namespace forcescape::perf
