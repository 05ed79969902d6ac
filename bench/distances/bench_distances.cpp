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
#include <unistd.h>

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
#include "forcescape/dem/contact_network.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/lammps_import.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "forcescape/topology/wasserstein.hpp"
#include "heatmap_frames.hpp"
#include "hera_oracle.hpp"
#include "../common/measure.hpp"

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
// not reproducible there (all solvers here are single-threaded). bench/common/measure.hpp.
double now() { return forcescape::bench::process_cpu_seconds(); }
long peak_kb() { return forcescape::bench::rusage_of(RUSAGE_SELF).ru_maxrss; }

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

// ---------------------------------------------------------------- heat map
// The 100-frame dim-1 W2 heat map of a LIGGGHTS run like A_mu0p1 (issue 13.4). The
// sample in DATA has 8 frames of the run; frames 1..6 (the jammed ones: 384-613 dim-1
// points) are the bases, and frame t = 0..F-1 is base 1 + 6t/F with every contact force
// multiplied by exp(sigma (t - t_k) g_e), g_e ~ N(0, 1) fixed per contact (seed 1),
// sigma = 0.02, t_k the middle of base k's block: each block drifts smoothly, and the
// blocks differ as the run's stages do. (The real run has gas and unjammed frames too,
// whose diagrams are empty or tiny: this input is the hard part of it.)
std::vector<Diagram> heatmap_frames(const std::string& data, int nframes, int dim) {
  const std::string base = data + "/A_mu0p1/A_mu0p1";
  namespace fd = forcescape::dem;
  fd::DumpPairReader reader(base + "_particles.dump", base + "_contacts.dump",
                            fd::ColumnMap::parse("id1=1,id2=2,fnx=7,fny=8,fnz=9,ftx=10,fty=11,ftz=12"));
  std::vector<ft::WeightedGraph> graphs;
  fd::ContactNetwork net;
  while (reader.next(net)) {
    ft::WeightedGraph g;
    fd::graph_view(net, fd::GraphViewOptions{}, g);
    graphs.push_back(std::move(g));
  }
  if (graphs.size() < 7) throw std::runtime_error(base + ": fewer than 7 frames");
  std::mt19937_64 rng(1);
  std::normal_distribution<double> gauss;
  std::vector<std::vector<double>> g(graphs.size());
  for (std::size_t k = 0; k < graphs.size(); ++k)
    for (std::size_t e = 0; e < graphs[k].edges.size(); ++e) g[k].push_back(gauss(rng));
  std::vector<Diagram> out;
  ft::FlagOptions fo;
  fo.dims = ft::DimSet{dim};
  for (int t = 0; t < nframes; ++t) {
    const int k = 1 + (6 * t) / nframes;
    const double tk = (static_cast<double>(k - 1) + 0.5) * nframes / 6.0;
    ft::WeightedGraph w = graphs[static_cast<std::size_t>(k)];
    for (std::size_t e = 0; e < w.edges.size(); ++e)
      w.edges[e].weight *= std::exp(0.02 * (t - tk) * g[static_cast<std::size_t>(k)][e]);
    out.push_back(ft::flag_persistence(w, fo));
  }
  return out;
}

double wall_now() { return forcescape::bench::wall_seconds(); }

struct HeatRun {
  bool ok = false;
  double cpu = 0, wall = 0;
  std::vector<double> v;  // n*n*3
};

HeatRun run_heat(const std::string& exe, const std::string& frames, int dim, double q, double eps,
                 int threads, const std::string& out) {
  HeatRun h;
  char args[64];
  std::snprintf(args, sizeof args, " %d %.17g %.17g %d ", dim, q, eps, threads);
  const std::string cmd = exe + " " + frames + args + out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return h;
  char line[256] = {0};
  std::size_t pairs = 0;
  if (std::fgets(line, sizeof line, p)) h.ok = std::sscanf(line, "%lf %lf %zu", &h.cpu, &h.wall, &pairs) == 3;
  pclose(p);
  std::ifstream f(out, std::ios::binary);
  f.seekg(0, std::ios::end);
  h.v.resize(static_cast<std::size_t>(f.tellg()) / sizeof(double));
  f.seekg(0);
  f.read(reinterpret_cast<char*>(h.v.data()), static_cast<std::streamsize>(h.v.size() * sizeof(double)));
  return h;
}

int heatmap_main(int argc, char** argv) {
  std::string data = "/work/shared/data/dem", self_dir = std::filesystem::path(argv[0]).parent_path().string();
  int nframes = 100, dim = 1, threads = 2, hera_every = 99, reps = 1;
  double q = 2, eps = 0.01;
  std::string save_frames;  // also write the frames file there (for bench_heatmap_run)
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--data") data = v;
    else if (k == "--frames") nframes = std::atoi(v.c_str());
    else if (k == "--dim") dim = std::atoi(v.c_str());
    else if (k == "--threads") threads = std::atoi(v.c_str());
    else if (k == "--q") q = std::strtod(v.c_str(), nullptr);
    else if (k == "--eps") eps = std::strtod(v.c_str(), nullptr);
    else if (k == "--hera-every") hera_every = std::atoi(v.c_str());
    else if (k == "--repeat") reps = std::atoi(v.c_str());
    else if (k == "--save-frames") save_frames = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  const auto frames = heatmap_frames(data, nframes, dim);
  const auto tmp = std::filesystem::temp_directory_path() / ("fs_bench_heat_" + std::to_string(getpid()));
  std::filesystem::create_directories(tmp);
  const std::string ff = (tmp / "frames.txt").string();
  {
    const auto [lo, hi] = forcescape::bench::write_heatmap_frames(ff, frames, dim);
    std::printf("heat map: %d frames (A_mu0p1 bases 1..6, drift law in bench_distances.cpp), dim %d, "
                "%zu..%zu points per frame, q = %g, %d threads\n",
                nframes, dim, lo, hi, q, threads);
  }
  if (!save_frames.empty()) std::filesystem::copy_file(ff, save_frames, std::filesystem::copy_options::overwrite_existing);
  const std::string run = self_dir + "/bench_heatmap_run", anchor = self_dir + "/bench_heatmap_anchor";
  const bool have_anchor = std::filesystem::exists(anchor);
  const std::size_t n = frames.size();
  for (int rep = 0; rep < reps; ++rep) {
    const auto ex = run_heat(run, ff, dim, q, 0, threads, (tmp / "ex.bin").string());
    const auto ex1 = run_heat(run, ff, dim, q, 0, 1, (tmp / "ex1.bin").string());
    const auto ap = run_heat(run, ff, dim, q, eps, threads, (tmp / "ap.bin").string());
    HeatRun bx, ba;
    if (have_anchor) {
      bx = run_heat(anchor, ff, dim, q, 0, threads, (tmp / "bx.bin").string());
      ba = run_heat(anchor, ff, dim, q, eps, threads, (tmp / "ba.bin").string());
    }
    double worst_ap = 0, worst_lo = 0, worst_bx = 0;
    bool cert = ap.ok && ex.ok, same1 = ex.ok && ex1.ok && ex.v == ex1.v;
    for (std::size_t k = 0; ex.ok && k < n * n; ++k) {
      const double e = ex.v[3 * k];
      if (ap.ok) {
        const double v = ap.v[3 * k], lo = ap.v[3 * k + 1], hi = ap.v[3 * k + 2];
        if (!(lo <= e * (1 + 1e-12) && e <= hi * (1 + 1e-12) && hi <= (1 + eps) * lo * (1 + 1e-12))) cert = false;
        if (e > 0) worst_ap = std::max(worst_ap, v / e - 1), worst_lo = std::max(worst_lo, 1 - lo / e);
      }
      if (bx.ok && e > 0) worst_bx = std::max(worst_bx, std::abs(bx.v[3 * k] / e - 1));
    }
    // Hera at eps on every hera_every-th pair (all of them: hours), scaled to all pairs.
    double hera_cpu = 0, hera_worst = 0;
    std::size_t hera_pairs = 0, idx = 0;
    for (std::size_t i = 0; i < n && hera_every > 0; ++i)
      for (std::size_t j = i + 1; j < n; ++j, ++idx) {
        if (idx % static_cast<std::size_t>(hera_every) != 0) continue;
        fstest::HeraPoints A, B;
        for (const auto& p : frames[i].points)
          if (p.dim == dim) A.emplace_back(p.birth, p.death);
        for (const auto& p : frames[j].points)
          if (p.dim == dim) B.emplace_back(p.birth, p.death);
        const double t0 = now();
        const double hv = fstest::hera_wasserstein(A, B, q, eps);
        hera_cpu += now() - t0;
        ++hera_pairs;
        if (ex.ok && ex.v[3 * (i * n + j)] > 0) hera_worst = std::max(hera_worst, std::abs(hv / ex.v[3 * (i * n + j)] - 1));
      }
    const double all = static_cast<double>(n * (n - 1) / 2);
    auto cell = [](bool ok, double x, const char* f) {
      char b[64];
      if (!ok) return std::string("-");
      std::snprintf(b, sizeof b, f, x);
      return std::string(b);
    };
    std::printf("| run | CPU s | wall s | vs exact (CPU) | vs a4f1e1a exact (CPU / wall) | worst error |\n|---|---|---|---|---|---|\n");
    std::printf("| a4f1e1a exact, %d threads | %s | %s | - | 1x | - |\n", threads, cell(bx.ok, bx.cpu, "%.2f").c_str(),
                cell(bx.ok, bx.wall, "%.2f").c_str());
    std::printf("| a4f1e1a %g, %d threads | %s | %s | - | %s / %s | - |\n", eps, threads, cell(ba.ok, ba.cpu, "%.2f").c_str(),
                cell(ba.ok, ba.wall, "%.2f").c_str(), cell(ba.ok && bx.ok, bx.cpu / ba.cpu, "%.2fx").c_str(),
                cell(ba.ok && bx.ok, bx.wall / ba.wall, "%.2fx").c_str());
    std::printf("| exact, 1 thread | %s | %s | - | %s / %s | bit-identical to %d threads: %s |\n", cell(ex1.ok, ex1.cpu, "%.2f").c_str(),
                cell(ex1.ok, ex1.wall, "%.2f").c_str(), cell(ex1.ok && bx.ok, bx.cpu / ex1.cpu, "%.2fx").c_str(),
                cell(ex1.ok && bx.ok, bx.wall / ex1.wall, "%.2fx").c_str(), threads, same1 ? "yes" : "NO");
    std::printf("| exact, %d threads | %s | %s | 1x | %s / %s | vs a4f1e1a %.1e |\n", threads, cell(ex.ok, ex.cpu, "%.2f").c_str(),
                cell(ex.ok, ex.wall, "%.2f").c_str(), cell(ex.ok && bx.ok, bx.cpu / ex.cpu, "%.2fx").c_str(),
                cell(ex.ok && bx.ok, bx.wall / ex.wall, "%.2fx").c_str(), worst_bx);
    std::printf("| rel_error %g, %d threads | %s | %s | %s | %s / %s | value %.2e over, lower %.2e under; certified: %s |\n", eps,
                threads, cell(ap.ok, ap.cpu, "%.2f").c_str(), cell(ap.ok, ap.wall, "%.2f").c_str(),
                cell(ap.ok && ex.ok, ex.cpu / ap.cpu, "%.1fx").c_str(), cell(ap.ok && bx.ok, bx.cpu / ap.cpu, "%.1fx").c_str(),
                cell(ap.ok && bx.ok, bx.wall / ap.wall, "%.1fx").c_str(), worst_ap, worst_lo, cert ? "yes" : "NO");
    std::printf("| Hera %g, 1 thread, %zu of %.0f pairs, scaled | %.2f | - | %s | %s | %.2e |\n", eps, hera_pairs, all,
                hera_pairs ? hera_cpu * all / static_cast<double>(hera_pairs) : 0.0,
                cell(hera_pairs && ex.ok, hera_cpu * all / static_cast<double>(hera_pairs) / ex.cpu, "fs exact %.1fx faster").c_str(),
                cell(hera_pairs && ap.ok, hera_cpu * all / static_cast<double>(hera_pairs) / ap.cpu, "fs approx %.1fx faster").c_str(),
                hera_worst);
    std::fflush(stdout);
  }
  std::filesystem::remove_all(tmp);
  return 0;
}

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "one") return one(argc, argv);
  if (argc > 1 && std::string(argv[1]) == "heatmap") return heatmap_main(argc, argv);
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
