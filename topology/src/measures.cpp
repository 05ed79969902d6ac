// Diagram measures (the thesis' TP, bands, lifespans, Betti numbers, S_c).
#include "forcescape/topology/measures.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "forcescape/common/cancel.hpp"
#include "forcescape/topology/wasserstein.hpp"

namespace forcescape::topology {

void CompensatedSum::add(double x) {
  if (!std::isfinite(x)) {
    special_ += x;
    has_special_ = true;
    return;
  }
  std::size_t i = 0;
  for (double y : partials_) {
    if (std::fabs(x) < std::fabs(y)) std::swap(x, y);
    const double hi = x + y;
    if (!std::isfinite(hi)) {  // the true sum left the double range
      special_ += hi;
      has_special_ = true;
      return;
    }
    const double lo = y - (hi - x);
    if (lo != 0.0) partials_[i++] = lo;
    x = hi;
  }
  partials_.resize(i);
  partials_.push_back(x);
}

double CompensatedSum::value() const {
  if (has_special_) return special_;
  std::size_t n = partials_.size();
  if (n == 0) return 0.0;
  double hi = partials_[--n], lo = 0.0;
  while (n > 0) {
    const double x = hi, y = partials_[--n];
    hi = x + y;
    lo = y - (hi - x);
    if (lo != 0.0) break;
  }
  // Round half-even correctly when the remaining partials push lo past a half ulp.
  if (n > 0 && ((lo < 0 && partials_[n - 1] < 0) || (lo > 0 && partials_[n - 1] > 0))) {
    const double y = lo * 2, x = hi + y;
    if (y == x - hi) hi = x;
  }
  return hi;
}

double total_persistence(const Diagram& d, int dim) {
  CompensatedSum s;
  std::size_t k = 0;
  for (const auto& p : d.points) {
    if ((++k & 65535u) == 0) common::poll_cancel();  // 10^7-point diagrams: ~0.3 ms apart
    if (p.dim == dim) s.add(p.birth - p.death);
  }
  return s.value();
}

std::size_t generator_count(const Diagram& d, int dim) { return d.count(dim); }

double mean_lifespan(const Diagram& d, int dim) {
  std::size_t n = d.count(dim);
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  return total_persistence(d, dim) / static_cast<double>(n);
}

namespace {

double count_of_frame(const Diagram& d, int dim) { return static_cast<double>(generator_count(d, dim)); }
double w2_of_pair(const Diagram& before, const Diagram& after, int dim, const WassersteinOptions& o) {
  return wasserstein(before, after, dim, o).value;
}

// One row per column, in the commands' order (series_columns()).
constexpr SeriesColumn kSeriesColumns[] = {
    {SeriesMeasure::tp, "tp", false, total_persistence, nullptr},
    {SeriesMeasure::count, "n", true, count_of_frame, nullptr},
    {SeriesMeasure::w2, "w2_", false, nullptr, w2_of_pair},
    {SeriesMeasure::mean_lifespan, "mean_lifespan", false, mean_lifespan, nullptr},
};

}  // namespace

std::span<const SeriesColumn> series_columns() noexcept { return kSeriesColumns; }

const SeriesColumn& series_column(SeriesMeasure m) noexcept {
  for (const auto& c : kSeriesColumns)
    if (c.measure == m) return c;
  return kSeriesColumns[0];  // (every measure has its row)
}

BandStats by_birth_band(const Diagram& d, int dim, std::span<const double> edges, double ref) {
  if (edges.empty()) throw std::invalid_argument("by_birth_band: no band edges");
  for (std::size_t i = 1; i < edges.size(); ++i)
    if (!(edges[i] > edges[i - 1]))
      throw std::invalid_argument("by_birth_band: band edges must be increasing");
  std::vector<CompensatedSum> sums(edges.size());
  BandStats out;
  out.count.assign(edges.size(), 0);
  std::size_t k = 0;
  for (const auto& p : d.points) {
    if ((++k & 65535u) == 0) common::poll_cancel();
    if (p.dim != dim) continue;
    // Largest i with edges[i] * ref <= birth.
    std::ptrdiff_t band = -1;
    for (std::size_t i = 0; i < edges.size(); ++i)
      if (edges[i] * ref <= p.birth) band = static_cast<std::ptrdiff_t>(i);
    if (band < 0) continue;
    sums[static_cast<std::size_t>(band)].add(p.birth - p.death);
    ++out.count[static_cast<std::size_t>(band)];
  }
  for (const auto& s : sums) out.tp.push_back(s.value());
  return out;
}

std::size_t betti_at(const Diagram& d, int dim, double theta) {
  std::size_t n = 0;
  for (const auto& p : d.points)
    if (p.dim == dim && p.death < theta && theta <= p.birth) ++n;
  return n;
}

double cluster_size(std::size_t contacts_above_theta, std::size_t betti) {
  if (betti == 0) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(contacts_above_theta) / static_cast<double>(betti);
}

}  // namespace forcescape::topology
