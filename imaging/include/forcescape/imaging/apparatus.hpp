// Apparatus frames (issue 16.4): masked pixels outside the cubical complex, and frames of
// slightly different sizes (hand-cropped shots) cut to one common size.
//
// Outside the complex: a masked pixel never enters the filtration, so a class that
// would die only by merging through it (two lobes of a polygon, a ring around a masked
// intruder) is essential (death = the floor, essential = 1), and no point is born or dies
// at a masked pixel. The engine takes no mask; values below the floor never enter
// (docs/architecture.md, "The floor"), so the masked pixels get a value below it. With
// 8-bit frames and a floor <= 0 the frame is lifted by one grey level into 16 bits (the
// engine's counting sort still applies) and the diagram lowered back, exactly; 16-bit and
// G^2 fields go through a float grid (exact for 16-bit levels and for float G^2).
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/imaging/image_io.hpp"
#include "forcescape/imaging/preprocess.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "forcescape/topology/representatives.hpp"

namespace forcescape::imaging {

class MaskedFiltration {
 public:
  // kept: 1 = the pixel is in the complex (PreprocessInfo::kept, or mask_of()); the size
  // of the image, x fastest. Empty = every pixel (the image is read in place: it must
  // outlive this object). Throws std::invalid_argument on a size
  // mismatch or a floor with no float value below it.
  MaskedFiltration(const GreyImage& img, const std::vector<std::uint8_t>& kept, const topology::CubicalOptions& opt);
  MaskedFiltration(const FloatImage& field, const std::vector<std::uint8_t>& kept, const topology::CubicalOptions& opt);
  // The diagram in the image's own values (what the unmasked path gives where nothing is
  // masked), births and deaths copies of pixel values, essential deaths = the floor.
  const topology::Diagram& diagram() const { return diagram_; }
  // Representatives of points of diagram() (indices into its points, as returned).
  std::vector<topology::ImageRepresentative> representatives(const std::vector<std::size_t>& points) const;

 private:
  void compute();
  topology::CubicalOptions opt_, inner_;
  const GreyImage* img_ = nullptr;
  const FloatImage* field_ = nullptr;
  std::pair<std::int64_t, std::int64_t> shape_{0, 0};
  bool lifted_ = false;  // 8-bit lifted by one level into u16_
  std::vector<std::uint16_t> u16_;
  std::vector<float> f32_;
  topology::Diagram diagram_;
};

// The kept pixels (1/0) of a whole frame under the mask options alone (file and shapes;
// the frame after the common crop when opt has one, no ROI), as `diagram image` applies
// them and as a per-frame measure over the mask needs them (x fastest, the width of the
// cropped frame). Empty when there is no mask. Throws std::invalid_argument (mask size, a
// shape that keeps no pixel, a frame smaller than the crop).
std::vector<std::uint8_t> mask_of(const GreyImage& frame, const PreprocessOptions& opt);

// A PNG file's width and height from its IHDR; {-1, -1} when the file is not a PNG.
std::pair<std::int64_t, std::int64_t> png_header_size(const std::string& path);
// A frame file's width and height: from the PNG header when it is a PNG, otherwise the
// file is decoded. Throws io::InputError as read_grey_image does.
std::pair<std::int64_t, std::int64_t> frame_size(const std::string& path);

// The common crop (issue 16.4), the one pass `series images --common-crop` and `run`'s
// preprocess.common_crop both make: the smallest width and the smallest height over the
// frames of `src` (the first `max_frames`; -1: all), before any frame is computed. PNG
// files are sized from their headers, other frames decoded; on `threads` workers (0: all
// cores) when the source is random access, in order on one otherwise. A minimum: the same
// at any thread count and order. The source is rewound afterwards. A frame that cannot
// be read is left out (the series reports it when it reads it, in order, or skips it),
// or, with `strict`, is the error: the io::InputError of the lowest such frame, so that
// a run refuses it before anything is written. common::Cancelled goes through.
struct CommonCrop {
  std::int64_t width = 0, height = 0;  // 0 x 0 when no frame was sized
  std::int64_t frames = 0;             // frames sized
  std::int64_t cut = 0;                // of those, frames the crop makes smaller
};
CommonCrop common_crop(FrameSource& src, std::int64_t max_frames = -1, int threads = 0, bool strict = false);

// The refusal of a frame whose size differs from the first frame's, with what
// --common-crop would do (frame_error's "<file>: frame i: " is the caller's):
// "898x840, the first frame (frame 0) is 900x840: differ by 2x0 pixels; --common-crop
// crops every frame to the smallest width and height (898x840 for these two)".
std::string size_mismatch(std::int64_t w, std::int64_t h, std::int64_t first, std::int64_t first_w,
                          std::int64_t first_h);

}  // namespace forcescape::imaging
