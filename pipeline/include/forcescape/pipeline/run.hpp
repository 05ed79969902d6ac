// Executing a plan: frames are streamed in chunks (decode, preprocess, persistence,
// measures, distances to earlier frames) by a pool of worker threads, and each chunk is
// appended to the store and flushed with its `frames_done` marker before the next one
// starts. Every result depends only on its frame (and, for distances, on earlier frames'
// diagrams), so the store holds the same values at any thread count.
//
// Resume: when the store already exists, its run description, forcescape version,
// frame list and input checksums (signals, and every stored frame re-read and
// checksummed) must match; a new file is written by replaying the stored frames (up to
// `frames_done`: a chunk cut off mid-write is dropped) through the same store calls,
// the diagrams distances need are read back, and the run continues with the first frame
// not stored. Nothing stored is recomputed, and the file is byte-identical to an
// uninterrupted run's.
//
// After the last frame: the analysis stage (heat map, correlations, slip events,
// event-aligned averages), computed from the store, then the report.
#pragma once
#include <atomic>
#include <cstdint>
#include <string>

#include "forcescape/pipeline/plan.hpp"
#include "forcescape/pipeline/run_description.hpp"

namespace forcescape::pipeline {

struct RunOptions {
  int threads = 0;            // 0: std::thread::hardware_concurrency()
  bool progress = true;       // io::Progress line on stderr (drawn on a terminal only)
  bool restart = false;       // discard an existing store instead of resuming it
  // Stop as if interrupted once at least this many frames are stored (tests); -1: never.
  std::int64_t stop_after_frames = -1;
  const std::atomic<bool>* stop = nullptr;  // set (e.g. by SIGINT): stop after the chunk
};

struct StageSeconds {  // CPU seconds summed over worker threads (read..distance)
  double read = 0, decode = 0, preprocess = 0, persistence = 0, distance = 0;
  double store = 0, analysis = 0, report = 0;  // wall time (main thread)
};

struct RunSummary {
  std::int64_t frames_total = 0;     // selected frames
  std::int64_t frames_resumed = 0;   // found in the store at start
  std::int64_t frames_computed = 0;  // computed by this call
  std::int64_t frames_skipped = 0;   // frames.skip_bad: skipped frames in the store this call wrote
  bool complete = false;             // every frame stored and analysis done
  bool interrupted = false;
  bool analysis_resumed = false;     // analysis found complete in the store
  int threads = 1;
  double seconds = 0;
  StageSeconds stage;
  // MPI (docs/scaling.md): the ranks, and the wall time of their compute phases (the
  // slowest and the quickest rank: the quickest idles for the difference).
  int ranks = 1;
  double compute_wall_min = 0, compute_wall_max = 0;
  double store_wall = 0;  // the parallel-HDF5 phase, wall s
};

// Throws io::InputError on bad inputs (naming the file and frame) or a store that does
// not belong to this run description (unless restart).
RunSummary execute_run(const RunDescription& d, const Plan& p, const RunOptions& opt = {});

// CRC-32 (zlib's, as Python's zlib.crc32) of a file's bytes.
std::uint32_t file_crc32(const std::string& path);

}  // namespace forcescape::pipeline
