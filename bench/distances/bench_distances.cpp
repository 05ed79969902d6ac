// Benchmark of the diagram distances (issue 3): POT exact (as gudhi.wasserstein does it,
// through /usr/bin/python3), Hera at a guaranteed relative error, and forcescape exact and
// approximate, on the same diagram pairs in the same run. Every measurement runs in its
// own process (this binary re-invoked with "one ...") so that peak memory is its own.
//
//   bench_distances [--sizes 100,1000,10000,50000] [--q 2] [--eps 0.01] [--kinds frames,random]
//                   [--pot-max 10000] [--hera-max 50000] [--seed 1] [--timeout 1800]
//
// Pair kinds: "frames" = dim-0 superlevel cubical diagrams of two consecutive synthetic
// frames (a smoothed random field and the same field after a small change: most
// generators shared, a few born or gone), "perturbed" = a random diagram and a copy with
// every point moved by <= 1e-3 and 2% replaced, "random" = two independent diagrams.
#include <sys/resource.h>

#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "distance_test_util.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "forcescape/topology/wasserstein.hpp"
#include "hera_oracle.hpp"

namespace ft = forcescape::topology;
using fstest::Diagram;

namespace {

std::pair<Diagram, Diagram> make_pair_of(const std::string& kind, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  if (kind == "random") return {fstest::random_diagram(rng, n), fstest::random_diagram(rng, n)};
  if (kind == "perturbed") {
    auto a = fstest::random_diagram(rng, n);
    return {a, fstest::next_frame(rng, a, 1e-3, 0.02)};
  }
  // frames: side chosen so that dim 0 has about n points (about side^2 / 57 maxima)
  const int side = std::max(8, static_cast<int>(std::lround(std::sqrt(57.0 * static_cast<double>(n)))));
  const auto [f0, f1] = fstest::frame_pair(rng, side, 0.05);
  ft::CubicalOptions o;
  o.dims = ft::DimSet{0};
  auto d0 = ft::cubical_persistence(ft::GridView<float>{f0.data(), side, side, 1}, o);
  auto d1 = ft::cubical_persistence(ft::GridView<float>{f1.data(), side, side, 1}, o);
  return {d0, d1};
}

// CPU time of this process: the machine the table was made on is shared, wall time is
// not reproducible there (all solvers here are single-threaded).
double now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

long peak_kb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

fstest::HeraPoints hera_pts(const Diagram& d) {
  fstest::HeraPoints v;
  for (const auto& p : d.points)
    if (p.dim == 0) v.emplace_back(p.birth, p.death);
  return v;
}

// "one SOLVER KIND N SEED Q EPS": prints "seconds value lower upper peak_kb points".
int one(int argc, char** argv) {
  if (argc < 8) return 2;
  const std::string solver = argv[2], kind = argv[3];
  const std::size_t n = std::strtoull(argv[4], nullptr, 10);
  const std::uint64_t seed = std::strtoull(argv[5], nullptr, 10);
  const double q = std::strtod(argv[6], nullptr), eps = std::strtod(argv[7], nullptr);
  auto [a, b] = make_pair_of(kind, n, seed);
  double t0 = now(), v = 0, lo = 0, hi = 0;
  if (solver == "hera") {
    const auto A = hera_pts(a), B = hera_pts(b);
    t0 = now();
    v = std::isinf(q) ? fstest::hera_bottleneck_approx(A, B, eps) : fstest::hera_wasserstein(A, B, q, eps);
    lo = v / (1 + eps);
    hi = v;
  } else if (solver == "dump") {  // pair file for POT
    std::ofstream f(argv[8]);
    f << q << ' ' << a.count(0) << ' ' << b.count(0) << '\n';
    char buf[64];
    for (const auto* d : {&a, &b})
      for (const auto& p : d->points)
        if (p.dim == 0) {
          std::snprintf(buf, sizeof buf, "%.17g %.17g\n", p.birth, p.death);
          f << buf;
        }
    return 0;
  } else {
    ft::WassersteinOptions o;
    o.q = q;
    o.rel_error = solver == "exact" ? 0 : eps;
    t0 = now();
    const auto r = ft::wasserstein(a, b, 0, o);
    v = r.value, lo = r.lower, hi = r.upper;
    const auto st = ft::last_wasserstein_stats();
    std::fprintf(stderr, "stats: distinct %zu/%zu, edges %zu, rounds %zu, searches %zu, settled %zu\n",
                 st.points_a, st.points_b, st.edges, st.rounds, st.searches, st.settled);
  }
  const double t = now() - t0;
  std::printf("%.6f %.17g %.17g %.17g %ld %zu %zu\n", t, v, lo, hi, peak_kb(), a.count(0), b.count(0));
  return 0;
}

long g_timeout = 1800;  // seconds of wall time per measurement

struct Meas {
  bool ok = false;
  double t = 0, v = 0, lo = 0, hi = 0;
  long kb = 0;
  std::size_t na = 0, nb = 0;
};

Meas run_self(const char* self, const std::string& args) {
  Meas m;
  // a measurement that takes longer than this (wall) is reported as "-"
  const std::string cmd = "timeout " + std::to_string(g_timeout) + " " + std::string(self) + " one " + args;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return m;
  char line[512] = {0};
  if (std::fgets(line, sizeof line, p))
    m.ok = std::sscanf(line, "%lf %lf %lf %lf %ld %zu %zu", &m.t, &m.v, &m.lo, &m.hi, &m.kb, &m.na, &m.nb) == 7;
  pclose(p);
  return m;
}

Meas run_pot(const std::string& file) {
  Meas m;
  const std::string cmd = "timeout " + std::to_string(g_timeout) + " " + std::string(FORCESCAPE_PYTHON) +
                          " " + FORCESCAPE_POT_SCRIPT + " " + file;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return m;
  char line[512] = {0};
  int conv = 0;
  if (std::fgets(line, sizeof line, p))
    m.ok = std::sscanf(line, "%lf %lf %ld %d", &m.t, &m.v, &m.kb, &conv) == 4 && conv == 1;
  pclose(p);
  return m;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  std::string t;
  while (std::getline(ss, t, ',')) v.push_back(t);
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "one") return one(argc, argv);
  std::string sizes = "100,1000,10000,50000", kinds = "frames,perturbed,random";
  double q = 2, eps = 0.01;
  std::size_t pot_max = 10000, hera_max = 50000;
  std::uint64_t seed = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--sizes") sizes = v;
    else if (k == "--kinds") kinds = v;
    else if (k == "--q") q = v == "inf" ? INFINITY : std::strtod(v.c_str(), nullptr);
    else if (k == "--eps") eps = std::strtod(v.c_str(), nullptr);
    else if (k == "--pot-max") pot_max = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--hera-max") hera_max = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--seed") seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--timeout") g_timeout = std::strtol(v.c_str(), nullptr, 10);
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  const auto tmp = std::filesystem::temp_directory_path() / ("fs_bench_dist_" + std::to_string(seed));
  std::filesystem::create_directories(tmp);
  std::printf("q = %g, approximate modes at relative error %g; times in CPU seconds, memory = peak RSS (MB)\n", q, eps);
  std::printf("| kind | n (A/B) | POT exact s | POT MB | fs exact s | fs MB | POT/fs | Hera %g s | Hera MB | fs %g s | Hera/fs | fs approx err | Hera err | exact-vs-POT rel |\n", eps, eps);
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& kind : split(kinds)) {
    for (const auto& ns : split(sizes)) {
      const std::size_t n = std::strtoull(ns.c_str(), nullptr, 10);
      char args[256];
      auto fmt = [&](const char* solver) {
        std::snprintf(args, sizeof args, "%s %s %zu %llu %.17g %.17g", solver, kind.c_str(), n,
                      static_cast<unsigned long long>(seed), q, eps);
        return std::string(args);
      };
      const Meas ex = run_self(argv[0], fmt("exact"));
      const Meas ap = run_self(argv[0], fmt("approx"));
      Meas he, po;
      if (n <= hera_max) he = run_self(argv[0], fmt("hera"));
      if (n <= pot_max && !std::isinf(q)) {
        const auto file = (tmp / ("pair_" + kind + "_" + ns + ".txt")).string();
        run_self(argv[0], fmt("dump") + " " + file);
        po = run_pot(file);
      }
      auto cell = [](bool ok, double x, const char* f) {
        char b[64];
        if (!ok) return std::string("-");
        std::snprintf(b, sizeof b, f, x);
        return std::string(b);
      };
      const double exv = ex.v;
      std::printf("| %s | %zu/%zu | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", kind.c_str(),
                  ex.na, ex.nb, cell(po.ok, po.t, "%.3f").c_str(), cell(po.ok, static_cast<double>(po.kb) / 1024.0, "%.0f").c_str(),
                  cell(ex.ok, ex.t, "%.4f").c_str(), cell(ex.ok, static_cast<double>(ex.kb) / 1024.0, "%.0f").c_str(),
                  cell(po.ok && ex.ok, po.t / ex.t, "%.0fx").c_str(), cell(he.ok, he.t, "%.3f").c_str(),
                  cell(he.ok, static_cast<double>(he.kb) / 1024.0, "%.0f").c_str(), cell(ap.ok, ap.t, "%.4f").c_str(),
                  cell(he.ok && ap.ok, he.t / ap.t, "%.0fx").c_str(),
                  cell(ap.ok && ex.ok, exv > 0 ? ap.v / exv - 1 : 0, "%.2e").c_str(),
                  cell(he.ok && ex.ok, exv > 0 ? he.v / exv - 1 : 0, "%.2e").c_str(),
                  cell(po.ok && ex.ok, fstest::rel_diff(po.v, exv), "%.1e").c_str());
      std::fflush(stdout);
    }
  }
  std::filesystem::remove_all(tmp);
  return 0;
}
