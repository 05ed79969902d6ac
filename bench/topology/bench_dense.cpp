// Dense and sparse graphs against Ripser (issue 13, item 5): `forcescape diagram graph
// FILE --dims 0,1` and Debian's ripser 1.2.1 (`ripser --dim 1`, the apt binary, never
// built here) on the same graphs in the same run: complete graphs K100, K200, K300,
// random dense graphs G(300, 1/2) and G(400, 1/2) and the contact network of a 2D
// packing of 50,000 disks. Ripser reads a lower-triangular distance matrix (dense
// inputs; absent edges beyond --threshold) or a sparse triplet file (the packing); the
// distance of an edge is its rank in forcescape's filtration order (1 = strongest;
// equal weights, equal ranks), a monotone relabelling of the superlevel filtration into
// Ripser's sublevel one, exact in Ripser's floats, so the two dim-1 diagrams are
// compared point by point. Whole commands, each under /usr/bin/time (for the command's
// own peak RSS, %M): CPU seconds = user + system of that process tree from wait4 (us
// resolution; /usr/bin/time's own ~1 ms included, for both programs alike), best of
// --reps (a run over 30 s is not repeated); the 1-minute load average at the start of
// each row.
//
//   bench_dense --forcescape build/cli/forcescape [--ripser /usr/bin/ripser]
//               [--dir /tmp/bench_dense] [--reps 3] [--only K300] [--crossover] [--stages]
//
// --stages: where the packing's whole command spends its CPU time, measured in a fresh
// process (this program run again with --stage-child FILE, best of --reps): reading the
// CSV (io::read_edge_list_csv), the memory-budget check, the engine's first call (what
// the command pays: its buffers are faulted in), a second call on the same graph (warm
// buffers), and writing the CSV as `diagram graph` does (io::write_diagram_csv with the
// edge-end columns); then the process total against the command's.
//
// --crossover adds a compute-only table (in this process, best of --reps): the boundary
// pass against the cohomology path on G(n, p) of growing mean degree, which is what the
// automatic choice (kFlagDenseFraction) rests on.
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>  // wait4
#include <sys/wait.h>
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "forcescape/io/budget.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/edge_list_csv.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "../common/measure.hpp"

extern char** environ;

namespace ft = forcescape::topology;
namespace fs = forcescape::synthetic;
namespace fb = forcescape::bench;

namespace {

struct Run {
  double cpu = 0, peak_mb = 0;
  int status = -1;
};

// argv under /usr/bin/time (for the command's own peak, %M, not ours), stdout to `out`;
// CPU time from wait4 (user + system of time and the command).
Run run(const std::vector<std::string>& argv, const std::string& out, const std::string& stats) {
  std::vector<std::string> full{"/usr/bin/time", "-f", "%M", "-o", stats};
  full.insert(full.end(), argv.begin(), argv.end());
  std::vector<char*> args;
  for (auto& a : full) args.push_back(a.data());
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  Run r;
  pid_t pid;
  const int rc = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return r;
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.cpu = fb::cpu_seconds(ru);
  const auto t = fb::read_gnu_time(stats);
  if (t.fields >= 1) r.peak_mb = t.peak_mb;
  else r.status = -1;
  return r;
}

Run best_of(int reps, const std::vector<std::string>& argv, const std::string& out, const std::string& stats) {
  Run best;
  best.cpu = 1e300;
  for (int i = 0; i < reps; ++i) {
    const Run r = run(argv, out, stats);
    if (r.status != 0) return r;
    if (r.cpu < best.cpu) best = r;
    if (r.cpu > 30) break;  // a run over 30 s is not repeated
  }
  return best;
}

// G(n, p) with distinct integer weights (a random permutation of 1..m), ids 0..n-1.
ft::WeightedGraph gnp(int n, double p, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0, 1);
  ft::WeightedGraph out;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (p >= 1 || u(g) < p) out.edges.push_back({i, j, 0});
  std::vector<double> w(out.edges.size());
  for (std::size_t k = 0; k < w.size(); ++k) w[k] = static_cast<double>(k + 1);
  std::shuffle(w.begin(), w.end(), g);
  for (std::size_t k = 0; k < w.size(); ++k) out.edges[k].weight = w[k];
  return out;
}

ft::WeightedGraph packing(std::int64_t n) {
  fs::PackingOptions po;
  po.n_particles = n;
  po.seed = static_cast<std::uint64_t>(n) + 2;  // bench_topology's 2D packing
  return fs::contact_graph(fs::disk_packing_2d(po));
}

// weight -> Ripser distance: dense rank in decreasing weight (1 = strongest)
std::map<double, double, std::greater<>> ranks(const ft::WeightedGraph& g) {
  std::map<double, double, std::greater<>> r;
  for (const auto& e : g.edges) r[e.weight] = 0;
  double k = 0;
  for (auto& [w, d] : r) d = ++k;
  return r;
}

// dim-1 points as (birth distance, death distance or -1 for essential), sorted
using Pairs = std::vector<std::pair<double, double>>;

Pairs ours(const std::string& csv, const std::map<double, double, std::greater<>>& rank) {
  Pairs p;
  for (const auto& q : forcescape::io::read_diagram_csv(csv).points)
    if (q.dim == 1) p.push_back({rank.at(q.birth), q.essential ? -1.0 : rank.at(q.death)});
  std::sort(p.begin(), p.end());
  return p;
}

Pairs ripsers(const std::string& out) {
  Pairs p;
  std::ifstream in(out);
  std::string line;
  bool dim1 = false;
  while (std::getline(in, line)) {
    if (line.rfind("persistence intervals in dim", 0) == 0) {
      dim1 = line.find("dim 1") != std::string::npos;
      continue;
    }
    if (!dim1) continue;
    double b = 0, d = 0;
    if (std::sscanf(line.c_str(), " [%lf,%lf)", &b, &d) == 2) p.push_back({b, d});
    else if (std::sscanf(line.c_str(), " [%lf, )", &b) == 1) p.push_back({b, -1.0});
  }
  std::sort(p.begin(), p.end());
  return p;
}

struct Args {
  std::string forcescape, ripser = "/usr/bin/ripser", dir = "/tmp/bench_dense", only;
  int reps = 3;
  bool crossover = false, stages = false;
};

void crossover(const Args& a) {
  std::printf("\n| compute only, dims 0,1 | edges | mean degree | boundary s | cohomology s | boundary / cohomology |\n");
  std::printf("|---|---:|---:|---:|---:|---:|\n");
  // sparse graphs, then densities 0.1 .. 0.5 around kFlagDenseFraction at n = 150 .. 400
  for (auto [n, p] : std::vector<std::pair<int, double>>{
           {20000, 0.0002}, {4000, 0.006}, {1000, 0.03}, {400, 0.05}, {150, 0.1},  {150, 0.2},  {150, 0.3},
           {150, 0.5},      {200, 0.1},    {200, 0.15},  {200, 0.2},  {200, 0.25}, {200, 0.3},  {200, 0.4},
           {300, 0.1},      {300, 0.15},   {300, 0.2},   {300, 0.25}, {300, 0.3},  {300, 0.4},  {400, 0.1},
           {400, 0.15},     {400, 0.2},    {400, 0.25},  {400, 0.3}}) {
    const double deg = p * (n - 1);
    const auto g = gnp(n, deg / (n - 1), static_cast<std::uint64_t>(n) * 7 + static_cast<std::uint64_t>(deg));
    double t[2];
    for (int alg = 0; alg < 2; ++alg) {
      ft::FlagOptions o;
      o.algorithm = alg ? ft::FlagAlgorithm::cohomology : ft::FlagAlgorithm::boundary;
      t[alg] = 1e300;
      for (int r = 0; r < a.reps; ++r) {
        const double t0 = fb::process_cpu_seconds();
        const auto d = ft::flag_persistence(g, o);
        t[alg] = std::min(t[alg], fb::process_cpu_seconds() - t0);
        if (d.points.empty()) std::printf("(empty)\n");
      }
    }
    std::printf("| G(%d, %g) | %zu | %.0f | %.4f | %.4f | %.2f |\n", n, p, g.edges.size(),
                2.0 * static_cast<double>(g.edges.size()) / n, t[0], t[1], t[0] / t[1]);
    std::fflush(stdout);
  }
}

// --stage-child FILE: the stages of `diagram graph FILE --dims 0,1 --out F` in this
// (fresh) process, CPU ms each, printed as one line of numbers.
int stage_child(const std::string& csv, const std::string& out) {
  const double t0 = fb::process_cpu_seconds();
  const ft::WeightedGraph g = forcescape::io::read_edge_list_csv(csv);
  const double t1 = fb::process_cpu_seconds();
  forcescape::io::check_flag_budget(csv, g, 1);
  const double t2 = fb::process_cpu_seconds();
  const ft::Diagram d = ft::flag_persistence(g, {});
  const double t3 = fb::process_cpu_seconds();
  const ft::Diagram again = ft::flag_persistence(g, {});
  const double t4 = fb::process_cpu_seconds();
  const auto loc = forcescape::io::graph_location_columns(g);  // as cli/cmd_diagram.cpp writes a graph's diagram
  {
    std::ofstream f(out);
    forcescape::io::write_diagram_csv(f, d, &loc);
  }
  const double t5 = fb::process_cpu_seconds();
  std::printf("%.2f %.2f %.2f %.2f %.2f %.2f %zu\n", 1e3 * (t1 - t0), 1e3 * (t2 - t1), 1e3 * (t3 - t2), 1e3 * (t4 - t3),
              1e3 * (t5 - t4), 1e3 * t5, again.points.size() == d.points.size() ? d.points.size() : 0);
  return 0;
}

// The stage table of one input (best of reps, stage by stage over the runs).
void stages(const Args& a, const std::string& self, const std::string& csv, double command_cpu) {
  std::vector<double> best(6, 1e300);
  std::size_t points = 0;
  const std::string out = a.dir + "/stages.txt";
  for (int i = 0; i < a.reps; ++i) {
    const Run r = run({self, "--stage-child", csv, "--dir", a.dir}, out, a.dir + "/time.txt");
    std::ifstream in(out);
    std::vector<double> v(6);
    for (double& x : v) in >> x;
    in >> points;
    if (r.status != 0 || !in) {
      std::printf("stage child failed\n");
      return;
    }
    v[5] = r.cpu * 1e3;  // the whole process (start-up and exit included), not the child's own clock
    for (std::size_t k = 0; k < 6; ++k) best[k] = std::min(best[k], v[k]);
  }
  // the second call is in the process's total, not in what the command would pay
  const double total = best[5] - best[3], rest = total - (best[0] + best[1] + best[2] + best[4]);
  auto share = [&](double x) { return static_cast<int>(100 * x / total + 0.5); };
  std::printf("\n| stage of `diagram graph --dims 0,1` (CPU ms, best of %d, fresh process) | ms | share |\n|---|---:|---:|\n", a.reps);
  const char* names[] = {"read the CSV (io::read_edge_list_csv)", "memory-budget check (io::check_flag_budget)",
                         "engine, first call (flag_persistence)", "engine, second call (warm buffers; not in the command)",
                         "write the CSV (io::write_diagram_csv, edge-end columns)"};
  for (std::size_t k = 0; k < 5; ++k)
    std::printf("| %s | %.2f | %s |\n", names[k], best[k], k == 3 ? "-" : (std::to_string(share(best[k])) + "%").c_str());
  std::printf("| start-up, exit, /usr/bin/time (the rest; this program is larger than forcescape) | %.2f | %d%% |\n", rest,
              share(rest));
  std::printf("| this process without the second call | %.2f | 100%% |\n| the command `forcescape diagram graph` (table above) | %.2f | |\n",
              total, command_cpu * 1e3);
  std::printf("(%zu points)\n", points);
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  std::string stage_csv;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto val = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", s.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (s == "--forcescape") a.forcescape = val();
    else if (s == "--ripser") a.ripser = val();
    else if (s == "--dir") a.dir = val();
    else if (s == "--only") a.only = val();
    else if (s == "--reps") a.reps = std::atoi(val().c_str());
    else if (s == "--crossover") a.crossover = true;
    else if (s == "--stages") a.stages = true;
    else if (s == "--stage-child") stage_csv = val();
    else {
      std::fprintf(stderr, "unknown option %s\n", s.c_str());
      return 2;
    }
  }
  if (!stage_csv.empty()) return stage_child(stage_csv, a.dir + "/stage_out.csv");
  if (a.forcescape.empty()) {
    std::fprintf(stderr, "usage: bench_dense --forcescape PATH [--ripser PATH] [--dir D] [--reps N] [--only S] [--crossover] [--stages]\n");
    return 2;
  }
  std::filesystem::create_directories(a.dir);
  std::vector<std::pair<std::string, double>> stage_rows;  // --stages: (input file, command CPU s)
  struct Case {
    std::string name;
    std::function<ft::WeightedGraph()> make;
    bool dense;
  };
  const std::vector<Case> cases{{"K100", [] { return gnp(100, 1, 100); }, true},
                                {"K200", [] { return gnp(200, 1, 200); }, true},
                                {"K300", [] { return gnp(300, 1, 300); }, true},
                                {"G(300, 1/2)", [] { return gnp(300, 0.5, 300); }, true},
                                {"G(400, 1/2)", [] { return gnp(400, 0.5, 400); }, true},
                                {"2D packing 50000", [] { return packing(50000); }, false}};
  std::printf("| input (dims 0,1, whole command) | vertices | edges | forcescape CPU s | forcescape MB | Ripser CPU s | Ripser MB | Ripser / forcescape | dim-1 points | same dim-1 diagram | load |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|\n");
  for (const Case& c : cases) {
    if (!a.only.empty() && c.name.find(a.only) == std::string::npos) continue;
    const double load = fb::load_average();
    const ft::WeightedGraph g = c.make();
    const auto rank = ranks(g);
    // dense ids for Ripser
    std::map<std::int64_t, std::int64_t> id;
    for (const auto& e : g.edges) id[e.u], id[e.v];
    std::int64_t k = 0;
    for (auto& [v, d] : id) d = k++;
    const std::string csv = a.dir + "/graph.csv", rfile = a.dir + "/graph.ripser";
    {
      std::ofstream f(csv);
      f << "u,v,weight\n";
      char buf[64];
      for (const auto& e : g.edges) {
        std::snprintf(buf, sizeof buf, "%.17g", e.weight);
        f << e.u << ',' << e.v << ',' << buf << '\n';
      }
    }
    std::vector<std::string> rargs{a.ripser, "--dim", "1"};
    const double big = static_cast<double>(rank.size()) + 1;  // no edge: beyond the threshold
    if (c.dense) {
      std::vector<double> d(static_cast<std::size_t>(k * k), big + 1);
      for (const auto& e : g.edges)
        d[static_cast<std::size_t>(id[e.u] * k + id[e.v])] = d[static_cast<std::size_t>(id[e.v] * k + id[e.u])] = rank.at(e.weight);
      std::ofstream f(rfile);
      for (std::int64_t i = 0; i < k; ++i) {
        for (std::int64_t j = 0; j < i; ++j) f << (j ? "," : "") << d[static_cast<std::size_t>(i * k + j)];
        f << '\n';
      }
      rargs.insert(rargs.end(), {"--threshold", std::to_string(big)});
    } else {
      std::ofstream f(rfile);
      for (const auto& e : g.edges) f << id[e.u] << ' ' << id[e.v] << ' ' << rank.at(e.weight) << '\n';
      rargs.insert(rargs.end(), {"--format", "sparse"});
    }
    rargs.push_back(rfile);
    const std::string fs_out = a.dir + "/fs.csv", r_out = a.dir + "/ripser.txt", stats = a.dir + "/time.txt";
    const Run f = best_of(a.reps, {a.forcescape, "diagram", "graph", csv, "--dims", "0,1", "--out", fs_out},
                          a.dir + "/fs.stdout", stats);
    const Run r = best_of(a.reps, rargs, r_out, stats);
    std::string same = "n/a";
    std::size_t points = 0;
    if (f.status == 0 && r.status == 0) {
      const Pairs p = ours(fs_out, rank), q = ripsers(r_out);
      points = p.size();
      same = p == q ? "yes" : "NO (" + std::to_string(p.size()) + " vs " + std::to_string(q.size()) + ")";
    }
    std::printf("| %s | %lld | %zu | %.3f | %.0f | %.3f | %.0f | %.1fx | %zu | %s | %.1f |\n", c.name.c_str(),
                static_cast<long long>(k), g.edges.size(), f.cpu, f.peak_mb, r.cpu, r.peak_mb,
                f.cpu > 0 ? r.cpu / f.cpu : 0.0, points, same.c_str(), load);
    std::fflush(stdout);
    if (a.stages && !c.dense) {
      const std::string kept = a.dir + "/packing.csv";
      std::filesystem::copy_file(csv, kept, std::filesystem::copy_options::overwrite_existing);
      stage_rows.push_back({kept, f.cpu});
    }
  }
  for (const auto& [file, cpu] : stage_rows) stages(a, argv[0], file, cpu);
  if (a.crossover) crossover(a);
  std::printf("\nload average at the end: %.1f\n", fb::load_average());
  return 0;
}
