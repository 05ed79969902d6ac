// The thesis' photoelastic preprocessing (Cheng 2021, Ch. 3), each step optional:
//   ROI crop -> mask (pixels outside it are 0 and excluded from statistics)
//   -> background threshold (absolute, e.g. 90 of 255, or a percentile of the frame)
//   -> linear min-max rescale to 0..255 (per frame, one range for a whole sequence, or none)
//   -> grey dilation then erosion (closing) with OpenCV's elliptical structuring element
//      of size (2R+1)x(2R+1) -> mask re-applied -> downscale by an integer factor (K x K block means)
//   -> optionally the squared-gradient field G^2 as the filtration instead of brightness.
// Equal to OpenCV-Python (cv2.dilate/erode/resize) except the rescale rounding, which is
// exact round-half-up here (cv2.normalize rounds a float product; see docs/imaging.md).
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "forcescape/imaging/image_io.hpp"

namespace forcescape::imaging {

struct Threshold {
  enum class Kind { none, absolute, percentile };
  Kind kind = Kind::absolute;
  double value = 90;  // absolute: in the input's units; percentile: 0..100
  // "none", "90" (absolute) or "p95" / "95%" (percentile). Throws std::invalid_argument.
  static Threshold parse(const std::string& text);
};

enum class Rescale { frame, global, none };
Rescale parse_rescale(const std::string& text);  // "frame|global|none"

struct Roi {  // rectangle in input pixels; width == 0 means the whole image
  std::int64_t x = 0, y = 0, width = 0, height = 0;
  bool whole() const { return width == 0 || height == 0; }
  static Roi parse(const std::string& text);  // "x,y,w,h"
};

// An integer intensity range [lo, hi] in the input's units.
struct Range {
  std::int64_t lo = 0, hi = 0;
  bool valid = false;
  void merge(const Range& o);
};

struct PreprocessOptions {
  Threshold threshold;
  Rescale rescale = Rescale::frame;
  std::optional<Range> global_range;  // required by Rescale::global
  int close_radius = 2;               // R; 0: no closing
  Roi roi;
  // Mask image (same size as the ROI, or as the whole frame): non-zero pixels are kept.
  std::shared_ptr<const GreyImage> mask;
  int downscale = 1;  // integer factor >= 1: K x K block means, partial blocks at the edges
};

// A mask file as a mask (8-bit, non-zero = kept). One that is not two-valued (a JPEG's
// ringing at the edges) is cut at half its range and said once on stderr, instead of
// keeping every faintly non-zero pixel. Throws io::InputError when it cannot be read.
std::shared_ptr<const GreyImage> read_mask(const std::string& file);

// What preprocess() resolved, for logs and the global-range pass.
struct PreprocessInfo {
  double threshold = 0;  // the absolute value used (-inf when none)
  Range range;           // min/max after threshold (unmasked pixels, zeros of dropped pixels)
};

// The whole chain on one frame. Rescaled output is 8-bit; with Rescale::none the
// input's depth is kept. Throws std::invalid_argument on inconsistent options (ROI off
// the image, mask size, global rescale without a range).
GreyImage preprocess(const GreyImage& in, const PreprocessOptions& opt,
                     PreprocessInfo* info = nullptr);

// Warnings said once per run, not once per frame (issue 14.3). Every preprocess() call
// adds its frame to a process-wide tally (one short lock a frame): frames the threshold
// emptied (no pixel kept) or nearly emptied (under 0.1 % of the unmasked pixels kept),
// with their maxima, and constant frames (one grey level). report_preprocess_warnings()
// writes one warning line per kind on stderr, prefixed by `what` (the input), and clears
// the tally; it returns the lines (empty when there is nothing to say). The counts do
// not depend on the order frames were processed in. A mask that is not two-valued is
// said by read_mask(), once.
std::vector<std::string> report_preprocess_warnings(const std::string& what);

// Only the statistics step: the range after ROI/mask/threshold (pass 1 of a global rescale).
Range thresholded_range(const GreyImage& in, const PreprocessOptions& opt);

// A float field (the G^2 filtration), x fastest.
struct FloatImage {
  std::int64_t width = 0, height = 0;
  std::vector<float> data;
};
// G^2 = (dI/dx)^2 + (dI/dy)^2 with 3x3 Sobel derivatives divided by 8 (a unit ramp has
// G^2 = 1), border reflect-101 (cv::Sobel's default).
FloatImage gradient_squared(const GreyImage& in);

// Depth conversion for writing 8-bit output: 16-bit v -> round(v * 255 / 65535).
GreyImage to_8bit(const GreyImage& in);
// A float field scaled min..max to 0..255 (previews of G^2).
GreyImage to_8bit_preview(const FloatImage& f);

}  // namespace forcescape::imaging
