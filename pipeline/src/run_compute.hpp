// One frame's computation in `forcescape run`: an image frame read, decoded, preprocessed
// and its cubical persistence (with the image measures and representative cycles), a DEM
// frame's flag persistence, and the distance to an earlier frame with its matching (change
// maps, tracks). What a frame needs is set up once from the description and the plan; the
// calls are const and run on many threads at once. Private to pipeline/src; run.cpp
// schedules the frames, run_store.cpp stores them.
#pragma once
#include <cstdint>
#include <functional>
#include <new>
#include <string>
#include <vector>

#include "forcescape/imaging/apparatus.hpp"
#include "forcescape/imaging/image_io.hpp"
#include "forcescape/imaging/preprocess.hpp"
#include "forcescape/pipeline/plan.hpp"
#include "forcescape/pipeline/run_description.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "forcescape/topology/representatives.hpp"
#include "forcescape/topology/wasserstein.hpp"
#include "run_internal.hpp"

namespace forcescape::pipeline::run_detail {

// The per-frame measures of a diagram in frame_measure_names() order (the image and
// classical measures follow them).
std::vector<double> frame_measures(const RunDescription& d, const topology::Diagram& whole);

class FrameComputer {
 public:
  // threads: how many frames may be in work at once (the memory budget is for all of
  // them); file_of(j): selected frame j's file. Images: reads the mask once and, with
  // preprocess.common_crop, makes the size pass (strict unless frames.skip_bad).
  FrameComputer(const RunDescription& d, const Plan& p, int threads, std::function<std::string(std::int64_t)> file_of);

  // Selected image frame j into w (its file's CRC and size first, then the diagram, the
  // measures, the cycles, and the report's preview when j is the preview frame). Errors:
  // io::InputError naming the file and frame; out of memory as common::OutOfMemory naming
  // them.
  void image(std::int64_t j, FrameWork& w) const;
  // A DEM frame whose force network is w.graph (and classical values w.classical).
  void network(FrameWork& w) const;
  // W_q of dim p.w2_dims[k] from `before` to w's diagram, into w.w2[k]; with change maps
  // or tracks, through the matching (w.changes[k], w.previous[k]; ga: the earlier frame's
  // force network, DEM change maps only).
  void distance(const topology::Diagram& before, FrameWork& w, std::size_t k, const topology::WeightedGraph* ga) const;

  // The preprocessing of every frame (rescale = "global" sets its range once, run.cpp).
  imaging::PreprocessOptions& preprocess() { return pre_; }
  const imaging::ChannelMix& mix() const { return mix_; }

 private:
  void image_unnamed(std::int64_t j, FrameWork& w) const;
  void image_persistence(std::int64_t j, const std::string& path, const imaging::GreyImage& proc,
                         const imaging::FloatImage& g2, const imaging::PreprocessInfo& info, bool masked,
                         FrameWork& w) const;
  void network_unnamed(FrameWork& w) const;
  void image_measures(const imaging::GreyImage& raw, const std::string& path, std::int64_t frame,
                      std::vector<double>& out) const;
  static std::vector<topology::ImageRepresentative> masked_representatives(const imaging::MaskedFiltration& mf,
                                                                           const topology::Diagram& canon,
                                                                           const std::vector<std::size_t>& pts);
  [[noreturn]] static void rethrow_naming(const std::string& where, const std::bad_alloc& e);
  void matched(const topology::Diagram& before, FrameWork& w, std::size_t k, const topology::WeightedGraph* ga) const;
  void dem_change_map(const topology::Diagram& before, FrameWork& w, std::size_t k,
                      const topology::WassersteinMatching& m, const topology::WeightedGraph& ga) const;
  std::string file_of(std::int64_t j) const { return file_of_(j); }

  const RunDescription& d_;
  const Plan& p_;
  int threads_ = 1;
  std::function<std::string(std::int64_t)> file_of_;
  std::int64_t preview_ = 0;  // the report's frame
  imaging::ChannelMix mix_;
  imaging::PreprocessOptions pre_;
  topology::CubicalOptions cub_;
  topology::FlagOptions flag_;
  topology::WassersteinOptions wopt_;
};

}  // namespace forcescape::pipeline::run_detail
