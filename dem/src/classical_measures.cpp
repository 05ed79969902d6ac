// Classical DEM measures (see classical_measures.hpp; docs/dem.md, "Measures").
#include "forcescape/dem/classical_measures.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <unordered_map>

#include "forcescape/common/cancel.hpp"
#include "forcescape/common/union_find.hpp"
#include "forcescape/topology/measures.hpp"

namespace forcescape::dem {

namespace {

double particle_volume(const Particle& p, int dimension, const MeasureOptions& opt) {
  const double r = p.radius;
  if (dimension == 2 && !opt.mass_2d_as_sphere) return std::numbers::pi * r * r;
  return 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

double particle_mass(const Particle& p, int dimension, const MeasureOptions& opt) {
  if (std::isfinite(p.mass)) return p.mass;
  return opt.density * particle_volume(p, dimension, opt);
}

double mean_of(const topology::CompensatedSum& s, std::size_t n) {
  return n ? s.value() / static_cast<double>(n) : kNaN;
}

}  // namespace

std::size_t count_rattlers(const ContactNetwork& net, int k) {
  std::vector<int> deg(net.particles.size(), 0);
  for (const auto& c : net.contacts) {
    if (c.i >= 0) ++deg[static_cast<std::size_t>(c.i)];
    if (c.j >= 0) ++deg[static_cast<std::size_t>(c.j)];
  }
  return static_cast<std::size_t>(std::count_if(deg.begin(), deg.end(), [k](int d) { return d < k; }));
}

namespace {

// What one pass over the contacts sums (static_measures' first step).
struct ContactSums {
  topology::CompensatedSum sfn, sft, sratio;
  std::vector<double> ratios;  // ft/fn of the contacts with fn != 0
  std::size_t n_slide = 0, n_gg = 0, n_gw = 0;
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();  // sum of f (x) l, not yet / V
  topology::CompensatedSum pe_el;
  bool have_overlap = false;
};

// The contact sums; counts the tensile and wall contacts into m on the way.
ContactSums sum_contacts(const ContactNetwork& net, const MeasureOptions& opt, StaticMeasures& m) {
  ContactSums s;
  s.ratios.reserve(net.contacts.size());
  for (const auto& c : net.contacts) {
    s.sfn.add(c.fn_mag);
    s.sft.add(c.ft_mag);
    if (c.fn_mag != 0) {
      const double q = c.ft_mag / c.fn_mag;
      s.sratio.add(q);
      s.ratios.push_back(q);
    }
    if (c.fn_signed < 0) ++m.n_tensile;
    if (c.ft_mag >= opt.mu * c.fn_mag * (1 - opt.sliding_tolerance)) ++s.n_slide;
    if (c.wall) ++m.n_wall_contacts;
    const bool wi = c.i >= 0 && net.particles[static_cast<std::size_t>(c.i)].wall;
    const bool wj = c.j < 0 || net.particles[static_cast<std::size_t>(c.j)].wall;
    if (!wi && !wj) ++s.n_gg;
    else if (wi != wj) ++s.n_gw;
    if (c.j >= 0) {
      const Vec3 f = c.fn + c.ft;
      const Eigen::Vector3d fe(f.x, f.y, f.z), le(c.branch.x, c.branch.y, c.branch.z);
      s.sigma.noalias() += fe * le.transpose();
    }
    if (opt.kn > 0 && std::isfinite(c.overlap) && c.overlap > 0 && c.j >= 0) {
      s.have_overlap = true;
      const double x = c.overlap;
      if (opt.hertz) {
        const double di = 2 * net.particles[static_cast<std::size_t>(c.i)].radius;
        const double dj = 2 * net.particles[static_cast<std::size_t>(c.j)].radius;
        s.pe_el.add(0.4 * opt.kn * std::sqrt(di * dj / (di + dj)) * std::pow(x, 2.5));
      } else {
        s.pe_el.add(0.5 * opt.kn * x * x);
      }
    }
  }
  return s;
}

// The median of a non-empty list (reordered): the mean of the two middle values for an
// even count.
double median_in_place(std::vector<double>& v) {
  const std::size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
  double med = v[h];
  if (v.size() % 2 == 0) {
    med = 0.5 * (med + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h)));
  }
  return med;
}

// The force, friction, coordination and elastic-energy measures of the contact sums.
void contact_measures(const ContactNetwork& net, const MeasureOptions& opt, ContactSums& s,
                      StaticMeasures& m) {
  const std::size_t M = m.n_contacts, N = m.n_particles;
  m.mean_fn = mean_of(s.sfn, M);
  m.mean_ft = mean_of(s.sft, M);
  m.mean_ft_over_fn = mean_of(s.sratio, s.ratios.size());
  if (!s.ratios.empty()) m.median_ft_over_fn = median_in_place(s.ratios);
  if (opt.mu > 0 && M > 0) {
    m.sliding_fraction = static_cast<double>(s.n_slide) / static_cast<double>(M);
    if (s.n_slide < M) m.mobile_ratio = static_cast<double>(s.n_slide) / static_cast<double>(M - s.n_slide);
  }
  if (N > 0) {
    m.coordination = 2.0 * static_cast<double>(M) / static_cast<double>(N);
    m.n_rattlers = count_rattlers(net, opt.rattler_contacts);
    const double fr = static_cast<double>(m.n_rattlers) / static_cast<double>(N);
    if (fr < 1) m.c_star = m.coordination / (1 - fr);
    std::size_t n_grains = 0;
    bool any_wall = false;
    for (const auto& p : net.particles) {
      if (p.wall) any_wall = true;
      else ++n_grains;
    }
    if (any_wall && n_grains > 0)
      m.z_grains = static_cast<double>(2 * s.n_gg + s.n_gw) / static_cast<double>(n_grains);
  }
  if (s.have_overlap) m.pe_elastic = s.pe_el.value();
}

// What one pass over the particles sums: energies, kinetic stress, speeds, volume.
struct ParticleSums {
  topology::CompensatedSum ke_t, ke_r, pe_g, speed, speed2, vol;
  Eigen::Matrix3d kin = Eigen::Matrix3d::Zero();
  bool radii = true;  // every radius finite (else no volume fraction)
};

ParticleSums sum_particles(const ContactNetwork& net, const MeasureOptions& opt) {
  ParticleSums s;
  const int dim = net.dimension;
  MeasureOptions as_area = opt;  // volume fraction: disks count their area in 2D
  as_area.mass_2d_as_sphere = false;
  for (const auto& p : net.particles) {
    const double mass = particle_mass(p, dim, opt);
    const double v2 = dot(p.v, p.v);
    s.ke_t.add(0.5 * mass * v2);
    const double inertia = (dim == 2 && !opt.mass_2d_as_sphere ? 0.5 : 0.4) * mass * p.radius * p.radius;
    s.ke_r.add(0.5 * inertia * dot(p.omega, p.omega));
    s.pe_g.add(-mass * dot(opt.gravity, p.x));
    const Eigen::Vector3d ve(p.v.x, p.v.y, p.v.z);
    s.kin.noalias() += mass * ve * ve.transpose();
    const double sp = std::sqrt(v2);
    s.speed.add(sp);
    s.speed2.add(sp * sp);
    if (!std::isfinite(p.radius)) s.radii = false;
    else s.vol.add(particle_volume(p, dim, as_area));
  }
  return s;
}

// Energies; the stress, pressures and volume fraction per box volume; the speeds.
void particle_measures(const ContactNetwork& net, const ParticleSums& s, Eigen::Matrix3d sigma,
                       StaticMeasures& m) {
  const int dim = net.dimension;
  const std::size_t N = m.n_particles;
  Eigen::Matrix3d kin = s.kin;
  m.ke_trans = s.ke_t.value();
  m.ke_rot = s.ke_r.value();
  m.pe_grav = s.pe_g.value();
  const double V = net.box.volume(dim);
  if (V > 0) {
    sigma /= V;
    kin /= V;
    m.stress = {sigma(0, 0), sigma(1, 1), sigma(2, 2), 0.5 * (sigma(0, 1) + sigma(1, 0)),
                0.5 * (sigma(0, 2) + sigma(2, 0)), 0.5 * (sigma(1, 2) + sigma(2, 1))};
    m.pressure = sigma.trace() / dim;
    m.pressure_kinetic = kin.trace() / dim;
    if (s.radii) m.volume_fraction = s.vol.value() / V;
  }
  if (N > 0) {
    m.speed_mean = s.speed.value() / static_cast<double>(N);
    const double var = s.speed2.value() / static_cast<double>(N) - m.speed_mean * m.speed_mean;
    m.speed_std = std::sqrt(std::max(0.0, var));
  }
}

}  // namespace

// The contacts' sums and measures, then the particles' (docs/dem.md, "Measures").
StaticMeasures static_measures(const ContactNetwork& net, const MeasureOptions& opt) {
  StaticMeasures m;
  m.n_particles = net.particles.size();
  m.n_contacts = net.contacts.size();
  ContactSums contacts = sum_contacts(net, opt, m);
  contact_measures(net, opt, contacts, m);
  particle_measures(net, sum_particles(net, opt), contacts.sigma, m);
  return m;
}

namespace {

struct UnionFind {
  std::vector<std::int32_t> parent;
  std::vector<std::uint8_t> flags;
  explicit UnionFind(std::size_t n, std::vector<std::uint8_t> f) : parent(n), flags(std::move(f)) {
    std::iota(parent.begin(), parent.end(), 0);
  }
  std::int32_t find(std::int32_t x) { return common::find_root(parent.data(), x); }
  std::uint8_t unite(std::int32_t a, std::int32_t b) {
    a = find(a), b = find(b);
    if (a != b) {
      parent[static_cast<std::size_t>(b)] = a;
      flags[static_cast<std::size_t>(a)] |= flags[static_cast<std::size_t>(b)];
    }
    return flags[static_cast<std::size_t>(a)];
  }
};

// Largest threshold at which edges with weight >= threshold connect face 1 to face 2.
double percolation_threshold(const ContactNetwork& net, int axis, double band,
                             const std::vector<std::pair<double, std::pair<std::int32_t, std::int32_t>>>& edges_desc) {
  std::vector<std::uint8_t> f(net.particles.size(), 0);
  // Faces of the packing, not of the box: a LAMMPS box with fixed boundaries is often
  // much taller than the packing (B_shear: the top wall sits far below the box top).
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& p : net.particles) {
    const double r = std::isfinite(p.radius) ? p.radius : 0.0;
    lo = std::min(lo, p.x[axis] - r);
    hi = std::max(hi, p.x[axis] + r);
  }
  for (std::size_t k = 0; k < net.particles.size(); ++k) {
    const double x = net.particles[k].x[axis];
    const double r = std::isfinite(net.particles[k].radius) ? net.particles[k].radius : 0.0;
    if (x - r - lo <= band) f[k] |= 1;
    if (hi - x - r <= band) f[k] |= 2;
    if (f[k] == 3) return kNaN;  // box thinner than two bands: undefined
  }
  UnionFind uf(net.particles.size(), std::move(f));
  const double L = net.box.length(axis);
  std::size_t polled = 0;
  for (const auto& [w, e] : edges_desc) {
    if ((++polled & 65535u) == 0) common::poll_cancel();
    const Vec3 raw = net.particles[static_cast<std::size_t>(e.first)].x -
                     net.particles[static_cast<std::size_t>(e.second)].x;
    if (net.box.periodic[axis] && std::fabs(raw[axis]) > 0.5 * L) continue;
    if (uf.unite(e.first, e.second) == 3) return w;
  }
  return kNaN;
}

}  // namespace

DynamicMeasures dynamic_measures(const ContactNetwork& t, const ContactNetwork& next, double band) {
  DynamicMeasures d;
  const auto& a = t.contacts;
  const auto& b = next.contacts;
  std::unordered_map<std::int64_t, std::int32_t> index;
  index.reserve(t.particles.size() * 2);
  for (std::size_t k = 0; k < t.particles.size(); ++k)
    index.emplace(t.particles[k].id, static_cast<std::int32_t>(k));
  std::vector<std::pair<double, std::pair<std::int32_t, std::int32_t>>> diff;
  std::size_t broken = 0;
  topology::CompensatedSum fb;
  std::size_t ia = 0, ib = 0;
  auto add = [&](const Contact& c, Vec3 df) {
    if (c.j < 0 && c.id2 < 0) return;
    auto pi = index.find(c.id1), pj = index.find(c.id2);
    if (pi == index.end() || pj == index.end()) return;
    diff.push_back({norm(df), {pi->second, pj->second}});
  };
  while (ia < a.size() || ib < b.size()) {
    if (ib == b.size() || (ia < a.size() && pair_less(a[ia], b[ib]))) {
      ++broken;
      fb.add(a[ia].fn_mag);
      add(a[ia], a[ia].fn);
      ++ia;
    } else if (ia == a.size() || pair_less(b[ib], a[ia])) {
      add(b[ib], b[ib].fn);
      ++ib;
    } else {
      add(a[ia], b[ib].fn - a[ia].fn);
      ++ia, ++ib;
    }
  }
  if (!a.empty()) {
    d.broken_ratio = static_cast<double>(broken) / static_cast<double>(a.size());
    if (broken) d.mean_fn_broken = fb.value() / static_cast<double>(broken);
  }
  if (band <= 0) {
    for (const auto& p : t.particles)
      if (std::isfinite(p.radius)) band = std::max(band, 2 * p.radius);
  }
  std::sort(diff.begin(), diff.end(), [](const auto& x, const auto& y) {
    return x.first != y.first ? x.first > y.first : x.second < y.second;
  });
  if (band > 0 && !t.particles.empty()) {
    d.percolation_lr = percolation_threshold(t, 0, band, diff);
    d.percolation_tb = percolation_threshold(t, 1, band, diff);
  }
  return d;
}

SlabMeasures slab_measures(const ContactNetwork& net, int axis, int n_slabs) {
  SlabMeasures s;
  const auto n = static_cast<std::size_t>(std::max(1, n_slabs));
  s.n_particles.assign(n, 0);
  s.n_contacts.assign(n, 0);
  s.mean_fn.assign(n, kNaN);
  s.coordination.assign(n, kNaN);
  s.contacts.assign(n, {});
  const double lo = net.box.lo[axis], L = net.box.length(axis);
  auto slab_of = [&](double x) {
    if (net.box.periodic[axis] && L > 0) x = lo + (x - lo) - L * std::floor((x - lo) / L);
    const double u = L > 0 ? (x - lo) / L : 0;
    auto k = static_cast<std::ptrdiff_t>(std::floor(u * static_cast<double>(n)));
    return static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(k, 0, static_cast<std::ptrdiff_t>(n) - 1));
  };
  for (const auto& p : net.particles) ++s.n_particles[slab_of(p.x[axis])];
  std::vector<topology::CompensatedSum> sums(n);
  for (std::size_t k = 0; k < net.contacts.size(); ++k) {
    const Contact& c = net.contacts[k];
    const Particle& pi = net.particles[static_cast<std::size_t>(c.i)];
    const double mid = c.j >= 0 ? pi.x[axis] - 0.5 * c.branch[axis] : pi.x[axis];
    const std::size_t b = slab_of(mid);
    ++s.n_contacts[b];
    sums[b].add(c.fn_mag);
    s.contacts[b].push_back(static_cast<std::uint32_t>(k));
  }
  for (std::size_t b = 0; b < n; ++b) {
    if (s.n_contacts[b]) s.mean_fn[b] = sums[b].value() / static_cast<double>(s.n_contacts[b]);
    if (s.n_particles[b])
      s.coordination[b] = 2.0 * static_cast<double>(s.n_contacts[b]) / static_cast<double>(s.n_particles[b]);
  }
  return s;
}

}  // namespace forcescape::dem
