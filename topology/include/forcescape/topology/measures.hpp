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

struct WassersteinOptions;  // wasserstein.hpp

// The per-frame series of a diagram, declared once (issue 15: one owner per output
// table) for every table that carries them: `series images`, `series dem`, a run's store
// (/series/<name>) and its export (and the report, which reads the store). A column is
// named prefix + dimension (tp0, n1, w2_0, mean_lifespan1) and its value comes from the
// frame's diagram or, for w2_, from the previous frame's and this one's: W_q between
// them (q = 2 in the commands, [compute] q in a run). The commands write the columns
// they carry in this order, each for every dimension (tp0,tp1,n0,n1,w2_0,w2_1,...: the
// contract of docs/cli.md); a run stores them by name. tests/pipeline/tables_test.py
// writes them through every path and compares names and values.
enum class SeriesMeasure { tp, count, w2, mean_lifespan };

struct SeriesColumn {
  SeriesMeasure measure;
  const char* prefix;
  bool integer;  // a count: written as an integer
  // From the frame's diagram (null for w2_) ...
  double (*of_frame)(const Diagram& d, int dim);
  // ... or from the previous frame's and this one's (w2_ only).
  double (*of_pair)(const Diagram& before, const Diagram& after, int dim, const WassersteinOptions& o);

  bool pairwise() const noexcept { return of_pair != nullptr; }
  std::string name(int dim) const {
    std::string s = prefix;  // (not "x" + to_string(): GCC 12 -O3 warns falsely on it, -Wrestrict)
    s += std::to_string(dim);
    return s;
  }
};

// Every column, in the commands' order: tp, n, w2_, mean_lifespan.
std::span<const SeriesColumn> series_columns() noexcept;
const SeriesColumn& series_column(SeriesMeasure m) noexcept;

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
