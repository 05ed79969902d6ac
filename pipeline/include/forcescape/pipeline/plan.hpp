// The planner: from a run description and the list of input frames to exactly the
// work the requested outputs need, and nothing else.
//   - the engine's dims are the union of the dims whose diagrams, measures, distances
//     or heat maps are asked for (no dim 1 -- no dual pass, no triangles -- without a
//     beta1 output);
//   - distances only in the dims and at the stride asked for; a heat map only over its
//     window;
//   - only the frames in [first, last] at the stride are read at all;
//   - a global-rescale range pass only when rescale = "global".
// The plan is printed before running (`forcescape run FILE --dry-run` prints only it).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "forcescape/pipeline/run_description.hpp"
#include "forcescape/topology/dim_set.hpp"

namespace forcescape::pipeline {

struct Plan {
  std::string input;                   // "frames" or "dem"
  std::string source;                  // what is read (folder, glob, dump pair)
  std::vector<std::string> files;      // frames input: every frame file of the sequence
  std::vector<std::int64_t> timesteps; // dem input: every frame's timestep
  std::int64_t sequence_frames = 0;    // frames in the sequence (before selection)
  bool frames_estimated = false;       // dry run of a dump: sequence_frames and timesteps estimated
  std::vector<std::int64_t> frames;    // selected sequence indices, in order
  std::vector<double> times;           // seconds, one per selected frame
  double frame_spacing = 1;            // seconds between selected frames

  topology::DimSet engine_dims;        // what persistence must produce
  std::vector<int> stored_dims;        // diagrams kept in the store
  std::vector<int> w2_dims;
  bool heatmap = false;
  std::int64_t heatmap_first = 0, heatmap_count = 0;  // clipped to the selection
  bool global_range_pass = false;
  // rescale = "global" with preprocess.rescale_range: the range given, no range pass.
  std::optional<std::pair<std::int64_t, std::int64_t>> global_range;
  // compute.cycles: the dims with representative cycles (compute.cycles_dims, else the
  // stored dims of 0 and 1); empty without cycles.
  std::vector<int> cycle_dims;
  bool classical = false;
  std::vector<std::string> series;     // per-frame series names (produced_series)
  std::vector<std::string> notes;      // what was left out, and why

  std::int64_t work_frames() const { return static_cast<std::int64_t>(frames.size()); }
};

struct PlanOptions {
  // A dry run (`run --dry-run`) reads no frame: a dump's frame count and timesteps are
  // estimated from its size and first 64 KB (Plan::frames_estimated) instead of one pass
  // over the file. CSV and PeGS2 sources are still read through once.
  bool dry_run = false;
};

// Lists the inputs (file names only: no frame is decoded) and decides the work. Throws
// io::InputError when the inputs are missing or the selection is empty.
Plan make_plan(const RunDescription& d, const PlanOptions& o = {});

// Human-readable plan (several lines, ends with a newline).
std::string format_plan(const Plan& p, const RunDescription& d);

}  // namespace forcescape::pipeline
