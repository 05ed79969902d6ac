// bench_topology: forcescape's persistence engine against GUDHI 3.7.1 (Debian), on the
// same inputs in the same run, with the same GUDHI constructions as the differential
// tests (tests/topology/gudhi_oracle.hpp): Bitmap_cubical_complex from top cells, and
// Simplex_tree insert + expansion, both with Persistent_cohomology over Z/2.
//
// Every (case, engine) runs in its own forked child, so the peak resident memory
// (getrusage ru_maxrss) is that computation's own, and a slow GUDHI case cannot
// disturb the next one. Children return times and a hash of the truncated diagram;
// the parent checks that the two engines agree and prints a Markdown table.
//
//   bench_topology [--skip-gudhi-large] [--only SUBSTRING] [--reps 3] [--threads 1]
//                  [--baseline OLD_BENCH_TOPOLOGY] [--write-inputs DIR] [--data ../shared/data]
//                  [--cli WORKDIR --forcescape EXE --python /usr/bin/python3 --script gudhi_diagram.py]
//                  [--cli-only]
//
// --skip-gudhi-large leaves GUDHI out of the 2048^2 frames and the 128^3 grid (about a
// minute each); those rows then show forcescape only. --baseline runs another build of
// this benchmark (today's engine at commit a4f1e1a, built beside) on every case it also
// has, in the same run, and prints its time, peak memory and our speed-up over it.
// --write-inputs DIR writes each frame as DIR/<case>.raw (8-bit, row-major) and our
// diagram as DIR/<case>.fs.txt ("dim birth death" per point, sorted), for timing
// drivers of other codes (GUDHI master) on the very same input. The real frame is the
// green channel of ../shared/data/photoelastic/pegs2_step09/Step09-0001.jpg (--data). forcescape runs single-threaded
// (CubicalOptions::threads = 1) unless --threads N. --cli times the whole commands
// (`forcescape diagram image|graph`: read, compute, write) against the equivalent
// python3-gudhi script, on files written to WORKDIR.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <spawn.h>
#include <stdexcept>
#include <string>
#include <vector>

#include "forcescape/imaging/image_io.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "forcescape/synthetic/photoelastic.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "../common/measure.hpp"
#include "gudhi_oracle.hpp"

extern char** environ;

namespace fo = forcescape::oracle;
namespace ft = forcescape::topology;
namespace fs = forcescape::synthetic;
namespace fb = forcescape::bench;

namespace {

// Times are CPU seconds of this process (user + system): the machine is shared, and
// wall time under load measures the neighbours. Children are single-threaded (GUDHI
// without TBB; forcescape with threads = 1), so CPU time is the compute time.
double seconds_since(double t) { return fb::process_cpu_seconds() - t; }

std::uint64_t hash_points(const fo::Points& p) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  for (const auto& q : p) {
    mix(&q.dim, sizeof q.dim);
    mix(&q.birth, sizeof q.birth);
    mix(&q.death, sizeof q.death);
    const char e = q.essential;
    mix(&e, 1);
  }
  return h;
}

// ---- inputs -----------------------------------------------------------------------

struct Grid {
  std::vector<std::uint8_t> v;
  std::array<std::int64_t, 3> n{0, 0, 1};
  std::vector<float> f;  // when set, the values (a float field), v only its 8-bit image
};

// The 8-bit frame as a float field: each pixel plus a fixed jitter in [0, 1) (a hash of
// its index), so values are continuous and nearly tie-free, as in a G^2 or a rescaled
// field: the engines' float paths (their sorts by value) on a frame like the others.
Grid with_float_jitter(Grid g) {
  g.f.resize(g.v.size());
  for (std::size_t i = 0; i < g.v.size(); ++i) {
    std::uint64_t h = (i + 1) * 0x9E3779B97F4A7C15ull;
    h ^= h >> 31;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 29;
    g.f[i] = static_cast<float>(g.v[i]) + static_cast<float>(h >> 40) * 0x1p-24f;
  }
  return g;
}

// A photoelastic-like frame of a packing with about one disk per 500 pixels; `noise`
// is the std of the sensor noise in grey levels (2.5, about 1% of full scale, by
// default; 0: the smooth frame).
Grid frame_wh(std::int64_t width, std::int64_t height, double noise = 2.5) {
  fs::PackingOptions po;
  po.n_particles = width * height / 500;
  po.seed = static_cast<std::uint64_t>(width);
  po.aspect = static_cast<double>(width) / static_cast<double>(height);
  const auto p = fs::disk_packing_2d(po);
  fs::PhotoelasticOptions ro;
  ro.width = width;
  ro.height = height;
  ro.seed = static_cast<std::uint64_t>(width);
  ro.noise = noise;
  auto f = fs::render_photoelastic(p, ro);
  return {std::move(f.pixels), {width, height, 1}, {}};
}
Grid frame(std::int64_t size, double noise = 2.5) { return frame_wh(size, size, noise); }

// A real frame: one channel of an image file, 8-bit.
Grid real_frame(const std::string& path) {
  const auto img = forcescape::imaging::read_grey_image(path, forcescape::imaging::Channel::green);
  if (img.u8.empty()) throw std::runtime_error(path + ": not an 8-bit image");
  return {img.u8, {img.width, img.height, 1}, {}};
}

// A 3D analogue: voxelised sphere packing, brightness rising near loaded contacts (the
// same stress proxy as the 2D renderer), 8-bit with noise.
Grid volume(std::int64_t side) {
  fs::PackingOptions po;
  po.n_particles = 5000;
  po.seed = 3;
  const auto p = fs::sphere_packing_3d(po);
  double mean = 0;
  for (const auto& c : p.contacts) mean += c.force;
  mean /= static_cast<double>(p.contacts.size());
  std::vector<std::vector<std::array<double, 4>>> at(p.particles.size());
  for (const auto& c : p.contacts) {
    const auto &a = p.particles[static_cast<std::size_t>(c.i)], &b = p.particles[static_cast<std::size_t>(c.j)];
    const std::array<double, 4> cp{(a.x + b.x) / 2, (a.y + b.y) / 2, (a.z + b.z) / 2, c.force / mean};
    at[static_cast<std::size_t>(c.i)].push_back(cp);
    at[static_cast<std::size_t>(c.j)].push_back(cp);
  }
  Grid g;
  g.n = {side, side, side};
  g.v.assign(static_cast<std::size_t>(side * side * side), 4);
  const double scale = static_cast<double>(side) / std::max({p.box[0], p.box[1], p.box[2]});
  std::uint64_t s = 12345;
  for (std::size_t i = 0; i < p.particles.size(); ++i) {
    const auto& q = p.particles[i];
    const double r = q.radius * scale, cx = q.x * scale, cy = q.y * scale, cz = q.z * scale;
    for (auto z = std::max<std::int64_t>(0, static_cast<std::int64_t>(cz - r));
         z <= std::min<std::int64_t>(side - 1, static_cast<std::int64_t>(cz + r)); ++z)
      for (auto y = std::max<std::int64_t>(0, static_cast<std::int64_t>(cy - r));
           y <= std::min<std::int64_t>(side - 1, static_cast<std::int64_t>(cy + r)); ++y)
        for (auto x = std::max<std::int64_t>(0, static_cast<std::int64_t>(cx - r));
             x <= std::min<std::int64_t>(side - 1, static_cast<std::int64_t>(cx + r)); ++x) {
          const double px = static_cast<double>(x) + 0.5, py = static_cast<double>(y) + 0.5,
                       pz = static_cast<double>(z) + 0.5;
          if ((px - cx) * (px - cx) + (py - cy) * (py - cy) + (pz - cz) * (pz - cz) > r * r) continue;
          double sigma = 0;
          for (const auto& c : at[i]) {
            const double d = std::sqrt((px - c[0] * scale) * (px - c[0] * scale) +
                                       (py - c[1] * scale) * (py - c[1] * scale) +
                                       (pz - c[2] * scale) * (pz - c[2] * scale));
            sigma += c[3] * 0.15 / (d / r + 0.15);
          }
          const double sn = std::sin(0.63 * sigma);
          s = s * 6364136223846793005ull + 1442695040888963407ull;
          const double noise = static_cast<double>((s >> 33) % 7) - 3.0;
          g.v[static_cast<std::size_t>(x + side * (y + side * z))] =
              static_cast<std::uint8_t>(std::clamp(22 + 233 * sn * sn + noise, 0.0, 255.0));
        }
  }
  return g;
}

ft::WeightedGraph packing_graph(int dim, std::int64_t n) {
  fs::PackingOptions po;
  po.n_particles = n;
  po.seed = static_cast<std::uint64_t>(n) + static_cast<std::uint64_t>(dim);
  return fs::contact_graph(dim == 2 ? fs::disk_packing_2d(po) : fs::sphere_packing_3d(po));
}

// ---- one measured run (inside a child) -------------------------------------------

struct Measure {
  double build = 0, compute = 0, total = 0, input_mb = 0, peak_mb = 0, wall = 0;
  std::uint64_t hash = 0;
  std::uint64_t points = 0;
  int ok = 0;
};

struct Case {
  std::string name;
  bool large = false;  // GUDHI skippable
  std::function<Measure(const std::string& engine, int reps, unsigned threads)> run;
};

Measure gudhi_grid(const Grid& g, ft::DimSet dims) {
  Measure m;
  m.input_mb = fb::current_rss_mb();
  const auto t0 = fb::process_cpu_seconds();
  std::vector<double> neg(g.v.size());
  for (std::size_t i = 0; i < g.v.size(); ++i) neg[i] = -(g.f.empty() ? static_cast<double>(g.v[i]) : g.f[i]);
  std::vector<unsigned> shape{static_cast<unsigned>(g.n[0]), static_cast<unsigned>(g.n[1])};
  if (g.n[2] > 1) shape.push_back(static_cast<unsigned>(g.n[2]));
  fo::Bitmap b(shape, neg);
  std::vector<double>().swap(neg);
  m.build = seconds_since(t0);
  const auto t1 = fb::process_cpu_seconds();
  Gudhi::persistent_cohomology::Persistent_cohomology<fo::Bitmap, fo::Field> pcoh(b, true);
  pcoh.init_coefficients(2);
  pcoh.compute_persistent_cohomology(0);
  m.compute = seconds_since(t1);
  m.total = seconds_since(t0);
  m.peak_mb = fb::peak_rss_mb();
  const auto pts = fo::superlevel_points(pcoh, static_cast<int>(shape.size()), dims, 0);
  m.hash = hash_points(pts);
  m.points = pts.size();
  m.ok = 1;
  return m;
}

std::string g_write_dir;  // --write-inputs

// Case name -> file stem: "frame 2048^2, dims 0,1" -> "frame_2048_dims_0_1".
std::string slug(const std::string& name) {
  std::string s;
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c))) s += c;
    else if (!s.empty() && s.back() != '_') s += '_';
  }
  while (!s.empty() && s.back() == '_') s.pop_back();
  return s;
}

// The frame and our diagram, for an outside driver on the same input (2D 8-bit only).
void write_inputs(const std::string& name, const Grid& g, const ft::Diagram& d) {
  if (g_write_dir.empty() || g.n[2] != 1) return;
  std::filesystem::create_directories(g_write_dir);
  const std::string stem = g_write_dir + "/" + slug(name);
  std::ofstream raw(stem + ".raw", std::ios::binary);
  raw.write(reinterpret_cast<const char*>(g.v.data()), static_cast<std::streamsize>(g.v.size()));
  std::vector<std::array<long, 3>> pts;
  for (const auto& p : d.points)
    pts.push_back({static_cast<long>(p.dim), std::lround(p.birth), std::lround(p.death)});
  std::sort(pts.begin(), pts.end());
  std::ofstream txt(stem + ".fs.txt");
  for (const auto& p : pts) txt << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  std::printf("wrote %s.raw (%lldx%lld) and %s.fs.txt (%zu points)\n", stem.c_str(),
              static_cast<long long>(g.n[0]), static_cast<long long>(g.n[1]), stem.c_str(), pts.size());
}

Measure engine_grid(const Grid& g, ft::DimSet dims, int reps, unsigned threads, const std::string& name = {}) {
  Measure m;
  m.input_mb = fb::current_rss_mb();
  ft::CubicalOptions opt;
  opt.dims = dims;
  opt.threads = threads;
  m.total = 1e300;
  m.wall = 1e300;
  ft::Diagram d;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = fb::process_cpu_seconds();
    const double w0 = fb::wall_seconds();
    d = g.f.empty() ? ft::cubical_persistence(ft::GridView<std::uint8_t>{g.v.data(), g.n[0], g.n[1], g.n[2]}, opt)
                    : ft::cubical_persistence(ft::GridView<float>{g.f.data(), g.n[0], g.n[1], g.n[2]}, opt);
    m.total = std::min(m.total, seconds_since(t0));
    m.wall = std::min(m.wall, fb::wall_seconds() - w0);
  }
  if (!name.empty()) write_inputs(name, g, d);
  m.compute = m.total;
  m.peak_mb = fb::peak_rss_mb();
  const auto pts = fo::from_diagram(d);
  m.hash = hash_points(pts);
  m.points = pts.size();
  m.ok = 1;
  return m;
}

Measure gudhi_graph(const ft::WeightedGraph& g, ft::DimSet dims) {
  Measure m;
  m.input_mb = fb::current_rss_mb();
  const auto t0 = fb::process_cpu_seconds();
  fo::SimplexTree st;
  fo::build_flag_simplex_tree(st, g, dims.max_dim());
  m.build = seconds_since(t0);
  const auto t1 = fb::process_cpu_seconds();
  Gudhi::persistent_cohomology::Persistent_cohomology<fo::SimplexTree, fo::Field> pcoh(st, true);
  pcoh.init_coefficients(2);
  pcoh.compute_persistent_cohomology(0);
  m.compute = seconds_since(t1);
  m.total = seconds_since(t0);
  m.peak_mb = fb::peak_rss_mb();
  const auto pts = fo::superlevel_points(pcoh, st.dimension(), dims, 0);
  m.hash = hash_points(pts);
  m.points = pts.size();
  m.ok = 1;
  return m;
}

Measure engine_graph(const ft::WeightedGraph& g, ft::DimSet dims, int reps) {
  Measure m;
  m.input_mb = fb::current_rss_mb();
  ft::FlagOptions opt;
  opt.dims = dims;
  m.total = 1e300;
  ft::Diagram d;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = fb::process_cpu_seconds();
    d = ft::flag_persistence(g, opt);
    m.total = std::min(m.total, seconds_since(t0));
  }
  m.compute = m.total;
  m.peak_mb = fb::peak_rss_mb();
  const auto pts = fo::from_diagram(d);
  m.hash = hash_points(pts);
  m.points = pts.size();
  m.ok = 1;
  return m;
}

// Runs f in a forked child and returns what it measured (ok = 0 if the child failed).
Measure in_child(const std::function<Measure()>& f) {
  int fd[2];
  if (pipe(fd) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    Measure m{};
    try {
      m = f();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "  child failed: %s\n", e.what());
    }
    const ssize_t w = write(fd[1], &m, sizeof m);
    _exit(w == static_cast<ssize_t>(sizeof m) ? 0 : 1);
  }
  close(fd[1]);
  Measure m{};
  const ssize_t got = read(fd[0], &m, sizeof m);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (got != static_cast<ssize_t>(sizeof m)) m = Measure{};
  return m;
}

// ---- whole commands ------------------------------------------------------------------

struct ProcessResult {
  double seconds = 0, wall = 0, peak_mb = 0;  // seconds: CPU (user + system) of the child
  int status = -1;
};

// Runs argv through GNU time (/usr/bin/time) so the reported peak is the command's own:
// a child spawned straight from this (large) process inherits its high-water mark in
// ru_maxrss at exec.
ProcessResult run_process(const std::vector<std::string>& argv, const std::string& stats_file) {
  std::vector<std::string> full{"/usr/bin/time", "-f", "%M %U %S", "-o", stats_file};
  full.insert(full.end(), argv.begin(), argv.end());
  std::vector<char*> args;
  for (const auto& a : full) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  ProcessResult r;
  const double t0 = fb::wall_seconds();
  pid_t pid;
  if (posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) return r;
  int status = 0;
  waitpid(pid, &status, 0);
  r.wall = fb::wall_seconds() - t0;
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  const auto t = fb::read_gnu_time(stats_file);
  if (t.fields == 3) {
    r.seconds = t.cpu();
    r.peak_mb = t.peak_mb;
  } else {
    r.status = -1;
  }
  return r;
}

void write_edge_list(const std::string& path, const ft::WeightedGraph& g) {
  std::ofstream f(path);
  f << "u,v,weight\n";
  for (const auto& e : g.edges) f << e.u << ',' << e.v << ',' << forcescape::io::format_double(e.weight) << '\n';
}

struct Args {
  bool skip_gudhi_large = false;
  bool cli_only = false;
  std::string only;
  int reps = 3;
  unsigned threads = 1;
  std::string cli_dir, exe, python = "/usr/bin/python3", script;
  std::string baseline, data = "../shared/data";
};

// What another build of this benchmark (--baseline) measured for one case: its row of the
// table, read from its output. ok = false if it has no such case or failed.
struct BaselineRow {
  bool ok = false;
  double seconds = 0, peak_mb = 0;
  unsigned long long points = 0;
};
BaselineRow run_baseline(const Args& a, const std::string& name) {
  BaselineRow b;
  std::string quoted = "'";
  for (char c : name) {
    if (c == '\'') quoted.append("'\\''");
    else quoted.push_back(c);
  }
  quoted += "'";
  const std::string cmd = a.baseline + " --skip-gudhi-large --reps " + std::to_string(a.reps) + " --threads " +
                          std::to_string(a.threads) + " --only " + quoted + " 2>/dev/null";
  std::FILE* f = popen(cmd.c_str(), "r");
  if (!f) return b;
  char buf[4096];
  const std::string want = "| " + name + " |";
  while (std::fgets(buf, sizeof buf, f)) {
    const std::string line = buf;
    if (line.rfind(want, 0) != 0) continue;
    std::vector<std::string> cells;
    std::size_t at = 1;
    for (std::size_t bar; (bar = line.find('|', at)) != std::string::npos; at = bar + 1)
      cells.push_back(line.substr(at, bar - at));
    // | case | GUDHI build | persistence | total | peak | forcescape s | forcescape MB | input | speed-up | points | agree |
    if (cells.size() >= 10) {
      b.seconds = std::atof(cells[5].c_str());
      b.peak_mb = std::atof(cells[6].c_str());
      b.points = std::strtoull(cells[9].c_str(), nullptr, 10);
      b.ok = b.seconds > 0;
    }
  }
  pclose(f);
  return b;
}

void cli_benchmarks(const Args& a) {
  namespace fsys = std::filesystem;
  fsys::create_directories(a.cli_dir);
  struct Job {
    std::string name, kind, file, dims;
  };
  std::vector<Job> jobs;
  for (std::int64_t size : {512, 1024, 2048}) {
    const std::string name = "frame " + std::to_string(size) + "^2";
    if (!a.only.empty() && name.find(a.only) == std::string::npos) continue;
    const auto file = a.cli_dir + "/frame_" + std::to_string(size) + ".png";
    const Grid g = frame(size);
    forcescape::imaging::GreyImage img;
    img.width = img.height = size;
    img.u8 = g.v;
    forcescape::imaging::write_png(file, img);
    jobs.push_back({name, "image", file, "0,1"});
  }
  for (auto [dim, n] : {std::pair<int, std::int64_t>{2, 2500}, {2, 50000}, {3, 5000}, {3, 20000}}) {
    const std::string name = std::to_string(dim) + "D packing " + std::to_string(n);
    if (!a.only.empty() && name.find(a.only) == std::string::npos) continue;
    const auto file = a.cli_dir + "/packing" + std::to_string(dim) + "d_" + std::to_string(n) + ".csv";
    write_edge_list(file, packing_graph(dim, n));
    jobs.push_back({name, "graph", file, dim == 2 ? "0,1" : "0,1,2"});
  }
  std::printf("\n| whole command (CPU s) | input | forcescape s | forcescape MB | GUDHI python s | GUDHI python MB | ratio | agree |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---|\n");
  for (const Job& j : jobs) {
    const auto out_fs = a.cli_dir + "/fs.csv", out_py = a.cli_dir + "/py.csv";
    ProcessResult best{1e300, 0, 0, -1};
    for (int r = 0; r < a.reps; ++r) {
      auto p = run_process({a.exe, "diagram", j.kind, j.file, "--dims", j.dims, "--out", out_fs},
                           a.cli_dir + "/time.txt");
      if (p.seconds < best.seconds) best = p;
    }
    const bool skip_py = a.skip_gudhi_large && j.name == "frame 2048^2";
    ProcessResult py;
    if (!skip_py)
      py = run_process({a.python, a.script, j.kind, j.file, out_py, "--dims", j.dims}, a.cli_dir + "/time.txt");
    std::string agree = "n/a";
    if (!skip_py && best.status == 0 && py.status == 0) {
      agree = fo::from_diagram(forcescape::io::read_diagram_csv(out_fs)) ==
                      fo::from_diagram(forcescape::io::read_diagram_csv(out_py))
                  ? "yes"
                  : "NO";
    }
    if (skip_py)
      std::printf("| `diagram %s --dims %s` | %s | %.3f | %.0f | skipped | | | |\n", j.kind.c_str(),
                  j.dims.c_str(), j.name.c_str(), best.seconds, best.peak_mb);
    else
      std::printf("| `diagram %s --dims %s` | %s | %.3f | %.0f | %.2f | %.0f | %.1fx | %s |\n",
                  j.kind.c_str(), j.dims.c_str(), j.name.c_str(), best.seconds, best.peak_mb,
                  py.seconds, py.peak_mb, py.seconds / best.seconds, agree.c_str());
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", s.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (s == "--skip-gudhi-large") a.skip_gudhi_large = true;
    else if (s == "--only") a.only = next();
    else if (s == "--reps") a.reps = std::max(1, std::atoi(next().c_str()));
    else if (s == "--threads") a.threads = static_cast<unsigned>(std::atoi(next().c_str()));
    else if (s == "--cli") a.cli_dir = next();
    else if (s == "--cli-only") a.cli_only = true;
    else if (s == "--forcescape") a.exe = next();
    else if (s == "--python") a.python = next();
    else if (s == "--script") a.script = next();
    else if (s == "--baseline") a.baseline = next();
    else if (s == "--write-inputs") g_write_dir = next();
    else if (s == "--data") a.data = next();
    else {
      std::fprintf(stderr,
                   "usage: bench_topology [--skip-gudhi-large] [--only S] [--reps 3] [--threads 1]\n"
                   "       [--baseline OLD_BENCH_TOPOLOGY] [--write-inputs DIR] [--data ../shared/data]\n"
                   "       [--cli WORKDIR --forcescape EXE --script gudhi_diagram.py [--python P] [--cli-only]]\n");
      return 2;
    }
  }

  std::vector<Case> cases;
  for (std::int64_t size : {512, 1024, 2048}) {
    const std::string name = "frame " + std::to_string(size) + "^2, dims 0,1";
    cases.push_back({name, size >= 2048, [size, name](const std::string& e, int reps, unsigned th) {
                       const Grid g = frame(size);
                       return in_child([&] { return e == "gudhi" ? gudhi_grid(g, {0, 1}) : engine_grid(g, {0, 1}, reps, th, name); });
                     }});
    cases.push_back({"frame " + std::to_string(size) + "^2, dims 0", false,
                     [size](const std::string& e, int reps, unsigned th) {
                       const Grid g = frame(size);
                       return in_child([&] { return e == "gudhi" ? Measure{} : engine_grid(g, {0}, reps, th); });
                     }});
  }
  {
    const std::string name = "smooth frame 2048^2, dims 0,1";
    cases.push_back({name, true, [name](const std::string& e, int reps, unsigned th) {
                       const Grid g = frame(2048, 0.0);
                       return in_child([&] { return e == "gudhi" ? gudhi_grid(g, {0, 1}) : engine_grid(g, {0, 1}, reps, th, name); });
                     }});
    const std::string real = "real frame pegs2 Step09-0001 green 900x840, dims 0,1";
    const std::string path = a.data + "/photoelastic/pegs2_step09/Step09-0001.jpg";
    if (std::filesystem::exists(path))
      cases.push_back({real, false, [real, path](const std::string& e, int reps, unsigned th) {
                         const Grid g = real_frame(path);
                         return in_child([&] { return e == "gudhi" ? gudhi_grid(g, {0, 1}) : engine_grid(g, {0, 1}, reps, th, real); });
                       }});
    else
      std::fprintf(stderr, "no %s: the real-frame case is left out (--data DIR)\n", path.c_str());
  }
  // Float fields (G^2, rescaled frames): the noisy frame plus a jitter below one grey level.
  for (std::int64_t size : {1024, 2048}) {
    cases.push_back({"float frame " + std::to_string(size) + "^2 (8-bit + jitter), dims 0,1", size >= 2048,
                     [size](const std::string& e, int reps, unsigned th) {
                       const Grid g = with_float_jitter(frame(size));
                       return in_child([&] { return e == "gudhi" ? gudhi_grid(g, {0, 1}) : engine_grid(g, {0, 1}, reps, th); });
                     }});
  }
  // Memory targets of the issue (forcescape only: GUDHI would need several GB).
  cases.push_back({"frame 4096^2, dims 0,1 (forcescape only)", true,
                   [](const std::string& e, int reps, unsigned th) {
                     const Grid g = frame(4096);
                     return in_child([&] { return e == "gudhi" ? Measure{} : engine_grid(g, {0, 1}, reps, th); });
                   }});
  // A whole camera frame (21 MP, 5616 x 3744, a full-frame sensor): issue 13's "one huge
  // frame uses the machine".
  cases.push_back({"frame 5616x3744 (21 MP), dims 0,1 (forcescape only)", true,
                   [](const std::string& e, int reps, unsigned th) {
                     const Grid g = frame_wh(5616, 3744);
                     return in_child([&] { return e == "gudhi" ? Measure{} : engine_grid(g, {0, 1}, reps, th); });
                   }});
  cases.push_back({"grid 256^3, dims 0,1,2 (forcescape only)", true,
                   [](const std::string& e, int reps, unsigned th) {
                     const Grid g = volume(256);
                     return in_child([&] { return e == "gudhi" ? Measure{} : engine_grid(g, {0, 1, 2}, reps, th); });
                   }});
  cases.push_back({"grid 128^3, dims 0,1,2", true, [](const std::string& e, int reps, unsigned th) {
                     const Grid g = volume(128);
                     return in_child([&] { return e == "gudhi" ? gudhi_grid(g, {0, 1, 2}) : engine_grid(g, {0, 1, 2}, reps, th); });
                   }});
  for (auto [dim, n] : {std::pair<int, std::int64_t>{2, 2500}, {2, 50000}, {3, 5000}, {3, 20000}}) {
    const ft::DimSet dims = dim == 2 ? ft::DimSet{0, 1} : ft::DimSet{0, 1, 2};
    const std::string ds = dim == 2 ? "0,1" : "0,1,2";
    cases.push_back({std::to_string(dim) + "D packing " + std::to_string(n) + ", dims " + ds, false,
                     [dim, n, dims](const std::string& e, int reps, unsigned) {
                       const auto g = packing_graph(dim, n);
                       return in_child([&] { return e == "gudhi" ? gudhi_graph(g, dims) : engine_graph(g, dims, reps); });
                     }});
    cases.push_back({std::to_string(dim) + "D packing " + std::to_string(n) + ", dims 0", false,
                     [dim, n](const std::string& e, int reps, unsigned) {
                       const auto g = packing_graph(dim, n);
                       return in_child([&] { return e == "gudhi" ? Measure{} : engine_graph(g, {0}, reps); });
                     }});
  }

  if (!a.cli_only) {
    // Memory bandwidth of this machine (one thread, summing a 512 MiB buffer): the
    // floor under any computation that must touch its input. In a child, so the
    // buffer does not count in the peak memory of the processes spawned later.
    const Measure bw = in_child([] {
      std::vector<std::uint64_t> buf(std::size_t{64} << 20, 1);
      std::uint64_t sum = 0;
      double best = 1e300;
      for (int r = 0; r < 3; ++r) {
        const auto t0 = fb::process_cpu_seconds();
        for (std::uint64_t x : buf) sum += x;
        best = std::min(best, seconds_since(t0));
      }
      Measure m;
      m.total = static_cast<double>(buf.size() * 8) / best / 1e9;
      m.hash = sum;
      m.ok = 1;
      return m;
    });
    const double gbs = bw.total;
    std::printf("memory bandwidth (1 thread, sequential read): %.1f GB/s (checksum %llu); reading a "
                "2048^2 8-bit frame once: %.2f ms, its 4-byte-per-pixel sort keys once: %.2f ms\n\n",
                gbs, static_cast<unsigned long long>(bw.hash), 2048.0 * 2048 / gbs / 1e6,
                4 * 2048.0 * 2048 / gbs / 1e6);
  }
  if (a.cli_only) {
    cli_benchmarks(a);
    return 0;
  }
  std::printf("CPU seconds (user + system) per computation; peak = ru_maxrss of its process\n\n");
  const bool with_base = !a.baseline.empty();
  std::printf("| case | GUDHI build s | GUDHI persistence s | GUDHI total s | GUDHI peak MB | "
              "forcescape s | forcescape peak MB | input MB | speed-up | points | agree |%s\n",
              with_base ? " forcescape wall s | a4f1e1a s | a4f1e1a peak MB | vs a4f1e1a | same points |" : "");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|%s\n",
              with_base ? "---:|---:|---:|---:|---|" : "");
  // The baseline's columns of one row (its binary runs the same case in a child of its own).
  auto base_cells = [&](const Case& c, const Measure& e) {
    if (!with_base) return std::string();
    const BaselineRow b = run_baseline(a, c.name);
    char buf[256];
    if (!b.ok)
      std::snprintf(buf, sizeof buf, " %.5f | (no such case) | | | |", e.wall);
    else
      std::snprintf(buf, sizeof buf, " %.5f | %.5f | %.0f | %.2fx | %s |", e.wall, b.seconds, b.peak_mb,
                    b.seconds / e.total, b.points == e.points ? "yes" : "NO");
    return std::string(buf);
  };
  for (const Case& c : cases) {
    if (!a.only.empty() && c.name.find(a.only) == std::string::npos) continue;
    const bool dims0 = c.name.ends_with("dims 0") || c.name.ends_with("(forcescape only)");
    const Measure e = in_child([&] { return c.run("forcescape", a.reps, a.threads); });
    Measure g{};
    const bool skip = dims0 || (c.large && a.skip_gudhi_large);
    if (!skip) g = in_child([&] { return c.run("gudhi", 1, 1); });
    const std::string base = base_cells(c, e);
    if (skip || !g.ok) {
      std::printf("| %s | %s | | | | %.5f | %.0f | %.0f | | %llu | |%s\n", c.name.c_str(),
                  dims0 ? "(forcescape only)" : (g.ok || skip ? "skipped" : "failed"), e.total, e.peak_mb,
                  e.input_mb, static_cast<unsigned long long>(e.points), base.c_str());
    } else {
      std::printf("| %s | %.3f | %.3f | %.3f | %.0f | %.5f | %.0f | %.0f | %.0fx | %llu | %s |%s\n",
                  c.name.c_str(), g.build, g.compute, g.total, g.peak_mb, e.total, e.peak_mb,
                  e.input_mb, g.total / e.total,
                  static_cast<unsigned long long>(e.points),
                  e.ok && g.hash == e.hash && g.points == e.points ? "yes" : "NO", base.c_str());
    }
    std::fflush(stdout);
  }
  if (!a.cli_dir.empty()) cli_benchmarks(a);
  return 0;
}
