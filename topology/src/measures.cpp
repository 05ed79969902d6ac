// Diagram measures (the thesis' TP, bands, lifespans, Betti numbers, S_c).
#include "forcescape/topology/measures.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace forcescape::topology {

void CompensatedSum::add(double x) {
  // Neumaier's variant of Kahan summation: also exact when |x| > |sum|.
  double t = sum_ + x;
  if (std::fabs(sum_) >= std::fabs(x))
    comp_ += (sum_ - t) + x;
  else
    comp_ += (x - t) + sum_;
  sum_ = t;
}

double total_persistence(const Diagram& d, int dim) {
  CompensatedSum s;
  for (const auto& p : d.points)
    if (p.dim == dim) s.add(p.birth - p.death);
  return s.value();
}

std::size_t generator_count(const Diagram& d, int dim) { return d.count(dim); }

double mean_lifespan(const Diagram& d, int dim) {
  std::size_t n = d.count(dim);
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  return total_persistence(d, dim) / static_cast<double>(n);
}

BandStats by_birth_band(const Diagram& d, int dim, std::span<const double> edges, double ref) {
  if (edges.empty()) throw std::invalid_argument("by_birth_band: no band edges");
  for (std::size_t i = 1; i < edges.size(); ++i)
    if (!(edges[i] > edges[i - 1]))
      throw std::invalid_argument("by_birth_band: band edges must be increasing");
  std::vector<CompensatedSum> sums(edges.size());
  BandStats out;
  out.count.assign(edges.size(), 0);
  for (const auto& p : d.points) {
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
