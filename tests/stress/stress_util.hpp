// Helpers shared by the stress tests: seeded inputs and exact comparisons.
#pragma once
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/topology/diagram.hpp"

namespace stress {

using forcescape::topology::Diagram;
using forcescape::topology::PersistencePoint;

// The diagram as the CLI writes it: byte comparisons of outputs.
inline std::string csv(const Diagram& d) {
  std::ostringstream s;
  forcescape::io::write_diagram_csv(s, d);
  return s.str();
}

// Distance in units in the last place between two finite doubles of the same sign.
inline double ulps(double a, double b) {
  if (a == b) return 0;
  const double u = std::nextafter(std::fabs(b), std::numeric_limits<double>::infinity()) - std::fabs(b);
  return std::fabs(a - b) / u;
}

inline bool all_finite_superlevel(const Diagram& d) {
  for (const auto& p : d.points)
    if (!std::isfinite(p.birth) || !std::isfinite(p.death) || p.birth < p.death) return false;
  return true;
}

// Runs f in a child process and reports whether it finished (normally, exit 0) within
// `seconds`: a hang becomes a test failure instead of a stuck suite. The child is killed
// on timeout. Assertions must be made in the parent, on a second call.
template <class F>
bool finishes_within(double seconds, F&& f) {
  const pid_t pid = ::fork();
  if (pid < 0) return true;  // cannot fork: run nothing here, the caller runs f anyway
  if (pid == 0) {
    f();
    ::_exit(0);
  }
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) && WEXITSTATUS(status) == 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return false;
}

}  // namespace stress
