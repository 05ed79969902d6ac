// Shared helpers for the correlate tests: deterministic series, temp files, Rscript.
#pragma once
#include <gtest/gtest.h>

#include "../support/require.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace fc_test {

// Platform-independent standard normals (Box-Muller on mt19937_64's exact stream).
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : g_(seed) {}
  double operator()() {
    const double u1 = (static_cast<double>(g_() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = static_cast<double>(g_() >> 11) * 0x1.0p-53;
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
  }
  double uniform() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 g_;
};

// AR(1): x_t = phi x_{t-1} + e_t, plus an offset so the mean is not zero.
inline std::vector<double> ar1(std::size_t n, double phi, std::uint64_t seed, double offset = 3.0) {
  Normal z(seed);
  std::vector<double> x(n);
  double v = 0;
  for (std::size_t i = 0; i < n; ++i) {
    v = phi * v + z();
    x[i] = offset + v;
  }
  return x;
}

inline std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() /
           ("forcescape_correlate_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

inline void write_column(const std::filesystem::path& p, const std::vector<double>& v,
                         const std::string& header = "") {
  std::ofstream o(p);
  if (!header.empty()) o << header << "\n";
  char buf[64];
  for (double x : v) {
    if (std::isnan(x)) {
      o << "NA\n";
      continue;
    }
    std::snprintf(buf, sizeof buf, "%.17g", x);
    o << buf << "\n";
  }
}

inline std::vector<double> read_numbers(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<double> v;
  std::string s;
  while (in >> s) v.push_back(s == "NA" ? std::nan("") : std::stod(s));
  return v;
}

inline std::string rscript() {
  const std::string r = FORCESCAPE_RSCRIPT;
  return (!r.empty() && std::filesystem::exists(r)) ? r : std::string();
}

// Runs an R program; returns false (with the reason in `why`) if R failed.
inline bool run_r(const std::filesystem::path& dir, const std::string& program, std::string& why) {
  const auto script = dir / "oracle.R";
  std::ofstream(script) << program;
  std::ostringstream cmd;  // (a stream: GCC 12 warns falsely on "lit" + std::string chains)
  cmd << "'" << rscript() << "' --vanilla '" << script.string() << "' > '" << (dir / "r.log").string()
      << "' 2>&1";
  if (std::system(cmd.str().c_str()) != 0) {
    std::ifstream log(dir / "r.log");
    std::stringstream ss;
    ss << log.rdbuf();
    why = ss.str();
    return false;
  }
  return true;
}

inline std::string shared_data(const std::string& rel) {
  const std::filesystem::path p = std::filesystem::path(FORCESCAPE_SHARED_DATA) / rel;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

}  // namespace fc_test
