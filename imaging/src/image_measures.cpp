// Mean brightness and mean G^2 per frame and per slab (image_measures.hpp). Moved from
// pipeline/src/run.cpp's Runner::image_measures (issue 16.1) so that `run` and `series
// images` compute them once: the whole region's sums are that code's, term for term.
#include "forcescape/imaging/image_measures.hpp"

#include <limits>
#include <stdexcept>
#include <string>

#include "forcescape/common/cancel.hpp"
#include "forcescape/imaging/apparatus.hpp"

namespace forcescape::imaging {

namespace {

// slab[c] for the c-th pixel (column or row) of an extent of `n` pixels, `slabs` slabs:
// floor((2c + 1) slabs / (2n)), the slab of the pixel's centre (image_measures.hpp).
std::vector<std::int32_t> slab_table(std::int64_t n, int slabs) {
  std::vector<std::int32_t> t(static_cast<std::size_t>(n), 0);
  for (std::int64_t c = 0; c < n; ++c)
    t[static_cast<std::size_t>(c)] = static_cast<std::int32_t>((2 * c + 1) * slabs / (2 * n));
  return t;
}

}  // namespace

ImageMeasures image_measures(const GreyImage& raw, const PreprocessOptions& pre, int slabs, char axis) {
  if (slabs < 0 || slabs > 1000000) throw std::invalid_argument("image measures: slabs must be in 0..1000000");
  if (axis != 'x' && axis != 'y') throw std::invalid_argument("image measures: the slab axis must be x or y");
  if (raw.empty()) throw std::invalid_argument("empty image");
  const auto size_text = [](std::int64_t a, std::int64_t b) { return std::to_string(a) + "x" + std::to_string(b); };
  if (pre.crop_width > 0 && (raw.width < pre.crop_width || raw.height < pre.crop_height))
    throw std::invalid_argument("the frame is " + size_text(raw.width, raw.height) + ", smaller than the common crop " +
                                size_text(pre.crop_width, pre.crop_height));
  const auto g2 = gradient_squared(raw);
  const auto& roi = pre.roi;
  // The frame after the common crop (its top-left part), when there is one.
  const std::int64_t fw = pre.crop_width > 0 ? pre.crop_width : raw.width;
  const std::int64_t fh = pre.crop_height > 0 ? pre.crop_height : raw.height;
  const std::int64_t x0 = roi.whole() ? 0 : roi.x, y0 = roi.whole() ? 0 : roi.y;
  const std::int64_t w = roi.whole() ? fw : roi.width, h = roi.whole() ? fh : roi.height;
  if (x0 < 0 || y0 < 0 || x0 + w > fw || y0 + h > fh) throw std::invalid_argument("the ROI lies off the frame");
  // Mask shapes or a crop: the kept pixels of the whole (cropped) frame, as `diagram
  // image` applies them; a mask file alone may also be the ROI's size (below).
  std::vector<std::uint8_t> kept;
  if (pre.mask_circle || pre.mask_polygon || pre.crop_width > 0) kept = mask_of(raw, pre);
  const GreyImage* mask = kept.empty() ? pre.mask.get() : nullptr;
  const bool mask_whole = mask && mask->width == raw.width && mask->height == raw.height;
  if (mask && !mask_whole && !(mask->width == w && mask->height == h))
    throw std::invalid_argument("the mask is " + size_text(mask->width, mask->height) + ", neither the frame (" +
                                size_text(raw.width, raw.height) + ") nor the ROI (" + size_text(w, h) + ")");
  const auto ns = static_cast<std::size_t>(slabs);
  std::vector<double> slab_i(ns, 0), slab_g(ns, 0);
  std::vector<std::int64_t> slab_n(ns, 0);
  const std::vector<std::int32_t> column_slab = slabs > 0 && axis == 'x' ? slab_table(w, slabs) : std::vector<std::int32_t>{};
  const std::vector<std::int32_t> row_slab = slabs > 0 && axis == 'y' ? slab_table(h, slabs) : std::vector<std::int32_t>{};
  double sum_i = 0, sum_g = 0;
  std::int64_t n = 0;
  for (std::int64_t y = y0; y < y0 + h; ++y) {
    common::poll_cancel();  // once a row (a 1000-pixel row is about a microsecond)
    for (std::int64_t x = x0; x < x0 + w; ++x) {
      if (!kept.empty() && kept[static_cast<std::size_t>(x + fw * y)] == 0) continue;
      if (mask) {
        const std::int64_t mi = mask_whole ? x + raw.width * y : (x - x0) + w * (y - y0);
        if (mi >= static_cast<std::int64_t>(mask->u8.size()) || mask->u8[static_cast<std::size_t>(mi)] == 0) continue;
      }
      const auto k = static_cast<std::size_t>(x + raw.width * y);
      const double v = raw.bits == 8 ? raw.u8[k] : raw.u16[k];
      sum_i += v;
      sum_g += g2.data[k];
      ++n;
      if (slabs > 0) {
        const auto s = static_cast<std::size_t>(axis == 'x' ? column_slab[static_cast<std::size_t>(x - x0)]
                                                            : row_slab[static_cast<std::size_t>(y - y0)]);
        slab_i[s] += v;
        slab_g[s] += g2.data[k];
        ++slab_n[s];
      }
    }
  }
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  ImageMeasures m;
  m.pixels = n;
  m.mean_brightness = n == 0 ? nan : sum_i / static_cast<double>(n);
  m.mean_g2 = n == 0 ? nan : sum_g / static_cast<double>(n);
  m.slab_brightness.assign(ns, nan);
  m.slab_g2.assign(ns, nan);
  m.slab_pixels = slab_n;
  for (std::size_t s = 0; s < ns; ++s)
    if (slab_n[s] > 0) {
      m.slab_brightness[s] = slab_i[s] / static_cast<double>(slab_n[s]);
      m.slab_g2[s] = slab_g[s] / static_cast<double>(slab_n[s]);
    }
  return m;
}

}  // namespace forcescape::imaging
