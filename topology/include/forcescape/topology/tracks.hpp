// Tracked generators: the optimal W_q matchings of consecutive frames chained into tracks
// (issue 17.2).
//
// Rule. Frame t's dim-D points are matched to frame t-1's by wasserstein_matching (the
// distance's own solve). A point of frame t matched to a point of frame t-1 continues
// that point's track; a point matched to the diagonal starts a new track; a point of
// frame t-1 matched to the diagonal ends its track at t-1. So a track is a maximal chain
// of matched points, one point per frame, over consecutive frames: a class followed
// while it moves (its cells change) and fades (its birth and death change) until the
// optimal plan prefers to let it die (pair it with the diagonal) and, perhaps, another
// to be born. Nothing but the matching decides; locations are carried, never used.
//
// Track ids are 0, 1, 2, ... in order of their first frame, then of the point's index
// in that frame (the diagram's order, canonical in the store): the chaining is a
// sequential scan, so ids and every summary are the same whatever computed the
// matchings (any thread count, any order of solves) and whatever the ties inside a
// solve were (the matching itself is deterministic: wasserstein.hpp).
//
// Streaming: TrackChain holds only the previous frame's ids and the live tracks'
// summaries (bounded by one frame's points); ended tracks are handed out as they end,
// so a 30,000-frame sequence needs the memory of two frames.
//
// Throws std::invalid_argument (one line) on a predecessor list that is not a matching
// of the previous frame (index out of range, a point continued twice, the wrong length)
// and on frames out of order.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "forcescape/topology/diagram.hpp"
#include "forcescape/topology/wasserstein.hpp"

namespace forcescape::topology {

// For each of b's points (n_b: b's number of dim-D points, as the matching indexes
// them), the index of a's point it is matched to, or -1 (the diagonal).
std::vector<std::int64_t> matched_predecessors(const WassersteinMatching& m, std::size_t n_b);

// One track: where and when a class lived. The peak is its frame of largest lifespan
// (the first such frame on ties), with that frame's point.
struct TrackSummary {
  std::int64_t id = 0;
  std::int32_t dim = 0;
  std::int64_t first = 0, last = 0;  // frames, inclusive
  std::int64_t peak_frame = 0;
  double peak_birth = 0, peak_death = 0;
  std::int64_t peak_birth_cell = -1, peak_death_cell = -1;
  std::int64_t frames() const { return last - first + 1; }
  friend bool operator==(const TrackSummary&, const TrackSummary&) = default;
};

class TrackChain {
 public:
  explicit TrackChain(int dim) : dim_(dim) {}

  // Frame `frame` (first call: any value; then each call the next frame, +1). points:
  // that frame's dim-D points in the matching's order (zero-lifespan ones included, as
  // the matching counts them; only points of `dim` may be given). pred: each point's
  // predecessor in the previous call's points (matched_predecessors); empty means no
  // matching (first frame, or a break in the sequence: every track ends, all new).
  // Returns each point's track id.
  std::vector<std::int64_t> step(std::int64_t frame, std::span<const PersistencePoint> points,
                                 std::span<const std::int64_t> pred);
  // The tracks that ended with the last step (alive in the frame before it, not
  // continued), by id; each track is handed out once.
  std::vector<TrackSummary> take_ended();
  // Ends every live track (the sequence is over) and hands them out by id.
  std::vector<TrackSummary> finish();
  std::int64_t started() const { return next_id_; }
  std::size_t live() const { return live_.size(); }

 private:
  int dim_;
  bool any_ = false;
  std::int64_t frame_ = 0;
  std::int64_t next_id_ = 0;
  std::vector<TrackSummary> live_;  // one per point of the last frame, in its order
  std::vector<TrackSummary> ended_;
};

// The whole sequence at once (tests, small runs): track ids per frame (ids[t][i] for
// frame t's i-th dim-D point) and every track by id.
struct TrackedSequence {
  std::vector<std::vector<std::int64_t>> ids;
  std::vector<TrackSummary> tracks;
};
TrackedSequence track_sequence(std::span<const Diagram> frames, int dim, const WassersteinOptions& opt = {});

}  // namespace forcescape::topology
