// The resource budget (budget.hpp).
#include "forcescape/io/budget.hpp"

#include "forcescape/topology/flag_persistence.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <vector>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace forcescape::io {

namespace {
std::atomic<std::uint64_t> g_budget{0};

constexpr const char* kHowToRaise =
    "raise it with --memory-budget SIZE (any command) or FORCESCAPE_MEMORY_BUDGET=SIZE, e.g. 16G";
}  // namespace

std::uint64_t machine_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  std::uint64_t bytes = pages > 0 && page > 0 ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page)
                                              : (std::uint64_t{4} << 30);
  // A container's limit (cgroup v2, then v1) when it is smaller.
  for (const char* f : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(f);
    unsigned long long v = 0;
    if (in >> v && v > 0 && v < bytes) bytes = v;
  }
  return bytes;
}

std::uint64_t parse_memory_size(std::string_view text) {
  std::string s(text);
  while (!s.empty() && (s.back() == 'B' || s.back() == 'b')) s.pop_back();  // "2GB", "512MiB" -> "2G"
  if (s.size() >= 2 && (s.back() == 'i' || s.back() == 'I')) s.pop_back();
  double mult = 1;
  if (!s.empty()) {
    switch (s.back()) {
      case 'k': case 'K': mult = 1024.0; break;
      case 'm': case 'M': mult = 1024.0 * 1024; break;
      case 'g': case 'G': mult = 1024.0 * 1024 * 1024; break;
      case 't': case 'T': mult = 1024.0 * 1024 * 1024 * 1024; break;
      default: break;
    }
    if (mult != 1) s.pop_back();
  }
  char* end = nullptr;
  const double v = s.empty() ? -1 : std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v) || v <= 0 || v * mult >= 1.8e19)
    throw std::invalid_argument("memory size " + quote(text) +
                                " is not a positive size in bytes with an optional K, M, G or T suffix (e.g. 8G)");
  return static_cast<std::uint64_t>(v * mult);
}

std::string format_bytes(double b) {
  const char* units[] = {"bytes", "KB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (b >= 1024 && u < 6) b /= 1024, ++u;
  char buf[64];
  if (u == 0) std::snprintf(buf, sizeof buf, "%.0f bytes", b);
  else std::snprintf(buf, sizeof buf, b < 10 ? "%.1f %s" : "%.0f %s", b, units[u]);
  return buf;
}

void set_memory_budget(std::uint64_t bytes) { g_budget.store(bytes); }

std::uint64_t memory_budget() {
  if (const std::uint64_t b = g_budget.load()) return b;
  if (const char* env = std::getenv("FORCESCAPE_MEMORY_BUDGET"); env && *env) {
    try {
      return parse_memory_size(env);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("FORCESCAPE_MEMORY_BUDGET: ") + e.what());
    }
  }
  return machine_memory_bytes() / 4;
}

void check_memory_budget(const std::string& file, const std::string& what, double estimate) {
  const std::uint64_t budget = memory_budget();
  if (!(estimate > static_cast<double>(budget))) return;
  std::string msg = file.empty() ? std::string() : file + ": ";
  msg += what + " needs about " + format_bytes(estimate) + " (estimate), above the memory budget of " +
         format_bytes(static_cast<double>(budget)) + "; " + kHowToRaise;
  throw BudgetError(msg);
}

std::uint64_t max_line_bytes() {
  return std::clamp<std::uint64_t>(memory_budget() / 256, std::uint64_t{1} << 20, memory_budget());
}

BudgetError line_too_long(const std::string& file, std::int64_t line, std::uint64_t bytes) {
  std::string msg = file + ":" + std::to_string(line) + ": line longer than " +
                    format_bytes(static_cast<double>(bytes)) +
                    " (1/256 of the memory budget of " + format_bytes(static_cast<double>(memory_budget())) +
                    "; not a text table or dump?); " + kHowToRaise;
  return BudgetError(msg);
}

// Calibrated with `diagram image` peak RSS (ru_maxrss, above the 20 MB of a 16 x 16
// image) on 512^2 .. 4096^2 noise and checkerboards (docs/imaging.md, "Memory budget
// calibration"): at most 33 bytes a pixel with dim 0 only and 87 with dim 1 (the dual
// pass; a checkerboard, the most points), output diagram included; about 10 % above
// both. (The former 48 and 80: dim 0 overestimated 1.5-2.3x, a 2048^2 or 4096^2
// checkerboard with dim 1 needed 4 % more than its estimate.)
double estimate_cubical_bytes(std::uint64_t pixels, bool dim1) {
  return static_cast<double>(pixels) * (dim1 ? 96.0 : 36.0) + 16.0 * 1024 * 1024;
}

FlagBounds flag_bounds(const topology::WeightedGraph& g) {
  FlagBounds b;
  b.edges = static_cast<double>(g.edges.size());
  // Degrees by counting when the ids are small and non-negative (particle ids: O(edges),
  // no sort; this ran for 30% of a 50,000-disk `diagram graph`), else by sorting.
  std::int64_t lo = 0, hi = -1;
  for (const auto& e : g.edges) lo = std::min({lo, e.u, e.v}), hi = std::max({hi, e.u, e.v});
  const auto add = [&](double du, double dv) {
    const double m = std::min(du, dv) - 1.0;
    if (m > 0) b.triangles += m / 3, b.tetrahedra += m * (m - 1) / 12;
  };
  if (lo >= 0 && hi < static_cast<std::int64_t>(4 * g.edges.size() + 1024)) {
    std::vector<std::uint32_t> deg(static_cast<std::size_t>(hi + 1), 0);
    for (const auto& e : g.edges) ++deg[static_cast<std::size_t>(e.u)], ++deg[static_cast<std::size_t>(e.v)];
    for (std::uint32_t d : deg) b.vertices += d > 0;
    for (const auto& e : g.edges) add(deg[static_cast<std::size_t>(e.u)], deg[static_cast<std::size_t>(e.v)]);
    return b;
  }
  std::vector<std::int64_t> ids;
  ids.reserve(2 * g.edges.size());
  for (const auto& e : g.edges) ids.push_back(e.u), ids.push_back(e.v);
  std::sort(ids.begin(), ids.end());
  const auto degree = [&](std::int64_t id) {
    return static_cast<double>(std::upper_bound(ids.begin(), ids.end(), id) -
                               std::lower_bound(ids.begin(), ids.end(), id));
  };
  for (std::size_t i = 0; i < ids.size(); ++i) b.vertices += i == 0 || ids[i] != ids[i - 1];
  for (const auto& e : g.edges) add(degree(e.u), degree(e.v));
  return b;
}

double estimate_flag_bytes(const FlagBounds& b, int max_dim) {
  // Simplices the engine keeps: vertices and edges always, triangles for dim >= 1 (the
  // deaths of 1-cycles), tetrahedra for dim 2. A dense graph up to dim 1 goes through
  // the cohomology path (flag_persistence.hpp), which keeps no triangle: its edge
  // buffers, two neighbour lists and at most 128 bytes an edge of rank matrix.
  // (Under a few dozen vertices the triangle bound can be the smaller: the smaller.)
  double simplices = b.vertices + b.edges;
  const double cohomology = simplices * 64.0 + b.edges * 192.0 + 16.0 * 1024 * 1024;
  if (max_dim >= 1) simplices += b.triangles;
  if (max_dim >= 2) simplices += b.tetrahedra;
  const double boundary = simplices * 64.0 + 16.0 * 1024 * 1024;
  return max_dim == 1 && topology::flag_is_dense(b.edges, b.vertices) ? std::min(cohomology, boundary) : boundary;
}

void check_flag_budget(const std::string& file, const topology::WeightedGraph& g, int max_dim) {
  // Cheap first: with no more than a few million edges even the bound is small.
  const double m = static_cast<double>(g.edges.size());
  const double floor_estimate = m * 3 * 64;
  if (max_dim < 1 && floor_estimate < static_cast<double>(memory_budget()) / 4) return;
  // Up to dim 1, a bound on estimate_flag_bytes(flag_bounds(g), 1) that needs no degrees
  // (which cost ~1 ms of a 30 ms `diagram graph` on a 90,000-edge packing): at most 2m
  // vertices, and the triangle bound sum over edges of (min(du, dv) - 1) / 3 is below
  // 2 m sqrt(2m) / 3. (An edge whose smaller end has degree <= sqrt(2m) adds at most
  // sqrt(2m); the others join two of the < sqrt(2m) vertices H of degree > sqrt(2m),
  // and min <= (du + dv) / 2 sums over them to <= |H| (sum of degrees) / 2 < m sqrt(2m).)
  // The path estimate_flag_bytes takes for a dense graph is at most the boundary one.
  // Only when even that bound is within the budget is the check skipped: a refusal is
  // always made, and worded, from the real bounds below.
  if (max_dim == 1 && (3 * m + 2 * m * std::sqrt(2 * m) / 3) * 64.0 + 16.0 * 1024 * 1024 <
                          static_cast<double>(memory_budget()))
    return;
  const FlagBounds b = flag_bounds(g);
  const double est = estimate_flag_bytes(b, max_dim);
  std::string what = "the flag complex of " + format_number(b.vertices, 12) + " vertices, " +
                     format_number(b.edges, 12) + " edges";
  if (max_dim == 1) what += ", up to " + format_number(b.triangles, 3) + " triangles";
  if (max_dim >= 2)
    what += ", up to " + format_number(b.triangles, 3) + " triangles and " + format_number(b.tetrahedra, 3) +
            " tetrahedra";
  check_memory_budget(file, what, est);
}

}  // namespace forcescape::io
