// Distances over a run: the series d(frame t, frame t + stride) and symmetric pairwise
// matrices (heat maps) over a window of frames, each pair computed once.
//
// Consecutive frames share most generators. DistanceSeries prepares each frame once
// (merging duplicates, spatial index) and keeps the last `stride` prepared frames, so
// every frame is prepared once however it is used. identity_matching_distance()
// (wasserstein.hpp) gives the certified upper bound of the generator-identity matching in
// linear time (docs/distances.md).
#pragma once
#include <functional>
#include <cstddef>
#include <deque>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "forcescape/topology/diagram.hpp"
#include "forcescape/topology/wasserstein.hpp"

namespace forcescape::topology {

struct SeriesOptions {
  int dim = 0;
  int stride = 1;  // distance between frame t and frame t + stride
  WassersteinOptions distance{};
};

// Stateful, streaming: feed frames one at a time (never holds more than `stride`).
class DistanceSeries {
 public:
  explicit DistanceSeries(const SeriesOptions& opt = {});
  ~DistanceSeries();
  DistanceSeries(DistanceSeries&&) noexcept;
  DistanceSeries& operator=(DistanceSeries&&) noexcept;

  // Adds the next frame; returns its distance to the frame `stride` earlier (nullopt for
  // the first `stride` frames). particles > 0 divides the distance (and bounds) by the
  // mean particle count of the two frames; 0 = no normalisation.
  std::optional<DistanceResult> push(const Diagram& frame, double particles = 0);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Whole series at once: result[t] = d(frames[t], frames[t + stride]), t = 0..n-stride-1.
// particles empty = no normalisation; else one count per frame (see push).
std::vector<DistanceResult> distance_series(std::span<const Diagram> frames,
                                            const SeriesOptions& opt = {},
                                            std::span<const double> particles = {});

// Symmetric n x n matrix, row-major, zero diagonal; every unordered pair computed once.
struct DistanceMatrix {
  std::size_t n = 0;
  std::vector<DistanceResult> values;  // n * n
  const DistanceResult& at(std::size_t i, std::size_t j) const { return values[i * n + j]; }
};

// Whether distance_matrix brackets pairs under these options (below), rather than solving
// each one: rel_error > 0, q <= 8, the essential points matched with the rest.
bool matrix_brackets_pairs(const WassersteinOptions& opt);

// threads = 0: std::thread::hardware_concurrency(). Same bytes at any thread count.
// rel_error > 0 (q <= 8, not essentials_separately): a pair whose certified bracket from
// its row's previous pair (that pair's plan composed with the consecutive frames' plan,
// that pair's potentials c-transformed) is within the error is not solved; every value
// still satisfies lower <= W <= upper <= (1 + rel_error) lower (docs/distances.md).
// pairs_done(k), if given, is called after each row with the row's k pairs (one call at
// a time, from whichever worker finished it): for a progress line.
DistanceMatrix distance_matrix(std::span<const Diagram> frames, int dim,
                               const WassersteinOptions& opt = {},
                               std::span<const double> particles = {}, unsigned threads = 1,
                               const std::function<void(std::size_t)>& pairs_done = {});

}  // namespace forcescape::topology
