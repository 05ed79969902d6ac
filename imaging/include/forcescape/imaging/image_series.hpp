// The streamed per-frame series of a photoelastic sequence: every frame is decoded,
// preprocessed (preprocess.hpp) and handed to the cubical engine; the per-frame
// measures (TP0, TP1, generator counts, mean lifespans, W2 to the previous frame) are
// delivered in frame order to a sink. Frames are never all held: at most a small window
// (about 2 per thread) is in flight.
//
// Threads: a pool of workers decodes, preprocesses and computes persistence of
// different frames at once (sequential sources such as videos are decoded in order under
// a lock); W2 of consecutive frames are tasks for the same pool. Each row depends only on
// its frame (and the previous good one), so the output is the same at any thread count.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/imaging/image_measures.hpp"
#include "forcescape/imaging/preprocess.hpp"
#include "forcescape/topology/cubical_persistence.hpp"

namespace forcescape::imaging {

struct ImageSeriesOptions {
  PreprocessOptions pre;
  bool gradient_squared = false;  // filtration = G^2 of the processed frame
  topology::CubicalOptions cubical;  // dims (0 and/or 1), connectivity, floor
  bool w2 = false;                   // W2 (q = 2, exact) of each dim to the previous frame
  int threads = 0;                   // 0 = std::thread::hardware_concurrency()
  bool skip_bad = false;             // unreadable / wrong-size frames: warn and skip
  // Frames of slightly different sizes (hand-cropped shots): a first pass finds the
  // smallest width and height (PNG headers; other frames decoded) and every frame is cut
  // to it from its top-left corner (pre.crop_width/height), so ROI and mask coordinates
  // name the same pixels in every frame.
  bool common_crop = false;
  // Mean brightness and mean G^2 of each frame as read, over the ROI and the masks, and
  // per slab (image_measures.hpp): slabs >= 0 (0: the whole region only), axis 'x'/'y'.
  bool image_measures = false;
  int slabs = 0;
  char slab_axis = 'y';
  int previews = 0;                  // number of frames saved as PNG previews (evenly spaced)
  std::string preview_dir;           // where previews go (created)
  std::optional<FrameTimes> times;   // adds a time column
  std::int64_t max_frames = -1;      // stop after this many frames (-1: all)
  bool progress = true;              // io::Progress line on stderr
};

struct FrameRow {
  std::int64_t frame = 0;  // 0-based position in the sequence
  std::string file;
  std::int64_t width = 0, height = 0;  // of the filtration (after ROI/downscale)
  std::array<bool, 2> has_dim{false, false};
  std::array<double, 2> tp{0, 0};
  std::array<std::int64_t, 2> n{0, 0};
  std::array<double, 2> mean_lifespan{0, 0};  // NaN when n = 0
  std::array<std::optional<double>, 2> w2;    // empty on the first row
  std::optional<double> time;
  std::optional<ImageMeasures> image;  // with ImageSeriesOptions::image_measures
};

// CPU seconds (each thread's own) summed over all frames per stage: decode (reading the
// file included), preprocess, persistence (with the measures), distance (W2), previews
// (encoding and writing them), write (the sink, on the calling thread). `idle` is wall
// time: the workers' time spent waiting for a job, summed over workers.
struct StageTimes {
  double decode = 0, preprocess = 0, persistence = 0, distance = 0;
  double previews = 0, write = 0, idle = 0;
};
struct SeriesSummary {
  std::int64_t frames = 0, skipped = 0;
  double wall_seconds = 0;
  double cpu_seconds = 0;  // the process's CPU time (user + system) during the run
  StageTimes stage;
  Range global_range;  // the range used by a global rescale
  std::int64_t crop_width = 0, crop_height = 0;  // the common crop (0: none)
  int threads = 1;
};

// Runs the series. Rows reach `sink` in frame order, from the calling thread. Throws
// io::InputError naming the file and frame at the first bad frame (rows before it were
// delivered), unless skip_bad. Before a frame's complex is built its estimated size is
// checked against the memory budget (io/budget.hpp): above it, io::BudgetError
// "<path>: frame K: the cubical complex of W x H pixels with dim 1 needs about ..."
// stops the run even with skip_bad. Throws std::invalid_argument on bad options.
SeriesSummary run_image_series(FrameSource& src, const ImageSeriesOptions& opt,
                               const std::function<void(const FrameRow&)>& sink);

// The CSV of `forcescape series images`:
// frame,file,tp0,tp1,n0,n1[,w2_0,w2_1],mean_lifespan0,mean_lifespan1,width,height[,time]
//   [,mean_brightness,mean_g2[,mean_brightness_s0..s{N-1},mean_g2_s0..s{N-1}]]
// image_slabs: -1 without the image measures, else their slab count N (0: whole region).
void write_series_header(std::ostream& out, bool w2, bool time, int image_slabs = -1);
void write_series_row(std::ostream& out, const FrameRow& row, bool w2, bool time, int image_slabs = -1);

}  // namespace forcescape::imaging
