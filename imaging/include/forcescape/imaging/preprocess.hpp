// The thesis' photoelastic preprocessing (Cheng 2021, Ch. 3), each step optional:
//   common crop (top-left, frames of slightly different sizes) -> ROI crop
//   -> mask: a file, a circle, a polygon (pixels outside it are 0, excluded from statistics,
//      neutral in the closing and the downscale, and outside the complex: apparatus.hpp)
//   -> background threshold (absolute, e.g. 90 of 255, or a percentile of the frame)
//   -> linear min-max rescale to 0..255 (per frame, one range for a whole sequence, or none)
//   -> grey dilation then erosion (closing) with OpenCV's elliptical structuring element
//      of size (2R+1)x(2R+1) -> mask re-applied -> downscale by an integer factor (K x K block means)
//   -> optionally the squared-gradient field G^2 as the filtration instead of brightness.
// Equal to OpenCV-Python (cv2.dilate/erode/resize) except the rescale rounding, which is
// exact round-half-up here (cv2.normalize rounds a float product; see docs/imaging.md).
#pragma once
#include <array>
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

// Mask shapes in frame pixels (the frame as read, before the ROI; the ROI's coordinates).
// Pixel (x, y), column x and row y from 0, is the point (x, y): it is kept when that point
// is inside the shape or on its boundary (exact for integer coordinates).
struct MaskCircle {
  double x = 0, y = 0, r = 0;
  // "X,Y,R", finite numbers, R > 0. Throws std::invalid_argument (one line).
  static MaskCircle parse(const std::string& text);
  std::string text() const;  // "X,Y,R" as shortest numbers, for messages
  bool contains(double px, double py) const;
  std::array<double, 4> bounds() const;  // x0, y0, x1, y1
};
struct MaskPolygon {
  std::vector<double> xy;  // x1,y1,x2,y2,...: at least 3 vertices, non-zero area
  // "X1,Y1,X2,Y2,...": finite numbers, an even count >= 6, a polygon with an area (the
  // even-odd rule when its edges cross). Throws std::invalid_argument (one line).
  static MaskPolygon parse(const std::string& text);
  std::string text() const;
  bool contains(double px, double py) const;  // even-odd, the boundary inside
  std::array<double, 4> bounds() const;
};

struct PreprocessOptions {
  Threshold threshold;
  Rescale rescale = Rescale::frame;
  std::optional<Range> global_range;  // required by Rescale::global
  int close_radius = 2;               // R; 0: no closing
  Roi roi;
  // Mask image (same size as the ROI, or as the whole frame): non-zero pixels are kept.
  std::shared_ptr<const GreyImage> mask;
  // Shapes (frame pixels), intersected with the mask image when both are given. A shape
  // that keeps no pixel of the frame (or of the ROI) is an error, not an empty frame.
  std::optional<MaskCircle> mask_circle;
  std::optional<MaskPolygon> mask_polygon;
  // Common crop: every frame is first cut to crop_width x crop_height from its top-left
  // corner (0 = no crop), so ROI and shape coordinates name the same pixels in every
  // frame; a frame smaller than that is an error. A series finds the size itself
  // (ImageSeriesOptions::common_crop, apparatus.hpp: common_crop).
  std::int64_t crop_width = 0, crop_height = 0;
  bool masked() const { return mask || mask_circle || mask_polygon; }
  int downscale = 1;  // integer factor >= 1: K x K block means, partial blocks at the edges
                      // (with a mask: means of the kept pixels of each block)
};

// A mask file as a mask (8-bit, non-zero = kept). One that is not two-valued (a JPEG's
// ringing at the edges) is cut at half its range and said once on stderr, instead of
// keeping every faintly non-zero pixel. Throws io::InputError when it cannot be read.
std::shared_ptr<const GreyImage> read_mask(const std::string& file);

// What preprocess() resolved, for logs and the global-range pass.
struct PreprocessInfo {
  double threshold = 0;  // the absolute value used (-inf when none)
  Range range;           // min/max after threshold (unmasked pixels, zeros of dropped pixels)
  // With a mask: 1 for the output pixels in the complex, 0 for those outside (the size
  // of the output, x fastest; after a downscale a block is in when any of its pixels
  // is). Empty without a mask. MaskedFiltration (apparatus.hpp) takes it.
  std::vector<std::uint8_t> kept;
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
