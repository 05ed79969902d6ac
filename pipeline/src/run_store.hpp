// The run's HDF5 store as the run writes it (docs/store.md): created with every dataset
// the description asks for, then fed frames in order, chunk by chunk, whatever the
// journal's records were, so that the same frames always give the same bytes (a resumed
// or an MPI run's store equals an uninterrupted serial run's). Also reads a complete
// store's frames back as the run computed them (a second look: no frame recomputed).
// Private to pipeline/src; run.cpp owns the scheduling, the journal and the resume.
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "forcescape/pipeline/plan.hpp"
#include "forcescape/pipeline/run_description.hpp"
#include "forcescape/pipeline/store.hpp"
#include "forcescape/topology/tracks.hpp"
#include "run_internal.hpp"

namespace forcescape::pipeline::run_detail {

class StoreWriter {
 public:
  // measure_names: the per-frame measures in the order FrameWork::measures holds them;
  // file_of(j): selected frame j's file (images); block_of(j): the MPI block of frame j
  // (its rows are written by rank block mod N).
  StoreWriter(const RunDescription& d, const Plan& p, std::vector<std::string> measure_names,
              std::function<std::string(std::int64_t)> file_of, std::function<int(std::int64_t)> block_of);

  // A new store at path (the run's .partial) with every dataset, the run's provenance and
  // the signals; resets what the writer holds of an earlier store.
  Store create(const std::string& path, const journal::Header& h, const std::vector<Signal>& signals,
               Store::Mode mode = Store::Mode::create);
  // Frames in order, journaled; they reach the file in whole chunks (all: the rest too).
  void to_store(Store& s, std::vector<FrameWork>&& frames);
  void flush(Store& s, bool all);
  // Every frame is stored: the tracks alive at the end end, and their summaries go out.
  void finish_tracks(Store& s);
  // frames.skip_bad: a complete store's skipped frames and why (read once per store, not
  // per chunk: the reasons are up to 512 bytes each).
  std::map<std::int64_t, std::string> skipped_frames(const Store& old) const;
  // Frames j0..j0+n-1 of a complete store, as the run computed them (skipped:
  // skipped_frames(old)).
  std::vector<FrameWork> load_chunk(const Store& old, std::int64_t j0, std::int64_t n,
                                    const std::map<std::int64_t, std::string>& skipped) const;
  // frames.skip_bad: skipped frames in the file so far.
  std::int64_t frames_skipped() const { return frames_skipped_; }

 private:
  // create()'s steps, in the order they write.
  void write_provenance(Store& s) const;
  void create_frame_rows(Store& s, const journal::Header& h, std::uint64_t chunk) const;
  void create_diagrams_and_series(Store& s, std::uint64_t chunk) const;
  void create_change_maps(Store& s, std::uint64_t chunk) const;
  void create_tracks(Store& s);
  void create_cycles(Store& s, std::uint64_t chunk) const;
  void write_signals(Store& s, const std::vector<Signal>& signals) const;
  // load_chunk()'s per-frame parts.
  void load_change_maps(const Store& old, std::int64_t j, FrameWork& w) const;
  void load_cycles(const Store& old, std::int64_t j, FrameWork& w) const;
  void load_preview(const Store& old, FrameWork& w) const;
  // append() writes a chunk of frames through these, one group of datasets each.
  void append(Store& s, std::int64_t j0, std::int64_t n, std::vector<FrameWork>& work);
  void append_frame_rows(Store& s, std::int64_t j0, std::int64_t n, const std::vector<FrameWork>& work);
  void append_skipped(Store& s, std::int64_t j0, std::int64_t n, const std::vector<FrameWork>& work);
  void append_diagrams(Store& s, std::int64_t n, const std::vector<FrameWork>& work);
  void append_series(Store& s, std::int64_t j0, std::int64_t n, const std::vector<FrameWork>& work) const;
  void append_cycles(Store& s, std::int64_t n, const std::vector<FrameWork>& work);
  void append_change_maps(Store& s, std::int64_t n, const std::vector<FrameWork>& work);
  void append_track_rows(Store& s, std::int64_t j0, std::int64_t n, const std::vector<FrameWork>& work);
  void append_preview(Store& s, std::int64_t j0, std::int64_t n, const std::vector<FrameWork>& work);
  void append_tracks(Store& s, int dim, const std::vector<topology::TrackSummary>& ts);
  std::string file_of(std::int64_t j) const { return file_of_(j); }
  int block_of(std::int64_t j) const { return block_of_(j); }
  const char* map_x() const { return run_detail::map_x(d_.dem.has_value()); }
  const char* map_y() const { return run_detail::map_y(d_.dem.has_value()); }
  [[noreturn]] void refuse(const std::string& why) const;

  const RunDescription& d_;
  const Plan& p_;
  std::vector<std::string> measure_names_;
  std::function<std::string(std::int64_t)> file_of_;
  std::function<int(std::int64_t)> block_of_;
  bool skip_bad_ = false;
  std::vector<FrameWork> pending_;  // journaled, not yet in the HDF5 file (less than a chunk)
  // The last value of each /.../offsets dataset of the HDF5 file (the rows before), kept
  // here rather than read back: a parallel store's rows are written by other ranks.
  std::map<std::string, std::int64_t> last_offset_;
  std::int64_t h5_done_ = 0;        // frames in the HDF5 file
  bool size_stored_ = false;        // the frame size attributes are in the HDF5 file
  std::int64_t raster_cells_ = 0;   // change maps: blocks of a frame's raster (nx * ny)
  std::int64_t frames_skipped_ = 0; // frames.skip_bad: skipped frames in the HDF5 file
  std::vector<topology::TrackChain> chains_;  // [compute] tracks: one per w2 dim, fed in frame order
  std::vector<std::vector<topology::TrackSummary>> ended_;  // per w2 dim: ended tracks not yet written
  static constexpr std::size_t kTrackBatch = 4096;
};

}  // namespace forcescape::pipeline::run_detail
