// Measures on a persistence diagram (the thesis' Ch. 2-5): total persistence, TP and
// generator counts by birth band, mean lifespan, Betti numbers at a threshold, and the
// cluster size S_c. Sums are exact (rounded once), so 10^7-point diagrams keep their
// digits.
#pragma once
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "forcescape/topology/diagram.hpp"

namespace forcescape::topology {

// The names of a diagram's per-frame series, declared once for every table that carries
// them: `series images`, `series dem`, a run's store and its export (and the report, which
// reads the store). tests/pipeline/tables_test.py checks that the tables agree.
inline std::string series_name(const char* measure, int dim) {
  std::string s = measure;  // (not "x" + to_string(): GCC 12 -O3 warns falsely on it, -Wrestrict)
  s += std::to_string(dim);
  return s;
}
inline std::string tp_series(int dim) { return series_name("tp", dim); }
inline std::string count_series(int dim) { return series_name("n", dim); }
inline std::string mean_lifespan_series(int dim) { return series_name("mean_lifespan", dim); }
inline std::string w2_series(int dim) { return series_name("w2_", dim); }

// Sum of lifespans (birth - death) of the dim-d points, essential points included.
double total_persistence(const Diagram& d, int dim);
// Number of dim-d points.
std::size_t generator_count(const Diagram& d, int dim);
// Mean lifespan of dim-d points; NaN when there are none.
double mean_lifespan(const Diagram& d, int dim);

// Bands by birth: band i holds births in [edges[i] * ref, edges[i+1] * ref), the last
// band is [edges.back() * ref, inf). edges must be increasing. Births below
// edges[0] * ref are counted in no band. The thesis' bands are edges {0, 1, 2.5} with
// ref = the frame's mean normal force (weak, medium, strong).
struct BandStats {
  std::vector<double> tp;
  std::vector<std::size_t> count;
};
BandStats by_birth_band(const Diagram& d, int dim, std::span<const double> edges,
                        double ref = 1.0);

// beta_d(theta): points alive at level theta, i.e. death < theta <= birth.
std::size_t betti_at(const Diagram& d, int dim, double theta);
// S_c(theta) = contacts above theta / beta_d(theta); NaN when beta is 0.
double cluster_size(std::size_t contacts_above_theta, std::size_t betti);

// Exact accumulator (Shewchuk's non-overlapping partials, as Python's math.fsum): the
// result is the exact sum rounded once, whatever the magnitudes and cancellations
// (1e300 + 1 - 1e300 = 1). A non-finite term, or a true sum beyond the double range,
// gives +-inf or NaN as IEEE arithmetic would. Exposed for other modules' sums.
class CompensatedSum {
 public:
  void add(double x);
  double value() const;

 private:
  std::vector<double> partials_;  // increasing magnitude, non-overlapping
  double special_ = 0;            // sum of non-finite terms / overflow
  bool has_special_ = false;
};

}  // namespace forcescape::topology
