// bench_grid3d: the 3D cubical engine (dims 0,1,2, one thread, compute only) against
// today's engine at commit a4f1e1a (bench_grid3d_baseline: this file built against that
// worktree's library) and GUDHI 3.7.1 (Debian; 128^3 and below, it is slow), on the same
// inputs in the same run (issue 13, items 2 and 6).
//
// Every (case, engine) is its own process, `bench_grid3d --child ENGINE KIND SIDE REPS`,
// run under /usr/bin/time: the peak resident memory is that process's own (field
// included: it is printed apart). Times are CPU seconds (user + system) of the compute
// call alone, the best of REPS. The parent checks that the diagrams agree (a hash of the
// sorted point multiset) and prints a Markdown table with ratios.
//
//   bench_grid3d [--sides 128,256] [--kinds smooth,noisy,packing] [--reps 3]
//                [--gudhi-max 128] [--no-baseline]
//   bench_grid3d --write-npy DIR [--sides ..] [--kinds ..]   fields for CubicalRipser
//   bench_grid3d --check-cr KIND SIDE FILE.csv               its diagram against ours
//   --cr TCUBICALRIPSER [--cr-fields DIR]: CubicalRipser (built outside the repository) in
//   the same run on the same fields (DIR/KIND_SIDE.npy, written if missing), its CPU time
//   (user + sys of its process), peak RSS and diagram (read back exactly from its .npy)
//
// Fields (float32, deterministic): smooth = white noise blurred by three box passes of
// radius 3 per axis, in [1, 2); noisy = the same plus uniform noise of 0.02 (about the
// field's own standard deviation); packing = the 8-bit voxelised sphere packing of
// bench_topology (its `grid` cases). --write-npy writes minus the field as float64 .npy:
// CubicalRipser's T-construction (tcubicalripser) of -f is the sublevel filtration whose
// pairs are ours negated (a voxel is a top cell; a lower cell enters with its earliest
// voxel in our superlevel order, with its smallest -f value there).
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <spawn.h>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "forcescape/synthetic/packing.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "../common/measure.hpp"
#ifndef BENCH_GRID3D_BASELINE
#include "gudhi_oracle.hpp"
#endif

extern char** environ;

namespace ft = forcescape::topology;
namespace fb = forcescape::bench;

namespace {

// ---- fields ------------------------------------------------------------------------

struct Field {
  std::vector<float> f;        // smooth / noisy
  std::vector<std::uint8_t> u;  // packing
  std::int64_t n = 0;
};

std::uint64_t splitmix(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
double uniform(std::uint64_t& s) { return static_cast<double>(splitmix(s) >> 11) * 0x1.0p-53; }

// In-place box blur of radius r along one axis (stride, count), clamped at the ends.
void box_axis(std::vector<float>& v, std::int64_t n, std::int64_t stride, int r) {
  std::vector<double> line(static_cast<std::size_t>(n));
  // Lines: every (i, j) of the two other axes.
  for (std::int64_t a = 0; a < n; ++a)
    for (std::int64_t b = 0; b < n; ++b) {
      std::int64_t base;
      if (stride == 1) base = n * (a + n * b);
      else if (stride == n) base = a + n * n * b;
      else base = a + n * b;
      for (std::int64_t i = 0; i < n; ++i) line[static_cast<std::size_t>(i)] = v[static_cast<std::size_t>(base + i * stride)];
      double acc = 0;
      auto at = [&](std::int64_t i) { return line[static_cast<std::size_t>(std::clamp<std::int64_t>(i, 0, n - 1))]; };
      for (std::int64_t i = -r; i <= r; ++i) acc += at(i);
      for (std::int64_t i = 0; i < n; ++i) {
        v[static_cast<std::size_t>(base + i * stride)] = static_cast<float>(acc / (2 * r + 1));
        acc += at(i + r + 1) - at(i - r);
      }
    }
}

Field make_field(const std::string& kind, std::int64_t n);

namespace fs = forcescape::synthetic;
// The 3D case of bench_topology: voxelised sphere packing, brightness rising near loaded
// contacts, 8-bit with noise (the same generator, so the rows can be set side by side).
std::vector<std::uint8_t> packing_volume(std::int64_t side) {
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
  std::vector<std::uint8_t> v(static_cast<std::size_t>(side * side * side), 4);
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
          v[static_cast<std::size_t>(x + side * (y + side * z))] =
              static_cast<std::uint8_t>(std::clamp(22 + 233 * sn * sn + noise, 0.0, 255.0));
        }
  }
  return v;
}

Field make_field(const std::string& kind, std::int64_t n) {
  Field F;
  F.n = n;
  if (kind == "packing") {
    F.u = packing_volume(n);
    return F;
  }
  if (kind != "smooth" && kind != "noisy") {
    std::fprintf(stderr, "unknown field kind %s\n", kind.c_str());
    std::exit(2);
  }
  const auto N = static_cast<std::size_t>(n * n * n);
  F.f.resize(N);
  std::uint64_t s = 0x5EED0000ull + static_cast<std::uint64_t>(n);
  for (auto& x : F.f) x = static_cast<float>(uniform(s));
  for (int pass = 0; pass < 3; ++pass)
    for (std::int64_t stride : {std::int64_t{1}, n, n * n}) box_axis(F.f, n, stride, 3);
  // Stretch to [1, 2): the blurred field has a small spread around 0.5.
  float lo = F.f[0], hi = F.f[0];
  for (float x : F.f) lo = std::min(lo, x), hi = std::max(hi, x);
  for (auto& x : F.f) x = 1.0f + (x - lo) / (hi - lo) * 0.999f;
  if (kind == "noisy") {
    std::uint64_t t = 0xA015Eull + static_cast<std::uint64_t>(n);
    for (auto& x : F.f) x += static_cast<float>(0.02 * uniform(t));
  }
  return F;
}

// ---- diagrams ----------------------------------------------------------------------

struct Pt {
  int dim;
  double b, d;
  bool essential;
  bool operator<(const Pt& o) const {
    return std::tie(dim, b, d, essential) < std::tie(o.dim, o.b, o.d, o.essential);
  }
  bool operator==(const Pt& o) const {
    return dim == o.dim && b == o.b && d == o.d && essential == o.essential;
  }
};

std::vector<Pt> points_of(const ft::Diagram& dg) {
  std::vector<Pt> p;
  p.reserve(dg.points.size());
  for (const auto& q : dg.points) p.push_back({q.dim, q.birth, q.essential ? 0.0 : q.death, q.essential});
  std::sort(p.begin(), p.end());
  return p;
}

std::uint64_t hash_of(const std::vector<Pt>& p) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* data, std::size_t k) {
    const auto* c = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < k; ++i) h = (h ^ c[i]) * 1099511628211ull;
  };
  for (const auto& q : p) {
    mix(&q.dim, sizeof q.dim);
    mix(&q.b, sizeof q.b);
    mix(&q.d, sizeof q.d);
    const char e = q.essential;
    mix(&e, 1);
  }
  return h;
}

ft::Diagram run_engine(const Field& F, unsigned threads) {
  ft::CubicalOptions opt;
  opt.dims = {0, 1, 2};
  opt.threads = threads;
  if (!F.u.empty()) return ft::cubical_persistence(ft::GridView<std::uint8_t>{F.u.data(), F.n, F.n, F.n}, opt);
  return ft::cubical_persistence(ft::GridView<float>{F.f.data(), F.n, F.n, F.n}, opt);
}

// One engine on one case, in this process: prints "cpu_seconds points hash input_mb".
int child(const std::string& engine, const std::string& kind, std::int64_t n, int reps) {
  Field F = make_field(kind, n);
  const double input_mb = fb::current_rss_mb();
  double best = 1e300;
  std::vector<Pt> pts;
  if (engine == "forcescape" || engine == "baseline") {
    for (int r = 0; r < reps; ++r) {
      const double t0 = fb::process_cpu_seconds();
      ft::Diagram d = run_engine(F, 1);
      best = std::min(best, fb::process_cpu_seconds() - t0);
      if (r + 1 == reps) pts = points_of(d);
    }
  } else if (engine == "gudhi") {
#ifndef BENCH_GRID3D_BASELINE
    namespace fo = forcescape::oracle;
    const double t0 = fb::process_cpu_seconds();
    std::vector<double> neg(static_cast<std::size_t>(n * n * n));
    for (std::size_t i = 0; i < neg.size(); ++i)
      neg[i] = F.u.empty() ? -static_cast<double>(F.f[i]) : -static_cast<double>(F.u[i]);
    std::vector<unsigned> shape(3, static_cast<unsigned>(n));
    fo::Bitmap b(shape, neg);
    std::vector<double>().swap(neg);
    Gudhi::persistent_cohomology::Persistent_cohomology<fo::Bitmap, fo::Field> pcoh(b, true);
    pcoh.init_coefficients(2);
    pcoh.compute_persistent_cohomology(0);
    best = fb::process_cpu_seconds() - t0;
    for (const auto& q : fo::superlevel_points(pcoh, 3, {0, 1, 2}, 0))
      pts.push_back({q.dim, q.birth, q.essential ? 0.0 : q.death, q.essential});
    std::sort(pts.begin(), pts.end());
#else
    return 2;
#endif
  } else {
    return 2;
  }
  std::printf("%.6f %zu %llu %.1f\n", best, pts.size(), static_cast<unsigned long long>(hash_of(pts)),
              input_mb);
  return 0;
}

// ---- the parent ----------------------------------------------------------------------
#ifndef BENCH_GRID3D_BASELINE

struct Result {
  bool ok = false;
  double seconds = 0, peak_mb = 0, input_mb = 0;
  std::size_t points = 0;
  unsigned long long hash = 0;
};

Result spawn_child(const std::string& exe, const std::string& engine, const std::string& kind,
                   std::int64_t n, int reps, const std::string& tmp) {
  const std::string out = tmp + "/child.out", stats = tmp + "/child.time";
  std::vector<std::string> argv{"/usr/bin/time", "-f", "%M", "-o", stats, exe, "--child", engine,
                                kind, std::to_string(n), std::to_string(reps)};
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  Result r;
  const int rc = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return r;
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return r;
  std::ifstream o(out);
  const auto t = fb::read_gnu_time(stats);
  if (!(o >> r.seconds >> r.points >> r.hash >> r.input_mb) || t.fields < 1) return r;
  r.peak_mb = t.peak_mb;
  r.ok = true;
  return r;
}

bool read_cr_npy(std::ifstream& in, const std::string& file, std::vector<Pt>& cr);

// CubicalRipser (tcubicalripser, built outside the repository) on the field's .npy
// (written there if missing), under /usr/bin/time: CPU s = user + sys of the whole
// process (reading the .npy included), its peak RSS, and the hash of its diagram read
// back exactly from its .npy output.
Result spawn_cr(const std::string& cr_exe, const std::string& field_npy, const std::string& tmp) {
  const std::string out = tmp + "/cr.npy", stats = tmp + "/cr.time", log = tmp + "/cr.log";
  std::vector<std::string> argv{"/usr/bin/time", "-f", "%M %U %S", "-o", stats, cr_exe, "--maxdim", "2",
                                "--output", out, field_npy};
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  Result r;
  const int rc = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return r;
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return r;
  const auto t = fb::read_gnu_time(stats);
  if (t.fields < 3) return r;
  std::ifstream in(out, std::ios::binary);
  std::vector<Pt> pts;
  if (!in || !read_cr_npy(in, out, pts)) return r;
  std::sort(pts.begin(), pts.end());
  r.seconds = t.cpu();
  r.peak_mb = t.peak_mb;
  r.points = pts.size();
  r.hash = hash_of(pts);
  r.ok = true;
  return r;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  std::string x;
  while (std::getline(ss, x, ',')) v.push_back(x);
  return v;
}

void write_npy(const std::string& path, const Field& F) {
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (" + std::to_string(F.n) + ", " +
                       std::to_string(F.n) + ", " + std::to_string(F.n) + "), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::ofstream o(path, std::ios::binary);
  o.write("\x93NUMPY\x01\x00", 8);
  const auto len = static_cast<std::uint16_t>(header.size());
  o.put(static_cast<char>(len & 0xFF));
  o.put(static_cast<char>(len >> 8));
  o << header;
  const std::size_t N = static_cast<std::size_t>(F.n * F.n * F.n);
  std::vector<double> buf(std::size_t{1} << 20);
  for (std::size_t i = 0; i < N; i += buf.size()) {
    const std::size_t k = std::min(buf.size(), N - i);
    for (std::size_t j = 0; j < k; ++j)
      buf[j] = F.u.empty() ? -static_cast<double>(F.f[i + j]) : -static_cast<double>(F.u[i + j]);
    o.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(k * sizeof(double)));
  }
}

// CubicalRipser's --output x.npy: float64 rows (dim, birth, death, 6 locations), exact
// values, negated onto our convention (essential: death = its threshold, huge), appended
// to cr unsorted. Returns false with a message on stderr.
bool read_cr_npy(std::ifstream& in, const std::string& file, std::vector<Pt>& cr) {
  {
    char magic[10];
    in.read(magic, 10);
    const std::size_t hl = static_cast<unsigned char>(magic[8]) | (static_cast<std::size_t>(static_cast<unsigned char>(magic[9])) << 8);
    std::string header(hl, ' ');
    in.read(header.data(), static_cast<std::streamsize>(hl));
    std::size_t rows = 0, cols = 0;
    const auto sh = header.find("'shape': (");
    if (!in || std::memcmp(magic, "\x93NUMPY\x01", 7) != 0 || header.find("'<f8'") == std::string::npos ||
        sh == std::string::npos || std::sscanf(header.c_str() + sh + 10, "%zu, %zu", &rows, &cols) != 2 || cols < 3) {
      std::fprintf(stderr, "%s: not a float64 (n, k>=3) .npy\n", file.c_str());
      return false;
    }
    std::vector<double> row(cols);
    for (std::size_t i = 0; i < rows; ++i) {
      if (!in.read(reinterpret_cast<char*>(row.data()), static_cast<std::streamsize>(cols * sizeof(double)))) {
        std::fprintf(stderr, "%s: row %zu: file ends\n", file.c_str(), i);
        return false;
      }
      const bool essential = !std::isfinite(row[2]) || std::fabs(row[2]) > 1e300;
      cr.push_back({static_cast<int>(row[0]), -row[1], essential ? 0.0 : -row[2], essential});
    }
  }
  return true;
}

// CubicalRipser's CSV (dim,birth,death per line; essential: death = its threshold, huge)
// or .npy output negated onto our convention, against our diagram of the same field.
int check_cr(const std::string& kind, std::int64_t n, const std::string& file) {
  const Field F = make_field(kind, n);
  const auto ours = points_of(run_engine(F, 1));
  std::ifstream in(file);
  if (!in) {
    std::fprintf(stderr, "%s: cannot open\n", file.c_str());
    return 2;
  }
  std::vector<Pt> cr;
  const bool npy = file.size() > 4 && file.compare(file.size() - 4, 4, ".npy") == 0;
  if (npy && !read_cr_npy(in, file, cr)) return 2;
  std::string line;
  std::size_t lineno = 0;
  while (!npy && std::getline(in, line)) {
    ++lineno;
    int dim = 0;
    double b = 0, d = 0;
    if (std::sscanf(line.c_str(), "%d,%lf,%lf", &dim, &b, &d) != 3) {
      std::fprintf(stderr, "%s:%zu: not dim,birth,death\n", file.c_str(), lineno);
      return 2;
    }
    const bool essential = !std::isfinite(d) || std::fabs(d) > 1e300;
    cr.push_back({dim, -b, essential ? 0.0 : -d, essential});
  }
  std::sort(cr.begin(), cr.end());
  std::map<int, std::array<std::size_t, 2>> per_dim;
  for (const auto& p : ours) per_dim[p.dim][0]++;
  for (const auto& p : cr) per_dim[p.dim][1]++;
  for (const auto& [d, c] : per_dim) std::printf("dim %d: forcescape %zu points, CubicalRipser %zu\n", d, c[0], c[1]);
  // CubicalRipser's CSV has 6 significant digits: compare with that rounding (exact
  // with its .npy output).
  auto round6 = [npy](double x) {
    if (npy) return x;
    char b[64];
    std::snprintf(b, sizeof b, "%.6g", x);
    return std::strtod(b, nullptr);
  };
  std::vector<Pt> ours6;
  for (auto p : ours) ours6.push_back({p.dim, round6(p.b), round6(p.d), p.essential});
  std::vector<Pt> cr6;
  for (auto p : cr) cr6.push_back({p.dim, round6(p.b), round6(p.d), p.essential});
  std::sort(ours6.begin(), ours6.end());
  std::sort(cr6.begin(), cr6.end());
  const bool same = ours6 == cr6;
  std::printf("%s %lld^3: diagrams %s (%zu points, %s)\n", kind.c_str(), static_cast<long long>(n),
              same ? "identical" : "DIFFER", ours6.size(),
              npy ? "exact values" : "compared at CubicalRipser's 6 printed digits");
  return same ? 0 : 1;
}

struct Options {
  std::vector<std::string> sides{"128", "256"}, kinds{"smooth", "noisy", "packing"};
  int reps = 3;
  std::int64_t gudhi_max = 128;
  bool baseline = true;
  std::string npy_dir, cr_exe, cr_dir = "/tmp";
};

// The options into o; returns -1 to go on, else main's exit code (--check-cr runs here).
int parse_options(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", s.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (s == "--sides") o.sides = split(next());
    else if (s == "--kinds") o.kinds = split(next());
    else if (s == "--reps") o.reps = std::max(1, std::atoi(next().c_str()));
    else if (s == "--gudhi-max") o.gudhi_max = std::atoll(next().c_str());
    else if (s == "--no-baseline") o.baseline = false;
    else if (s == "--write-npy") o.npy_dir = next();
    else if (s == "--cr") o.cr_exe = next();
    else if (s == "--cr-fields") o.cr_dir = next();
    else if (s == "--check-cr" && i + 3 < argc) {
      const std::string kind = argv[i + 1];
      return check_cr(kind, std::atoll(argv[i + 2]), argv[i + 3]);
    } else {
      std::fprintf(stderr,
                   "usage: bench_grid3d [--sides 128,256] [--kinds smooth,noisy,packing] [--reps 3]\n"
                   "                    [--gudhi-max 128] [--no-baseline] [--cr TCUBICALRIPSER [--cr-fields DIR]]\n"
                   "       bench_grid3d --write-npy DIR [--sides ..] [--kinds ..]\n"
                   "       bench_grid3d --check-cr KIND SIDE CUBICALRIPSER.csv\n");
      return 2;
    }
  }
  return -1;
}

// --write-npy: every field as .npy for CubicalRipser.
int write_fields(const Options& o) {
  for (const auto& side : o.sides)
    for (const auto& kind : o.kinds) {
      const auto path = o.npy_dir + "/" + kind + "_" + side + ".npy";
      write_npy(path, make_field(kind, std::atoll(side.c_str())));
      std::printf("%s\n", path.c_str());
    }
  return 0;
}

// One row of the table: every engine on one field, each in its own process. Returns
// whether their diagrams agree.
bool table_row(const Options& o, const std::string& self, const std::string& base_exe,
               const std::string& side, const std::string& kind, const char* tmp) {
  const bool cr = !o.cr_exe.empty();
  const std::int64_t n = std::atoll(side.c_str());
  const Result ours = spawn_child(self, "forcescape", kind, n, o.reps, tmp);
  Result base, gudhi;
  if (o.baseline) base = spawn_child(base_exe, "baseline", kind, n, kind == "packing" ? 1 : o.reps, tmp);
  if (n <= o.gudhi_max) gudhi = spawn_child(self, "gudhi", kind, n, 1, tmp);
  Result crr;
  if (cr) {
    const std::string field = o.cr_dir + "/" + kind + "_" + side + ".npy";
    if (access(field.c_str(), R_OK) != 0) write_npy(field, make_field(kind, n));
    crr = spawn_cr(o.cr_exe, field, tmp);
  }
  bool agree = ours.ok && (!cr || crr.ok);
  if (base.ok) agree = agree && base.hash == ours.hash;
  if (gudhi.ok) agree = agree && gudhi.hash == ours.hash;
  if (crr.ok) agree = agree && crr.hash == ours.hash;
  auto cell = [](const Result& r) {
    char b[64];
    if (!r.ok) return std::string("| - | - ");
    std::snprintf(b, sizeof b, "| %.2f | %.0f ", r.seconds, r.peak_mb);
    return std::string(b);
  };
  auto ratio = [&](const Result& r) {
    char b[32];
    if (!r.ok || !ours.ok) return std::string("| - ");
    std::snprintf(b, sizeof b, "| %.2fx ", r.seconds / ours.seconds);
    return std::string(b);
  };
  char head[160];
  std::snprintf(head, sizeof head, "| %s %s^3 | %.2f | %.0f (%.0f) ", kind.c_str(), side.c_str(),
                ours.seconds, ours.peak_mb, ours.input_mb);
  const std::string crcols = cr ? cell(crr) + ratio(crr) : std::string();
  std::printf("%s%s%s%s%s%s| %zu | %s |\n", head, cell(base).c_str(), ratio(base).c_str(), cell(gudhi).c_str(),
              ratio(gudhi).c_str(), crcols.c_str(), ours.points, agree ? "yes" : "NO");
  std::fflush(stdout);
  return agree;
}

// The table: a row per (side, kind), the engines run side by side.
int run_table(const Options& o, const std::string& self) {
  const std::string dir = self.substr(0, self.find_last_of('/') + 1);
  const std::string base_exe = dir + "bench_grid3d_baseline";
  if (o.baseline && access(base_exe.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "%s not built (configure with FORCESCAPE_BASELINE_DIR), or --no-baseline\n",
                 base_exe.c_str());
    return 2;
  }
  char tmpl[] = "/tmp/bench_grid3d.XXXXXX";
  const char* tmp = mkdtemp(tmpl);
  if (!tmp) return 2;
  std::printf("one thread, compute only, CPU s (user+sys), best of %d; peak = max RSS of the process, "
              "field included (input column); load average at start %.2f\n\n",
              o.reps, fb::load_average());
  const bool cr = !o.cr_exe.empty();
  std::printf("| field | forcescape s | MB (input) | a4f1e1a s | MB | speed-up | GUDHI 3.7.1 s | MB | ratio | %s"
              "points | agree |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|%s---:|---|\n",
              cr ? "CubicalRipser s | MB | ratio | " : "", cr ? "---:|---:|---:|" : "");
  int bad = 0;
  for (const auto& side : o.sides)
    for (const auto& kind : o.kinds)
      if (!table_row(o, self, base_exe, side, kind, tmp)) ++bad;
  std::printf("\nload average at end %.2f\n", fb::load_average());
  std::string cmd = std::string("rm -rf ") + tmp;
  if (std::system(cmd.c_str()) != 0) return 2;
  return bad == 0 ? 0 : 1;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 6 && std::string(argv[1]) == "--child")
    return child(argv[2], argv[3], std::atoll(argv[4]), std::max(1, std::atoi(argv[5])));
#ifdef BENCH_GRID3D_BASELINE
  std::fprintf(stderr, "bench_grid3d_baseline: only --child ENGINE KIND SIDE REPS\n");
  return 2;
#else
  Options o;
  if (const int code = parse_options(argc, argv, o); code >= 0) return code;
  if (!o.npy_dir.empty()) return write_fields(o);
  return run_table(o, argv[0]);
#endif
}
