// One heat map (distance_matrix) over diagrams read from a file, timed; built twice by
// bench/distances/CMakeLists.txt: against this tree (bench_heatmap_run) and, with
// -DFORCESCAPE_BASELINE_DIR=<worktree of an older commit, built>, against that commit's
// public headers and library (bench_heatmap_anchor). Only the public API that both have.
//
//   bench_heatmap_run FRAMES.txt DIM Q REL_ERROR THREADS OUT.bin
//
// FRAMES.txt: heatmap_frames.hpp ("n_frames", then per frame "n_points" and its lines).
// Prints "cpu_s wall_s pairs" (CPU = user+sys of the process, all threads); OUT.bin gets
// the n*n (value, lower, upper) doubles, row-major.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "forcescape/topology/distance_series.hpp"
#include "heatmap_frames.hpp"
#include "../common/measure.hpp"

namespace ft = forcescape::topology;

namespace {
double cpu_seconds() { return forcescape::bench::cpu_seconds(forcescape::bench::rusage_of(RUSAGE_SELF)); }  // measure.hpp
}  // namespace

int main(int argc, char** argv) {
  if (argc != 7) {
    std::fprintf(stderr, "usage: %s FRAMES.txt DIM Q REL_ERROR THREADS OUT.bin\n", argv[0]);
    return 2;
  }
  std::vector<ft::Diagram> frames;
  if (!forcescape::bench::read_heatmap_frames(argv[1], frames)) {
    std::fprintf(stderr, "%s: cannot read the frames\n", argv[1]);
    return 1;
  }
  ft::WassersteinOptions o;
  o.q = std::strtod(argv[3], nullptr);
  o.rel_error = std::strtod(argv[4], nullptr);
  const int dim = std::atoi(argv[2]);
  const unsigned threads = static_cast<unsigned>(std::atoi(argv[5]));
  const double c0 = cpu_seconds();
  const auto w0 = std::chrono::steady_clock::now();
  const auto m = ft::distance_matrix(frames, dim, o, {}, threads);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const double cpu = cpu_seconds() - c0;
  std::FILE* out = std::fopen(argv[6], "wb");
  if (!out) return 1;
  for (const auto& r : m.values) {
    const double v[3] = {r.value, r.lower, r.upper};
    std::fwrite(v, sizeof v, 1, out);
  }
  std::fclose(out);
  const std::size_t n = frames.size();
  std::printf("%.4f %.4f %zu\n", cpu, wall, n * (n - 1) / 2);
  return 0;
}
