// Where a heat map's time goes, pair by pair (issue 13.4): the rows of distance_matrix
// (detail::plan_matrix / solve_row, the same warm-started solves) on one thread, each pair
// timed in thread CPU time with its solver statistics, exact and at REL_ERROR, grouped by
// the blocks of frames of `bench_distances heatmap` (frame t belongs to block B t / n,
// B = --blocks). Also checks that every approximate pair brackets the exact value, and
// simulates skipping pairs by the triangle inequality along the rows (see
// docs/distances.md, "Not done").
//
//   bench_heatmap_pairs FRAMES.txt [--dim 1] [--q 2] [--eps 0.01] [--blocks 6] [--rows-every 1]
//
// FRAMES.txt as for bench_heatmap_run (`bench_distances heatmap --save-frames FILE`).
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "forcescape/topology/distance_series.hpp"
#include "heatmap_frames.hpp"
#include "wasserstein_detail.hpp"
#include "../common/measure.hpp"

namespace ft = forcescape::topology;
namespace fd = forcescape::topology::detail;

namespace {
double thread_cpu() { return forcescape::bench::thread_cpu_seconds(); }  // bench/common/measure.hpp

struct PairRun {
  double cpu = 0;
  ft::DistanceResult r;
  ft::WassersteinStats st;
  bool bracketed = false;  // certified without a solve (approximate rows)
};

// Every pair (i, j), i < j, row by row (rows-every: every k-th row only).
std::map<std::pair<std::size_t, std::size_t>, PairRun> run(const fd::MatrixPlan& plan,
                                                           const ft::WassersteinOptions& o,
                                                           std::size_t rows_every) {
  std::map<std::pair<std::size_t, std::size_t>, PairRun> out;
  const std::size_t n = plan.prep.size();
  for (std::size_t i = 0; i + 1 < n; i += rows_every) {
    double t0 = thread_cpu();
    std::size_t nb = fd::bracket_stats().bracketed;
    fd::solve_row(plan, i, o, [&](std::size_t j, const ft::DistanceResult& r) {
      const double t1 = thread_cpu();
      const std::size_t b = fd::bracket_stats().bracketed;
      out[{i, j}] = PairRun{t1 - t0, r, ft::last_wasserstein_stats(), b != nb};
      nb = b;
      t0 = t1;
    });
  }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FRAMES.txt [--dim 1] [--q 2] [--eps 0.01] [--blocks 6] [--rows-every 1]\n",
                 argv[0]);
    return 2;
  }
  int dim = 1;
  double q = 2, eps = 0.01;
  std::size_t blocks = 6, rows_every = 1;
  for (int k = 2; k + 1 < argc; k += 2) {
    const std::string key = argv[k];
    const char* v = argv[k + 1];
    if (key == "--dim") dim = std::atoi(v);
    else if (key == "--q") q = std::strtod(v, nullptr);
    else if (key == "--eps") eps = std::strtod(v, nullptr);
    else if (key == "--blocks") blocks = static_cast<std::size_t>(std::atoi(v));
    else if (key == "--rows-every") rows_every = static_cast<std::size_t>(std::max(1, std::atoi(v)));
    else {
      std::fprintf(stderr, "unknown option %s\n", key.c_str());
      return 2;
    }
  }
  std::vector<ft::Diagram> frames;
  const bool read = forcescape::bench::read_heatmap_frames(argv[1], frames);
  const std::size_t n = frames.size();
  if (!read || n < 2 || blocks < 1) {
    std::fprintf(stderr, "%s: cannot read the frames\n", argv[1]);
    return 1;
  }
  ft::WassersteinOptions ox, oa;
  ox.q = oa.q = q;
  oa.rel_error = eps;
  // The plans: approximate rows also solve the consecutive pairs (each row's first pair)
  // in plan_matrix, timed here (plan CPU) and not in the pairs.
  double t0 = thread_cpu();
  const auto plan = fd::plan_matrix(frames, dim, ox, 1);
  const double plan_x = thread_cpu() - t0;
  t0 = thread_cpu();
  const auto plan_a = fd::plan_matrix(frames, dim, oa, 1);
  const double plan_a_cpu = thread_cpu() - t0;
  const auto ex = run(plan, ox, rows_every);
  const auto ap = run(plan_a, oa, rows_every);

  struct Group {
    std::size_t pairs = 0, rounds_x = 0, rounds_a = 0, searches_x = 0, searches_a = 0, points = 0;
    std::size_t bracketed = 0, settled_x = 0;
    double cpu_x = 0, cpu_a = 0, cpu_bracketed = 0;
  };
  std::map<std::pair<std::size_t, std::size_t>, Group> groups;
  Group all;
  std::size_t uncertified = 0;
  double worst_over = 0, worst_under = 0;
  for (const auto& [ij, x] : ex) {
    const auto& a = ap.at(ij);
    const double e = x.r.value;
    if (!(a.r.lower <= e * (1 + 1e-12) && e <= a.r.upper * (1 + 1e-12) &&
          a.r.upper <= (1 + eps) * a.r.lower * (1 + 1e-12)))
      ++uncertified;
    if (e > 0) {
      worst_over = std::max(worst_over, a.r.value / e - 1);
      worst_under = std::max(worst_under, 1 - a.r.lower / e);
    }
    for (Group* g : {&groups[{ij.first * blocks / n, ij.second * blocks / n}], &all}) {
      ++g->pairs;
      g->cpu_x += x.cpu;
      g->cpu_a += a.cpu;
      g->rounds_x += x.st.rounds;
      g->rounds_a += a.st.rounds;
      g->searches_x += x.st.searches;
      g->searches_a += a.st.searches;
      g->settled_x += x.st.settled;
      g->points += x.st.points_a + x.st.points_b;
      if (a.bracketed) {
        ++g->bracketed;
        g->cpu_bracketed += a.cpu;
      }
    }
  }
  std::printf("%zu frames, dim %d, q = %g, rel_error %g, rows every %zu: %zu pairs, one thread, thread CPU time\n",
              n, dim, q, eps, rows_every, all.pairs);
  std::printf("| blocks | pairs | points a pair | exact ms/pair | %g ms/pair | exact/%g | rounds exact / %g | searches exact / %g | settled a search (exact) | bracketed (ms each) |\n",
              eps, eps, eps, eps);
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  auto row = [&](const char* name, const Group& g) {
    const double p = static_cast<double>(std::max<std::size_t>(1, g.pairs));
    std::printf("| %s | %zu | %.0f | %.3f | %.3f | %.2fx | %.2f / %.2f | %.0f / %.0f | %.0f | %zu (%.3f) |\n", name, g.pairs,
                static_cast<double>(g.points) / p, 1e3 * g.cpu_x / p, 1e3 * g.cpu_a / p,
                g.cpu_a > 0 ? g.cpu_x / g.cpu_a : 0.0, static_cast<double>(g.rounds_x) / p,
                static_cast<double>(g.rounds_a) / p, static_cast<double>(g.searches_x) / p,
                static_cast<double>(g.searches_a) / p,
                g.searches_x ? static_cast<double>(g.settled_x) / static_cast<double>(g.searches_x) : 0.0, g.bracketed,
                g.bracketed ? 1e3 * g.cpu_bracketed / static_cast<double>(g.bracketed) : 0.0);
  };
  for (const auto& [b, g] : groups) {
    char name[32];
    std::snprintf(name, sizeof name, "%zu-%zu", b.first, b.second);
    row(name, g);
  }
  row("all", all);
  std::printf("plan_matrix: exact %.3f s, %g %.3f s (its consecutive pairs solved there: not in the pair times)\n",
              plan_x, eps, plan_a_cpu);
  std::printf("exact %.3f s, %g %.3f s (%.2fx); approximate pairs not bracketing the exact value: %zu; "
              "value over exact <= %.2e, lower under exact <= %.2e\n",
              all.cpu_x, eps, all.cpu_a, all.cpu_a > 0 ? all.cpu_x / all.cpu_a : 0.0, uncertified,
              worst_over, worst_under);

  // Triangle-inequality skipping along the rows (simulated on the approximate run): pair
  // (i, j) is certified without a solve when [L(i,j-1) - U(j-1,j), U(i,j-1) + U(j-1,j)]
  // meets the relative error; the consecutive pairs (j-1, j) are computed first.
  if (rows_every == 1) {
    std::size_t skipped = 0;
    double saved = 0;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      double lo = 0, hi = 0;
      for (std::size_t j = i + 1; j < n; ++j) {
        const auto& a = ap.at({i, j});
        if (j > i + 1) {
          const double d = ap.at({j - 1, j}).r.upper;
          const double l = std::max(0.0, lo - d), h = hi + d;
          if (h <= (1 + eps) * l) {
            ++skipped;
            saved += a.cpu;
            lo = l;
            hi = h;
            continue;
          }
        }
        lo = a.r.lower;
        hi = a.r.upper;
      }
    }
    std::printf("triangle skipping along the rows at %g: %zu of %zu pairs certified without a solve, "
                "%.3f of %.3f s (%.1f%%) saved\n",
                eps, skipped, all.pairs, saved, all.cpu_a, all.cpu_a > 0 ? 100 * saved / all.cpu_a : 0.0);
  }
  return uncertified == 0 ? 0 : 1;
}
