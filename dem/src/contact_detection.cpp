// Contacts from geometry (see contact_detection.hpp). The only file of forcescape_dem
// that includes CGAL: a kd-tree (Search_traits_3 with the particle index attached) and
// fuzzy-sphere range queries. Periodic directions get ghost images of the particles
// within one search radius of a face, so neighbours across the boundary are found;
// the branch vector then uses the minimum image.
#include "forcescape/dem/contact_detection.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <tuple>

#include "forcescape/common/cancel.hpp"

#if defined(FORCESCAPE_HAVE_CGAL)
#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>
#endif

namespace forcescape::dem {

namespace {

double mass_of(const Particle& p, double density) {
  if (std::isfinite(p.mass)) return p.mass;
  return density * 4.0 / 3.0 * std::numbers::pi * p.radius * p.radius * p.radius;
}

// All candidate pairs (i < j) whose centres are closer than r_i + r_j + skin.
template <class Emit>
void neighbour_pairs(const ContactNetwork& net, double rmax, double skin, Emit&& emit) {
  const auto n = net.particles.size();
  const double reach = 2 * rmax + skin;
#if defined(FORCESCAPE_HAVE_CGAL)
  using K = CGAL::Simple_cartesian<double>;
  using Point = K::Point_3;
  using Entry = std::tuple<Point, std::size_t>;
  using Traits = CGAL::Search_traits_adapter<Entry, CGAL::Nth_of_tuple_property_map<0, Entry>,
                                             CGAL::Search_traits_3<K>>;
  using Tree = CGAL::Kd_tree<Traits>;
  using Sphere = CGAL::Fuzzy_sphere<Traits>;
  std::vector<Entry> pts;
  pts.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 x = net.particles[k].x;
    // Ghost images: every combination of shifts in the periodic directions where the
    // particle lies within `reach` of a face.
    int lo[3], hi[3];
    for (int d = 0; d < 3; ++d) {
      lo[d] = hi[d] = 0;
      if (!net.box.periodic[d]) continue;
      if (x[d] - net.box.lo[d] < reach) hi[d] = 1;
      if (net.box.hi[d] - x[d] < reach) lo[d] = -1;
    }
    for (int a = lo[0]; a <= hi[0]; ++a)
      for (int b = lo[1]; b <= hi[1]; ++b)
        for (int c = lo[2]; c <= hi[2]; ++c)
          pts.emplace_back(Point(x.x + a * net.box.length(0), x.y + b * net.box.length(1),
                                 x.z + c * net.box.length(2)),
                           k);
  }
  Tree tree(pts.begin(), pts.end());
  std::vector<Entry> found;
  std::vector<std::size_t> seen(n, static_cast<std::size_t>(-1));
  for (std::size_t i = 0; i < n; ++i) {
    if ((i & 1023) == 1023) common::poll_cancel();  // 1024 kd-tree searches between polls
    const Particle& p = net.particles[i];
    found.clear();
    tree.search(std::back_inserter(found), Sphere(Point(p.x.x, p.x.y, p.x.z), p.radius + rmax + skin, 0.0));
    for (const auto& e : found) {
      const std::size_t j = std::get<1>(e);
      if (j <= i || seen[j] == i) continue;
      seen[j] = i;
      emit(i, j);
    }
  }
#else
  // Without CGAL: all pairs (small systems only).
  (void)reach;
  for (std::size_t i = 0; i < n; ++i) {
    if ((i & 255) == 255) common::poll_cancel();
    for (std::size_t j = i + 1; j < n; ++j) emit(i, j);
  }
#endif
}

}  // namespace

void detect_contacts(ContactNetwork& net, const DetectOptions& opt) {
  double rmax = 0;
  for (const auto& p : net.particles) {
    if (!(std::isfinite(p.radius) && p.radius >= 0))
      throw std::invalid_argument("contact detection needs a finite radius for every particle (atom id " +
                                  std::to_string(p.id) + ")");
    rmax = std::max(rmax, p.radius);
  }
  net.contacts.clear();
  neighbour_pairs(net, rmax, opt.skin, [&](std::size_t a, std::size_t b) {
    const Particle& pa = net.particles[a];
    const Particle& pb = net.particles[b];
    const bool swap = pa.id > pb.id;
    const Particle& pi = swap ? pb : pa;
    const Particle& pj = swap ? pa : pb;
    const Vec3 l = net.box.minimum_image(pi.x - pj.x);
    const double dist = norm(l);
    const double x = pi.radius + pj.radius - dist;
    if (!(x > -opt.skin) || !(dist > 0)) return;
    Contact c;
    c.id1 = pi.id;
    c.id2 = pj.id;
    c.i = static_cast<std::int32_t>(swap ? b : a);
    c.j = static_cast<std::int32_t>(swap ? a : b);
    c.branch = l;
    c.overlap = x;
    c.wall = pi.wall || pj.wall;
    if (x > 0) {
      const Vec3 n = (1 / dist) * l;
      const double mi = mass_of(pi, opt.density), mj = mass_of(pj, opt.density);
      const double m = mi * mj / (mi + mj);
      const double vn = dot(pi.v - pj.v, n);
      double f = opt.kn * x - opt.gamma_n * m * vn;
      if (opt.model == ForceModel::hertz) {
        const double di = 2 * pi.radius, dj = 2 * pj.radius;
        f *= std::sqrt(di * dj / (di + dj)) * std::sqrt(x);
      }
      c.fn_signed = f;
      c.fn_mag = std::fabs(f);
      c.fn = f * n;
    }
    net.contacts.push_back(c);
  });
  std::sort(net.contacts.begin(), net.contacts.end(), pair_less);
  net.duplicate_rows = 0;
}

}  // namespace forcescape::dem
