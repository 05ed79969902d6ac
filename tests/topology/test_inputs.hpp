// Seeded random inputs for the topology tests: grids with heavy ties and graphs with
// ties, several components and isolated edges. std::mt19937_64 is fully specified by
// the standard; the helpers below avoid the implementation-defined distributions, so a
// seed names the same input everywhere.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "forcescape/topology/weighted_graph.hpp"

namespace forcescape::testinputs {

class Rand {
 public:
  explicit Rand(std::uint64_t seed) : g_(seed) {}
  std::uint64_t below(std::uint64_t n) { return g_() % n; }
  std::int64_t range(std::int64_t lo, std::int64_t hi) {  // inclusive
    return lo + static_cast<std::int64_t>(below(static_cast<std::uint64_t>(hi - lo + 1)));
  }
  double uniform() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  bool coin(double p) { return uniform() < p; }
  template <class T>
  void shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i-- > 1;) std::swap(v[i], v[below(i + 1)]);
  }

 private:
  std::mt19937_64 g_;
};

// Grey levels to draw from: a few (heavy ties) or many.
// Integral levels are capped at the number of integers in [lo, hi) (no endless draw).
inline std::vector<double> level_set(Rand& r, int n_levels, double lo, double hi, bool integral) {
  if (integral)
    n_levels = static_cast<int>(std::min<double>(n_levels, std::max(1.0, std::floor(hi) - std::ceil(lo))));
  std::set<double> s;
  while (static_cast<int>(s.size()) < n_levels) {
    double v = lo + (hi - lo) * r.uniform();
    if (integral) v = std::floor(v);
    s.insert(v);
  }
  return {s.begin(), s.end()};
}

// n values drawn from `levels`, with spatially smooth blobs (so classes live long) mixed
// with salt noise (so there are many short ones).
inline std::vector<double> random_grid(Rand& r, std::int64_t nx, std::int64_t ny, std::int64_t nz,
                                       const std::vector<double>& levels) {
  std::vector<double> f(static_cast<std::size_t>(nx * ny * nz));
  const int mode = static_cast<int>(r.below(3));
  const double cx = r.uniform() * static_cast<double>(nx), cy = r.uniform() * static_cast<double>(ny),
               cz = r.uniform() * static_cast<double>(nz);
  const double freq = 0.3 + 1.5 * r.uniform();
  for (std::int64_t z = 0; z < nz; ++z)
    for (std::int64_t y = 0; y < ny; ++y)
      for (std::int64_t x = 0; x < nx; ++x) {
        std::size_t li;
        if (mode == 0 || r.coin(0.25)) {
          li = r.below(levels.size());  // white noise
        } else {
          const double s = std::sin(freq * (static_cast<double>(x) - cx)) *
                               std::cos(freq * (static_cast<double>(y) - cy)) +
                           0.5 * std::sin(freq * (static_cast<double>(z) - cz));
          const double t = std::clamp((s + 1.5) / 3.0, 0.0, 0.999999);
          li = static_cast<std::size_t>(t * static_cast<double>(levels.size()));
        }
        f[static_cast<std::size_t>(x + nx * (y + ny * z))] = levels[li];
      }
  return f;
}

// A random graph: `components` clusters of random size, each a random geometric-like
// graph with many triangles, plus some isolated edges; weights from `levels` (ties)
// or continuous. Vertex ids are sparse (not dense) to exercise id handling.
inline topology::WeightedGraph random_graph(Rand& r, int components, int max_size,
                                            const std::vector<double>& levels, double p_edge) {
  topology::WeightedGraph g;
  std::set<std::pair<std::int64_t, std::int64_t>> seen;
  std::int64_t next_id = static_cast<std::int64_t>(r.below(5));
  auto weight = [&]() { return levels[r.below(levels.size())]; };
  for (int c = 0; c < components; ++c) {
    const auto n = r.range(1, max_size);
    std::vector<std::int64_t> ids(static_cast<std::size_t>(n));
    for (auto& id : ids) id = (next_id += r.range(1, 3));
    // points on a line with neighbours within a window: many triangles and some K4s
    const std::int64_t window = r.range(2, 4);
    for (std::int64_t i = 0; i < n; ++i)
      for (std::int64_t j = i + 1; j < n && j <= i + window; ++j)
        if (r.coin(p_edge)) {
          auto key = std::minmax(ids[static_cast<std::size_t>(i)], ids[static_cast<std::size_t>(j)]);
          if (seen.insert(key).second)
            g.edges.push_back({ids[static_cast<std::size_t>(i)], ids[static_cast<std::size_t>(j)], weight()});
        }
  }
  const auto isolated = r.range(0, 3);
  for (std::int64_t k = 0; k < isolated; ++k) {
    const std::int64_t a = (next_id += 2), b = (next_id += 1);
    if (r.coin(0.5)) g.edges.push_back({b, a, weight()});
    else g.edges.push_back({a, b, weight()});
  }
  r.shuffle(g.edges);
  return g;
}

}  // namespace forcescape::testinputs
