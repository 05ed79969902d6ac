// What the benchmarks measure, one copy (issue 15): CPU time of this process, of a thread
// and of waited-for children, peak and current resident memory, the load average, and
// GNU time's (/usr/bin/time -f "%M ..." -o FILE) report of a command. Every program in
// bench/ measures with these. CPU time (user + system), not wall: the machine is shared,
// and wall time under load measures the neighbours.
//
// Header-only, the standard library and POSIX only (Linux: /proc), included by a path
// relative to the benchmark ("../common/measure.hpp"), so the separate CMake project of
// bench/performance and bench_grid3d's baseline build against an old tree see it too.
#pragma once
#include <sys/resource.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>

namespace forcescape::bench {

inline double seconds(const timespec& t) { return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec); }
inline double seconds(const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); }

// CPU seconds of this process, all its threads (CLOCK_PROCESS_CPUTIME_ID, ns resolution).
inline double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return seconds(ts);
}

// CPU seconds of the calling thread (CLOCK_THREAD_CPUTIME_ID).
inline double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return seconds(ts);
}

// Wall seconds on the steady clock (printed beside CPU time, never instead of it).
inline double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// getrusage(who): RUSAGE_SELF, or RUSAGE_CHILDREN (the children waited for so far).
inline rusage rusage_of(int who) {
  rusage u{};
  getrusage(who, &u);
  return u;
}

// User + system seconds of a rusage (getrusage's, or wait4's for one child; us resolution).
inline double cpu_seconds(const rusage& u) { return seconds(u.ru_utime) + seconds(u.ru_stime); }

// Peak resident memory of this process so far, MiB (ru_maxrss is in KiB on Linux). A
// child spawned straight from a large process inherits its high-water mark at exec: a
// command's own peak comes from GNU time (read_gnu_time).
inline double peak_rss_mb() { return static_cast<double>(rusage_of(RUSAGE_SELF).ru_maxrss) / 1024.0; }

// Resident memory now, MiB (/proc/self/statm); 0 when unreadable.
inline double current_rss_mb() {
  long pages = 0, resident = 0;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

// The 1-minute load average (/proc/loadavg); -1 when unreadable.
inline double load_average() {
  double l = -1;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &l) != 1) l = -1;
    std::fclose(f);
  }
  return l;
}

// GNU time's report, written with -f "%M" or -f "%M %U %S" -o FILE: its last non-empty
// line ("Command exited with non-zero status N" may come first). fields = the numbers
// read (0 when the file is missing or the line is not numbers).
struct GnuTime {
  int fields = 0;
  double peak_mb = 0;          // %M (KiB) / 1024
  double user = 0, sys = 0;    // %U, %S seconds
  double cpu() const { return user + sys; }
};

inline GnuTime read_gnu_time(const std::string& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  GnuTime t;
  double kb = 0;
  t.fields = std::sscanf(last.c_str(), "%lf %lf %lf", &kb, &t.user, &t.sys);
  if (t.fields < 0) t.fields = 0;
  t.peak_mb = kb / 1024.0;
  return t;
}

}  // namespace forcescape::bench
