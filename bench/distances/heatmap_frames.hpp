#pragma once
// The frames file of the heat-map benchmarks, one owner for its format: written by
// `bench_distances heatmap` (--save-frames keeps it), read by bench_heatmap_run (also
// built against an older tree's headers as bench_heatmap_anchor: only Diagram::points
// and PersistencePoint's dim, birth, death are used here) and bench_heatmap_pairs.
//
//   n_frames
//   n_points            (per frame, then n_points lines)
//   dim birth death     (%.17g: read back to the same doubles)
#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "forcescape/topology/diagram.hpp"

namespace forcescape::bench {

// The points of dimension `dim` of each frame; returns the range of their counts.
inline std::pair<std::size_t, std::size_t> write_heatmap_frames(const std::string& path,
                                                                const std::vector<topology::Diagram>& frames,
                                                                int dim) {
  std::ofstream f(path);
  f << frames.size() << '\n';
  char buf[80];
  std::size_t lo = ~std::size_t{0}, hi = 0;
  for (const auto& d : frames) {
    std::size_t m = 0;
    for (const auto& p : d.points) m += p.dim == dim;
    f << m << '\n';
    lo = std::min(lo, m);
    hi = std::max(hi, m);
    for (const auto& p : d.points)
      if (p.dim == dim) {
        std::snprintf(buf, sizeof buf, "%d %.17g %.17g\n", p.dim, p.birth, p.death);
        f << buf;
      }
  }
  return {lo, hi};
}

// False when the file cannot be read whole.
inline bool read_heatmap_frames(const std::string& path, std::vector<topology::Diagram>& frames) {
  std::ifstream in(path);
  std::size_t n = 0;
  in >> n;
  frames.assign(n, topology::Diagram{});
  for (auto& f : frames) {
    std::size_t m = 0;
    in >> m;
    f.points.resize(m);
    for (auto& p : f.points) in >> p.dim >> p.birth >> p.death;
  }
  return static_cast<bool>(in);
}

}  // namespace forcescape::bench
