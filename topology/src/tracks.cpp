// Tracked generators: consecutive frames' optimal matchings chained into tracks
// (tracks.hpp: the rule, the ids, the streaming bound).
#include "forcescape/topology/tracks.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "forcescape/common/cancel.hpp"

namespace forcescape::topology {

std::vector<std::int64_t> matched_predecessors(const WassersteinMatching& m, std::size_t n_b) {
  std::vector<std::int64_t> pred(n_b, -1);
  std::vector<char> seen(n_b, 0);
  for (const auto& pr : m.pairs) {
    if (pr.b < 0) continue;
    if (pr.b >= static_cast<std::int64_t>(n_b))
      throw std::invalid_argument("tracks: the matching's index " + std::to_string(pr.b) +
                                  " is not one of the frame's " + std::to_string(n_b) + " points");
    const auto b = static_cast<std::size_t>(pr.b);
    if (seen[b]) throw std::invalid_argument("tracks: point " + std::to_string(pr.b) + " is matched twice");
    seen[b] = 1;
    pred[b] = pr.a;
  }
  return pred;
}

namespace {

TrackSummary open_track(std::int64_t id, int dim, std::int64_t frame, const PersistencePoint& p) {
  TrackSummary t;
  t.id = id;
  t.dim = dim;
  t.first = t.last = t.peak_frame = frame;
  t.peak_birth = p.birth;
  t.peak_death = p.death;
  t.peak_birth_cell = p.birth_cell;
  t.peak_death_cell = p.death_cell;
  return t;
}

void sort_by_id(std::vector<TrackSummary>& v) {
  std::sort(v.begin(), v.end(), [](const TrackSummary& a, const TrackSummary& b) { return a.id < b.id; });
}

}  // namespace

std::vector<std::int64_t> TrackChain::step(std::int64_t frame, std::span<const PersistencePoint> points,
                                           std::span<const std::int64_t> pred) {
  if (any_ && frame != frame_ + 1)
    throw std::invalid_argument("tracks: frame " + std::to_string(frame) + " follows frame " +
                                std::to_string(frame_) + " (frames must be consecutive)");
  if (!pred.empty() && pred.size() != points.size())
    throw std::invalid_argument("tracks: " + std::to_string(pred.size()) + " predecessors for " +
                                std::to_string(points.size()) + " points");
  for (const auto& p : points)
    if (p.dim != dim_)
      throw std::invalid_argument("tracks: a point of dim " + std::to_string(p.dim) + " in a dim-" +
                                  std::to_string(dim_) + " chain");
  std::vector<char> continued(live_.size(), 0);
  std::vector<TrackSummary> next;
  next.reserve(points.size());
  std::vector<std::int64_t> ids(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    const std::int64_t a = pred.empty() ? -1 : pred[i];
    if (a < -1 || a >= static_cast<std::int64_t>(live_.size()))
      throw std::invalid_argument("tracks: predecessor " + std::to_string(a) + " of point " + std::to_string(i) +
                                  " is not one of the previous frame's " + std::to_string(live_.size()) +
                                  " points");
    if (a >= 0) {
      auto& c = continued[static_cast<std::size_t>(a)];
      if (c)
        throw std::invalid_argument("tracks: point " + std::to_string(a) +
                                    " of the previous frame continues in two points");
      c = 1;
      TrackSummary t = live_[static_cast<std::size_t>(a)];
      t.last = frame;
      if (p.lifespan() > t.peak_birth - t.peak_death) {
        t.peak_frame = frame;
        t.peak_birth = p.birth;
        t.peak_death = p.death;
        t.peak_birth_cell = p.birth_cell;
        t.peak_death_cell = p.death_cell;
      }
      next.push_back(t);
    } else {
      next.push_back(open_track(next_id_++, dim_, frame, p));
    }
    ids[i] = next.back().id;
  }
  for (std::size_t a = 0; a < live_.size(); ++a)
    if (!continued[a]) ended_.push_back(live_[a]);
  live_ = std::move(next);
  any_ = true;
  frame_ = frame;
  return ids;
}

std::vector<TrackSummary> TrackChain::take_ended() {
  std::vector<TrackSummary> out;
  out.swap(ended_);
  sort_by_id(out);
  return out;
}

std::vector<TrackSummary> TrackChain::finish() {
  std::vector<TrackSummary> out;
  out.swap(ended_);
  out.insert(out.end(), live_.begin(), live_.end());
  live_.clear();
  sort_by_id(out);
  return out;
}

TrackedSequence track_sequence(std::span<const Diagram> frames, int dim, const WassersteinOptions& opt) {
  TrackedSequence out;
  TrackChain chain(dim);
  std::vector<PersistencePoint> prev;
  for (std::size_t t = 0; t < frames.size(); ++t) {
    common::poll_cancel();
    auto pts = frames[t].of_dim(dim);
    // of_dim is canonical order; the matching indexes points as given, so match the
    // very lists handed to the chain.
    std::vector<std::int64_t> pred;
    if (t > 0) pred = matched_predecessors(wasserstein_matching(prev, pts, opt), pts.size());
    out.ids.push_back(chain.step(static_cast<std::int64_t>(t), pts, pred));
    for (auto& s : chain.take_ended()) out.tracks.push_back(s);
    prev = std::move(pts);
  }
  for (auto& s : chain.finish()) out.tracks.push_back(s);
  sort_by_id(out.tracks);
  return out;
}

}  // namespace forcescape::topology
