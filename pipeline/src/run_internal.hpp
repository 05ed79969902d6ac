// What the parts of `forcescape run` share (pipeline/src/run.cpp schedules and resumes,
// run_store.cpp writes the HDF5 store): one frame's work as it travels from its
// computation through the journal to the store, the resampled signals, and the names of
// the store's per-dim groups (docs/store.md). Private to pipeline/src.
#pragma once
#include <cstdint>
#include <ctime>
#include <exception>
#include <string>
#include <vector>

#include "forcescape/pipeline/run.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "journal.hpp"

namespace forcescape::pipeline::run_detail {

// One frame: what the journal and the store keep (FrameResult) and what only the
// computation needs on the way.
struct FrameWork : journal::FrameResult {
  topology::WeightedGraph graph;      // dem input: the frame's force network
  std::vector<double> classical;      // dem input: classical_series() values
  StageSeconds t;
  std::exception_ptr error;
  bool skipped = false;               // not computed: the run was told to stop
};

struct Signal {  // [signals.NAME], on the frame times
  std::string name, file, column, time_column;
  std::string units;           // the file's units row for the column (test-machine exports), or empty
  std::vector<double> values;  // on the frame times
  std::uint32_t crc = 0;
  std::int64_t bytes = 0;
};

// Per-stage times are the worker thread's CPU time, so they stay meaningful on a busy
// machine (wall time per stage would count the time the thread waited for a core).
inline double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
inline double cpu_since(double t0) { return thread_cpu_seconds() - t0; }

// A file's bytes (io::InputError "FILE: cannot open" / "read failed"), and their CRC-32
// (zlib's): a frame file as the journal and the store record it (run_compute.cpp).
std::vector<std::uint8_t> read_bytes(const std::string& path);
std::uint32_t crc_of(const std::vector<std::uint8_t>& b);

// frames.skip_bad: the width of /skipped/reason (a longer reason is cut, with "...").
inline constexpr std::size_t kSkippedReasonBytes = 512;

// What a store and a journal record as the writer: the version and the git commit it was
// built from (cmake/commit.cmake). A journal is resumed, and a complete store reused, only
// by the same build; another is refused with both named.
// (run.cpp: the one file that sees the commit header, which changes with every commit.)
std::string version_text();

inline std::string change_group(int dim) { return "/changes/dim" + std::to_string(dim); }  // docs/store.md
inline std::string track_group(int dim) { return "/tracks/dim" + std::to_string(dim); }     // docs/tracks.md
inline std::string cycle_group(int dim) { return "/cycles/dim" + std::to_string(dim); }     // docs/representatives.md

// The store's columns of /cycles/dimD, one row per cell: the class's point, then the cell
// (images dim 0: a run of `length` pixels from (x, y) along x; dim 1: an edge).
inline std::vector<std::string> cycle_columns(bool dem, int dim) {
  if (dem) return {"point", "u", "v"};
  if (dim == 0) return {"point", "x", "y", "length"};
  return {"point", "x", "y", "axis"};
}

// The change map's columns: pixels (x, y) of images, particle pairs (u < v) of DEM contacts.
inline const char* map_x(bool dem) { return dem ? "/u" : "/x"; }
inline const char* map_y(bool dem) { return dem ? "/v" : "/y"; }

}  // namespace forcescape::pipeline::run_detail
