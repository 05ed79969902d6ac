// Timing, forked children and the GUDHI / Hera / POT anchors (anchors.hpp).
#include "anchors.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>

#include "../common/measure.hpp"
#include "gudhi_oracle.hpp"  // tests/topology: GUDHI's constructions, superlevel convention
#include "hera_oracle.hpp"   // tests/distances: Hera's wasserstein_dist wrapper

namespace fo = forcescape::oracle;
namespace ft = forcescape::topology;

namespace forcescape::perf {

double time_ms(const std::function<void()>& f, bool always3) {
  std::vector<double> t;
  for (int i = 0; i < 3; ++i) {
    const double t0 = bench::process_cpu_seconds();
    f();
    t.push_back(1e3 * (bench::process_cpu_seconds() - t0));
    if (t[0] >= 1000 && !always3) break;
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

std::optional<std::vector<double>> in_child(const std::function<std::vector<double>()>& f, int limit_s) {
  // The limit is wall time, watched by the parent: an RLIMIT_CPU in the child would arm a
  // process-wide CPU timer, and Linux then reads CLOCK_PROCESS_CPUTIME_ID from the timer's
  // tick-updated sample (sub-millisecond runs measured as 0).
  int fd[2];
  if (pipe(fd) != 0) return std::nullopt;
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) {
    close(fd[0]);
    close(fd[1]);
    return std::nullopt;
  }
  if (pid == 0) {
    close(fd[0]);
    const auto v = f();
    const std::size_t n = v.size();
    ssize_t ok = write(fd[1], &n, sizeof n);
    if (ok == static_cast<ssize_t>(sizeof n) && n > 0) ok = write(fd[1], v.data(), n * sizeof(double));
    close(fd[1]);
    std::fflush(stderr);
    _exit(ok >= 0 ? 0 : 1);
  }
  close(fd[1]);
  std::vector<char> buf;
  char tmp[4096];
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(limit_s);
  bool killed = false;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      kill(pid, SIGKILL);  // our own child, by its id
      killed = true;
      break;
    }
    pollfd pf{fd[0], POLLIN, 0};
    if (poll(&pf, 1, static_cast<int>(std::min<long long>(left, 1000))) <= 0) continue;
    const ssize_t r = read(fd[0], tmp, sizeof tmp);
    if (r <= 0) break;
    buf.insert(buf.end(), tmp, tmp + r);
  }
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (killed || !WIFEXITED(status) || WEXITSTATUS(status) != 0 || buf.size() < sizeof(std::size_t)) return std::nullopt;
  std::size_t n = 0;
  std::copy_n(buf.data(), sizeof n, reinterpret_cast<char*>(&n));
  if (buf.size() != sizeof n + n * sizeof(double)) return std::nullopt;
  std::vector<double> v(n);
  std::copy_n(buf.data() + sizeof n, n * sizeof(double), reinterpret_cast<char*>(v.data()));
  return v;
}

Anchor gudhi_cubical(const std::vector<double>& values, std::int64_t nx, std::int64_t ny, ft::DimSet dims,
                     const ft::Diagram& engine) {
  Anchor a;
  const std::vector<unsigned> shape{static_cast<unsigned>(nx), static_cast<unsigned>(ny)};
  fo::Points pts;
  a.ms = time_ms([&] {
    std::vector<double> neg(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) neg[i] = -values[i];
    fo::Bitmap b(shape, neg);
    Gudhi::persistent_cohomology::Persistent_cohomology<fo::Bitmap, fo::Field> pcoh(b, true);
    pcoh.init_coefficients(2);
    pcoh.compute_persistent_cohomology(0);
    pts = fo::superlevel_points(pcoh, 2, dims, 0);
  });
  a.ok = true;
  a.agrees = fo::from_diagram(engine) == fo::restrict_dims(pts, dims);
  return a;
}

Anchor gudhi_flag(const ft::WeightedGraph& g, ft::DimSet dims, double floor, const ft::Diagram& engine) {
  Anchor a;
  fo::Points pts;
  a.ms = time_ms([&] {
    fo::SimplexTree st;
    fo::build_flag_simplex_tree(st, g, std::max(dims.max_dim(), 0));
    Gudhi::persistent_cohomology::Persistent_cohomology<fo::SimplexTree, fo::Field> pcoh(st, true);
    pcoh.init_coefficients(2);
    pcoh.compute_persistent_cohomology(0);
    pts = fo::superlevel_points(pcoh, std::max(st.dimension(), 0), dims, floor);
  });
  a.ok = true;
  a.agrees = fo::from_diagram(engine) == pts;
  return a;
}

namespace {
fstest::HeraPoints hera_points(const ft::Diagram& d, int dim) {
  fstest::HeraPoints v;
  for (const auto& p : d.points)
    if (p.dim == dim) v.emplace_back(p.birth, p.death);
  return v;
}
}  // namespace

Anchor hera_w2(const ft::Diagram& a, const ft::Diagram& b, int dim, double delta, int limit_s) {
  Anchor r;
  const auto A = hera_points(a, dim), B = hera_points(b, dim);
  const auto out = in_child(
      [&] {
        double v = 0;
        const double ms = time_ms([&] { v = fstest::hera_wasserstein(A, B, 2, delta); });
        return std::vector<double>{ms, v};
      },
      limit_s);
  if (!out || out->size() != 2) {
    r.note = "not finished in " + std::to_string(limit_s) + " s (wall)";
    return r;
  }
  r.ok = true;
  r.ms = (*out)[0];
  r.value = (*out)[1];
  return r;
}

std::size_t PotBatch::add(const ft::Diagram& a, const ft::Diagram& b, int dim) {
  std::vector<double> v{0, 0};
  for (const auto* d : {&a, &b}) {
    for (const auto& p : d->points)
      if (p.dim == dim) {
        v.push_back(p.birth);
        v.push_back(p.death);
        v[d == &a ? 0 : 1] += 1;
      }
  }
  pairs_.push_back(std::move(v));
  return pairs_.size() - 1;
}

void PotBatch::run() {
  results_.assign(pairs_.size(), {});
  if (pairs_.empty()) return;
  const auto file = std::filesystem::temp_directory_path() /
                    ("fs_perf_pot_" + std::to_string(getpid()) + "_" + std::to_string(std::random_device{}()) + ".txt");
  {
    std::ofstream f(file);
    f << pairs_.size() << '\n';
    char buf[64];
    for (const auto& v : pairs_) {
      f << static_cast<long long>(v[0]) << ' ' << static_cast<long long>(v[1]) << '\n';
      for (std::size_t i = 2; i + 1 < v.size(); i += 2) {
        std::snprintf(buf, sizeof buf, "%.17g %.17g\n", v[i], v[i + 1]);
        f << buf;
      }
    }
  }
  const std::string cmd = std::string(FORCESCAPE_PYTHON) + " " + FORCESCAPE_POT_BATCH + " " + file.string() + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) {
    status_ = "could not start " FORCESCAPE_PYTHON;
    return;
  }
  char line[512];
  std::size_t i = 0;
  while (std::fgets(line, sizeof line, p)) {
    double ms = 0, v = 0;
    int conv = 0;
    if (i < results_.size() && std::sscanf(line, "%lf %lf %d", &ms, &v, &conv) == 3) {
      results_[i].ok = conv == 1;
      results_[i].ms = ms;
      results_[i].value = v;
      if (!conv) results_[i].note = "POT did not converge";
      ++i;
    } else if (status_.empty()) {
      status_ = line;  // the first line of an error (missing module, ...)
      while (!status_.empty() && (status_.back() == '\n' || status_.back() == '\r')) status_.pop_back();
    }
  }
  pclose(p);
  std::filesystem::remove(file);
  if (i == results_.size()) status_.clear();
}

}  // namespace forcescape::perf
