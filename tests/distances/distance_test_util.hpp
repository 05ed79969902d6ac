// Shared helpers for the distance tests and benchmarks: seeded diagram generators and
// the python oracle (GUDHI / POT through /usr/bin/python3).
#pragma once
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "forcescape/topology/diagram.hpp"

namespace fstest {

using forcescape::topology::Diagram;
using forcescape::topology::PersistencePoint;

inline PersistencePoint pt(double b, double d, int dim = 0, bool ess = false) {
  PersistencePoint p;
  p.birth = b;
  p.death = d;
  p.dim = dim;
  p.essential = ess;
  return p;
}

// n points with birth uniform in [0, scale], lifespan uniform in (0, birth].
inline Diagram random_diagram(std::mt19937_64& rng, std::size_t n, double scale = 1.0,
                              int dim = 0) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Diagram d;
  for (std::size_t i = 0; i < n; ++i) {
    const double b = scale * u(rng);
    double dd = b * u(rng);
    if (dd >= b) dd = 0;
    auto p = pt(b, dd, dim);
    p.birth_cell = static_cast<std::int64_t>(i);
    p.death_cell = static_cast<std::int64_t>(i);
    d.points.push_back(p);
  }
  return d;
}

// Integer-valued (8-bit image-like) diagram: many exact duplicates.
inline Diagram integer_diagram(std::mt19937_64& rng, std::size_t n, int levels = 16) {
  std::uniform_int_distribution<int> u(0, levels - 1);
  Diagram d;
  while (d.points.size() < n) {
    int b = u(rng), dd = u(rng);
    if (b == dd) continue;
    if (b < dd) std::swap(b, dd);
    d.points.push_back(pt(b, dd));
  }
  return d;
}

// The "next frame": every point moved by up to sigma (keeping birth > death), a fraction
// `churn` removed and as many new points added; cells kept for the identity matching.
inline Diagram next_frame(std::mt19937_64& rng, const Diagram& d, double sigma, double churn,
                          double scale = 1.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), v(0.0, 1.0);
  Diagram out;
  std::int64_t next_cell = 1 << 30;
  for (const auto& p : d.points) {
    if (v(rng) < churn) continue;
    auto q = p;
    q.birth += sigma * u(rng);
    q.death += sigma * u(rng);
    if (q.death < 0) q.death = 0;
    if (q.birth <= q.death) q.birth = q.death + sigma * 0.5 * (1 + v(rng));
    out.points.push_back(q);
  }
  const std::size_t add = d.points.size() - out.points.size();
  auto extra = random_diagram(rng, add, scale, d.points.empty() ? 0 : d.points[0].dim);
  for (auto& p : extra.points) {
    p.birth_cell = p.death_cell = next_cell++;
    out.points.push_back(p);
  }
  return out;
}

inline Diagram scaled(const Diagram& d, double s) {
  Diagram o = d;
  for (auto& p : o.points) p.birth *= s, p.death *= s;
  return o;
}

// Smoothed white noise (two box blurs of radius r), side x side.
inline std::vector<float> smooth_field(std::mt19937_64& rng, int side, const std::vector<float>* base,
                         double change, std::vector<float>* noise_out) {
  std::normal_distribution<float> g(0, 1);
  const auto n = static_cast<std::size_t>(side) * static_cast<std::size_t>(side);
  std::vector<float> noise(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float fresh = g(rng);
    noise[i] = base ? static_cast<float>((*base)[i] * std::sqrt(1 - change * change) + change * fresh) : fresh;
  }
  if (noise_out) *noise_out = noise;
  const int r = 2;
  std::vector<float> tmp(n);
  for (int pass = 0; pass < 2; ++pass) {
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x) {
        float s = 0;
        for (int k = -r; k <= r; ++k) s += noise[static_cast<std::size_t>(y) * side + std::clamp(x + k, 0, side - 1)];
        tmp[static_cast<std::size_t>(y) * side + x] = s / (2 * r + 1);
      }
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x) {
        float s = 0;
        for (int k = -r; k <= r; ++k) s += tmp[static_cast<std::size_t>(std::clamp(y + k, 0, side - 1)) * side + x];
        noise[static_cast<std::size_t>(y) * side + x] = s / (2 * r + 1);
      }
  }
  for (auto& v : noise) v += 10.0f;  // above the floor 0
  return noise;
}

// Two consecutive synthetic frames: smoothed noise, and the same noise changed by
// `change` (correlation sqrt(1 - change^2)) before smoothing. Values are >= 0.
inline std::pair<std::vector<float>, std::vector<float>> frame_pair(std::mt19937_64& rng, int side,
                                                                    double change) {
  std::vector<float> noise;
  auto f0 = smooth_field(rng, side, nullptr, 0, &noise);
  auto f1 = smooth_field(rng, side, &noise, change, nullptr);
  return {std::move(f0), std::move(f1)};
}

// Batch of oracle queries, evaluated by one run of oracle_gudhi.py.
struct OracleBatch {
  struct Case {
    Diagram a, b;
    int dim;
    double q;
  };
  std::vector<Case> cases;
  std::string solver = "emd";  // q > 3: "emd" = POT's ot.emd2, "lsa" = scipy's exact assignment
  void add(const Diagram& a, const Diagram& b, int dim, double q) { cases.push_back({a, b, dim, q}); }

  // Returns false (with why set) when the oracle cannot run; `missing` is then true when
  // it could not start for want of its python modules (exit 77), false when it failed.
  bool run(std::vector<double>& out, std::string& why, bool* missing = nullptr) const {
    if (missing) *missing = false;
    namespace fs = std::filesystem;
    const auto dir = fs::temp_directory_path() /
                     ("fs_dist_oracle_" + std::to_string(std::random_device{}()));
    fs::create_directories(dir);
    const auto in = dir / "pairs.txt", res = dir / "values.txt";
    {
      std::ofstream f(in);
      char buf[64];
      for (const auto& c : cases) {
        auto pts = [&](const Diagram& d) {
          std::vector<const PersistencePoint*> v;
          for (const auto& p : d.points)
            if (p.dim == c.dim) v.push_back(&p);
          return v;
        };
        const auto pa = pts(c.a), pb = pts(c.b);
        if (std::isinf(c.q))
          f << "inf";
        else
          f << c.q;
        f << ' ' << pa.size() << ' ' << pb.size() << '\n';
        for (const auto* v : {&pa, &pb})
          for (const auto* p : *v) {
            std::snprintf(buf, sizeof buf, "%.17g %.17g\n", p->birth, p->death);
            f << buf;
          }
      }
    }
    const std::string cmd = std::string(FORCESCAPE_PYTHON) + " " + FORCESCAPE_ORACLE_SCRIPT +
                            " " + in.string() + " " + res.string() + " " + solver;
    const int rc = std::system(cmd.c_str());
    if (rc != 0) {
      const bool absent = rc != -1 && WIFEXITED(rc) && WEXITSTATUS(rc) == 77;
      if (missing) *missing = absent;
      why = "oracle (" + cmd + ") exited with " + std::to_string(rc) +
            (absent ? " (python3-gudhi / python3-pot / python3-numpy missing)" : "");
      fs::remove_all(dir);
      return false;
    }
    std::ifstream f(res);
    out.clear();
    std::string tok;
    while (f >> tok) out.push_back(std::strtod(tok.c_str(), nullptr));
    fs::remove_all(dir);
    if (out.size() != cases.size()) {
      why = "oracle returned " + std::to_string(out.size()) + " values for " +
            std::to_string(cases.size()) + " cases";
      return false;
    }
    return true;
  }
};

inline double rel_diff(double x, double y) {
  const double m = std::max(std::fabs(x), std::fabs(y));
  return m == 0 ? 0 : std::fabs(x - y) / m;
}

}  // namespace fstest
