// Synthetic bidisperse packings (see packing.hpp for the recipe). Everything is driven
// by one SplitMix64 stream so a seed gives the same packing on every platform (the
// standard <random> distributions are implementation-defined).
#include "forcescape/synthetic/packing.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "rng.hpp"

namespace forcescape::synthetic {
namespace {

struct Vec3 {
  double x, y, z;
};

void check_options(const PackingOptions& o) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("packing: " + what); };
  if (o.n_particles < 1) bad("n_particles must be >= 1");
  if (!(o.size_ratio >= 1.0) || !std::isfinite(o.size_ratio)) bad("size_ratio must be >= 1");
  if (!(o.small_fraction >= 0.0 && o.small_fraction <= 1.0)) bad("small_fraction must be in [0,1]");
  if (!(o.packing_fraction >= 0.0 && o.packing_fraction < 1.0)) bad("packing_fraction must be in [0,1)");
  if (!(o.vacancy >= 0.0 && o.vacancy < 0.9)) bad("vacancy must be in [0,0.9)");
  if (!(o.jitter >= 0.0 && o.jitter < 0.5)) bad("jitter must be in [0,0.5)");
  if (o.relax_sweeps < 0) bad("relax_sweeps must be >= 0");
  if (!(o.tolerance >= 0.0 && o.tolerance < 0.5)) bad("tolerance must be in [0,0.5)");
  if (o.force_levels < 0) bad("force_levels must be >= 0");
  if (!(o.aspect >= 1e-3 && o.aspect <= 1e3)) bad("aspect must be in [0.001, 1000]");
}

// Keeps n of the sites, chosen uniformly, in their original (layer) order.
std::vector<Vec3> choose_sites(std::vector<Vec3> sites, std::int64_t n, Rng& rng) {
  std::vector<std::size_t> idx(sites.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    std::size_t j = i + rng.below(idx.size() - i);
    std::swap(idx[i], idx[j]);
  }
  idx.resize(static_cast<std::size_t>(n));
  std::sort(idx.begin(), idx.end());
  std::vector<Vec3> out;
  out.reserve(idx.size());
  for (std::size_t i : idx) out.push_back(sites[i]);
  return out;
}

// Uniform-grid neighbour search over cells of side >= the largest interaction range.
class CellList {
 public:
  CellList(const Packing& p, double range) : dim_(p.dim) {
    for (int k = 0; k < 3; ++k) {
      n_[k] = (k < dim_) ? std::max<std::int64_t>(1, static_cast<std::int64_t>(p.box[k] / range)) : 1;
      side_[k] = (k < dim_) ? p.box[k] / static_cast<double>(n_[k]) : 1.0;
    }
    rebuild(p);
  }
  void rebuild(const Packing& p) {
    head_.assign(static_cast<std::size_t>(n_[0] * n_[1] * n_[2]), -1);
    next_.assign(p.particles.size(), -1);
    for (std::size_t i = p.particles.size(); i-- > 0;) {
      std::size_t c = cell_of(p.particles[i]);
      next_[i] = head_[c];
      head_[c] = static_cast<std::int64_t>(i);
    }
  }
  // Calls f(i, j) once for every unordered pair i < j in the same or adjacent cells.
  template <class F>
  void for_pairs(const Packing& p, F&& f) const {
    for (std::size_t i = 0; i < p.particles.size(); ++i) {
      std::int64_t c[3];
      coords(p.particles[i], c);
      for (std::int64_t dz = -1; dz <= 1; ++dz)
        for (std::int64_t dy = -1; dy <= 1; ++dy)
          for (std::int64_t dx = -1; dx <= 1; ++dx) {
            std::int64_t q[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
            bool inside = true;
            for (int k = 0; k < 3; ++k) inside = inside && q[k] >= 0 && q[k] < n_[k];
            if (!inside) continue;
            for (std::int64_t j = head_[static_cast<std::size_t>(q[0] + n_[0] * (q[1] + n_[1] * q[2]))];
                 j >= 0; j = next_[static_cast<std::size_t>(j)])
              if (static_cast<std::size_t>(j) > i) f(i, static_cast<std::size_t>(j));
          }
    }
  }

 private:
  void coords(const Particle& q, std::int64_t c[3]) const {
    const double pos[3] = {q.x, q.y, q.z};
    for (int k = 0; k < 3; ++k) {
      auto v = static_cast<std::int64_t>(std::floor(pos[k] / side_[k]));
      c[k] = std::clamp<std::int64_t>(v, 0, n_[k] - 1);
    }
  }
  std::size_t cell_of(const Particle& q) const {
    std::int64_t c[3];
    coords(q, c);
    return static_cast<std::size_t>(c[0] + n_[0] * (c[1] + n_[1] * c[2]));
  }

  int dim_;
  std::int64_t n_[3];
  double side_[3];
  std::vector<std::int64_t> head_, next_;
};

double distance(const Particle& a, const Particle& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                   (a.z - b.z) * (a.z - b.z));
}

void assign_radii(Packing& p, const PackingOptions& o, Rng& rng) {
  const std::size_t n = p.particles.size();
  auto n_small = static_cast<std::size_t>(std::llround(o.small_fraction * static_cast<double>(n)));
  std::vector<char> small(n, 0);
  for (std::size_t i = 0; i < n_small; ++i) small[i] = 1;
  for (std::size_t i = n; i-- > 1;) std::swap(small[i], small[rng.below(i + 1)]);
  const double q = o.size_ratio;
  const double n_s = static_cast<double>(n_small), n_l = static_cast<double>(n - n_small);
  double s;
  if (p.dim == 2) {
    const double phi = o.packing_fraction > 0 ? o.packing_fraction : 0.86;
    s = std::sqrt(phi * p.box[0] * p.box[1] / (std::numbers::pi * (n_s + n_l * q * q)));
  } else {
    const double phi = o.packing_fraction > 0 ? o.packing_fraction : 0.66;
    s = std::cbrt(phi * p.box[0] * p.box[1] * p.box[2] /
                  (4.0 / 3.0 * std::numbers::pi * (n_s + n_l * q * q * q)));
  }
  for (std::size_t i = 0; i < n; ++i) p.particles[i].radius = small[i] ? s : q * s;
}

double max_radius(const Packing& p) {
  double r = 0;
  for (const Particle& q : p.particles) r = std::max(r, q.radius);
  return r;
}

double mean_diameter(const Packing& p) {
  double s = 0;
  for (const Particle& q : p.particles) s += 2 * q.radius;
  return s / static_cast<double>(p.particles.size());
}

// Steepest descent on E = sum over overlapping pairs and walls of overlap^2 / 2. Jacobi
// updates (all forces, then all moves) so the result does not depend on loop order.
void relax(Packing& p, int sweeps) {
  if (sweeps == 0) return;
  const double rmax = max_radius(p);
  CellList cells(p, 2 * rmax);
  std::vector<Vec3> f(p.particles.size());
  const double step = 0.25, max_move = 0.05 * rmax;
  for (int s = 0; s < sweeps; ++s) {
    std::fill(f.begin(), f.end(), Vec3{0, 0, 0});
    cells.for_pairs(p, [&](std::size_t i, std::size_t j) {
      const Particle &a = p.particles[i], &b = p.particles[j];
      const double d = distance(a, b), overlap = a.radius + b.radius - d;
      if (overlap <= 0 || d == 0) return;
      const double ux = (a.x - b.x) / d, uy = (a.y - b.y) / d, uz = (a.z - b.z) / d;
      f[i].x += overlap * ux, f[i].y += overlap * uy, f[i].z += overlap * uz;
      f[j].x -= overlap * ux, f[j].y -= overlap * uy, f[j].z -= overlap * uz;
    });
    for (std::size_t i = 0; i < p.particles.size(); ++i) {
      Particle& q = p.particles[i];
      double* pos[3] = {&q.x, &q.y, &q.z};
      double* force[3] = {&f[i].x, &f[i].y, &f[i].z};
      for (int k = 0; k < p.dim; ++k) {
        *force[k] += std::max(0.0, q.radius - *pos[k]);             // lower wall
        *force[k] -= std::max(0.0, *pos[k] + q.radius - p.box[k]);  // upper wall
        const double move = std::clamp(step * *force[k], -max_move, max_move);
        *pos[k] = std::clamp(*pos[k] + move, 0.0, p.box[k]);
      }
    }
    cells.rebuild(p);
  }
}

void find_contacts(Packing& p, const PackingOptions& o, Rng& rng) {
  const double dbar = mean_diameter(p), tol = o.tolerance * dbar;
  CellList cells(p, 2 * max_radius(p) + tol);
  p.contacts.clear();
  cells.for_pairs(p, [&](std::size_t i, std::size_t j) {
    const double gap = distance(p.particles[i], p.particles[j]) -
                       (p.particles[i].radius + p.particles[j].radius);
    if (gap < tol)
      p.contacts.push_back({static_cast<std::int64_t>(i), static_cast<std::int64_t>(j), gap, 0});
  });
  std::sort(p.contacts.begin(), p.contacts.end(), [](const Contact& a, const Contact& b) {
    return a.i != b.i ? a.i < b.i : a.j < b.j;
  });
  const double height = p.box[p.dim - 1];
  for (Contact& c : p.contacts) {
    if (o.force_model == ForceModel::overlap) {
      c.force = (tol - c.gap) / dbar;
    } else {
      const Particle &a = p.particles[static_cast<std::size_t>(c.i)],
                     &b = p.particles[static_cast<std::size_t>(c.j)];
      const double up = p.dim == 2 ? (a.y + b.y) / 2 : (a.z + b.z) / 2;
      const double depth = 0.5 + (1.0 - up / height);  // heavier near the bottom
      c.force = depth * -std::log(1.0 - rng.uniform()) + 1e-6;
    }
  }
  if (o.force_levels > 0 && !p.contacts.empty()) {
    double fmax = 0;
    for (const Contact& c : p.contacts) fmax = std::max(fmax, c.force);
    const double levels = o.force_levels;
    for (Contact& c : p.contacts)
      c.force = std::clamp(std::ceil(c.force / fmax * levels), 1.0, levels);
  }
}

Packing finish(Packing p, const PackingOptions& o, Rng& rng) {
  assign_radii(p, o, rng);
  relax(p, o.relax_sweeps);
  find_contacts(p, o, rng);
  return p;
}

std::int64_t site_count(const PackingOptions& o) {
  return static_cast<std::int64_t>(
      std::ceil(static_cast<double>(o.n_particles) / (1.0 - o.vacancy)));
}

}  // namespace

Packing disk_packing_2d(const PackingOptions& o) {
  check_options(o);
  Rng rng(o.seed);
  const std::int64_t m = site_count(o);
  const double row = std::sqrt(3.0) / 2.0;
  // A box of m sites, width / height about o.aspect: ny rows of nx, rows offset by half a
  // spacing.
  const auto ny = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(std::llround(std::sqrt(static_cast<double>(m) / (row * o.aspect)))));
  const std::int64_t nx = (m + ny - 1) / ny;
  std::vector<Vec3> sites;
  for (std::int64_t j = 0; j < ny && static_cast<std::int64_t>(sites.size()) < m; ++j)
    for (std::int64_t i = 0; i < nx && static_cast<std::int64_t>(sites.size()) < m; ++i)
      sites.push_back({static_cast<double>(i) + 0.5 + 0.5 * static_cast<double>(j % 2),
                       (static_cast<double>(j) + 0.5) * row + (1.0 - row) / 2, 0.0});
  Packing p;
  p.dim = 2;
  p.box[0] = static_cast<double>(nx) + 0.5;
  p.box[1] = sites.back().y + row / 2 + (1.0 - row) / 2;
  for (const Vec3& s : choose_sites(sites, o.n_particles, rng)) {
    Particle q;
    q.x = std::clamp(s.x + o.jitter * (2 * rng.uniform() - 1), 0.0, p.box[0]);
    q.y = std::clamp(s.y + o.jitter * (2 * rng.uniform() - 1), 0.0, p.box[1]);
    p.particles.push_back(q);
  }
  return finish(std::move(p), o, rng);
}

Packing sphere_packing_3d(const PackingOptions& o) {
  check_options(o);
  Rng rng(o.seed);
  const std::int64_t m = site_count(o);
  const double a = std::sqrt(2.0);  // FCC cube side for nearest-neighbour distance 1
  const auto k = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(std::ceil(std::cbrt(static_cast<double>(m) / 4.0))));
  static constexpr double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  // Fill layer by layer (z = half cube sides) so the last, partial layer is a free top.
  std::vector<Vec3> sites;
  for (std::int64_t layer = 0; static_cast<std::int64_t>(sites.size()) < m; ++layer) {
    const std::int64_t cz = layer / 2;
    const int half = static_cast<int>(layer % 2);
    for (std::int64_t cy = 0; cy < k && static_cast<std::int64_t>(sites.size()) < m; ++cy)
      for (std::int64_t cx = 0; cx < k && static_cast<std::int64_t>(sites.size()) < m; ++cx)
        for (const auto& b : basis) {
          if ((b[2] > 0) != (half == 1)) continue;
          if (static_cast<std::int64_t>(sites.size()) >= m) break;
          sites.push_back({(static_cast<double>(cx) + b[0] + 0.25) * a,
                           (static_cast<double>(cy) + b[1] + 0.25) * a,
                           (static_cast<double>(cz) + b[2] + 0.25) * a});
        }
  }
  Packing p;
  p.dim = 3;
  p.box[0] = p.box[1] = static_cast<double>(k) * a;
  double top = 0;
  for (const Vec3& s : sites) top = std::max(top, s.z);
  p.box[2] = top + 0.25 * a;
  for (const Vec3& s : choose_sites(sites, o.n_particles, rng)) {
    Particle q;
    q.x = std::clamp(s.x + o.jitter * (2 * rng.uniform() - 1), 0.0, p.box[0]);
    q.y = std::clamp(s.y + o.jitter * (2 * rng.uniform() - 1), 0.0, p.box[1]);
    q.z = std::clamp(s.z + o.jitter * (2 * rng.uniform() - 1), 0.0, p.box[2]);
    p.particles.push_back(q);
  }
  return finish(std::move(p), o, rng);
}

topology::WeightedGraph contact_graph(const Packing& p) {
  topology::WeightedGraph g;
  g.edges.reserve(p.contacts.size());
  for (const Contact& c : p.contacts) g.edges.push_back({c.i, c.j, c.force});
  return g;
}

}  // namespace forcescape::synthetic
