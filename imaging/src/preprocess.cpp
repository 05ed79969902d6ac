// The thesis' preprocessing chain. Threshold and rescale are one histogram pass and one
// look-up-table pass (exact integer rounding); closing, downscale and gradients are
// OpenCV's, so those steps equal cv2.dilate / cv2.erode / cv2.resize / cv2.Sobel.
#include "forcescape/imaging/preprocess.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "forcescape/common/number_format.hpp"
#include "forcescape/common/split.hpp"
#include "forcescape/imaging/apparatus.hpp"
#include "forcescape/imaging/image_io.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/io/log.hpp"
#include "mat_convert.hpp"

namespace forcescape::imaging {

namespace {

double parse_number(const std::string& s, const std::string& what) {
  double x = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size() || !std::isfinite(x))
    throw std::invalid_argument(what + ": '" + s + "' is not a number");
  return x;
}

std::vector<std::int64_t> parse_ints(const std::string& s, const std::string& what) {
  std::vector<std::int64_t> out;
  for (const auto tok : common::split_fields(s, ',')) {
    std::int64_t v = 0;
    auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (tok.empty() || ec != std::errc() || p != tok.data() + tok.size())
      throw std::invalid_argument(what + ": '" + s + "' is not a list of integers");
    out.push_back(v);
  }
  return out;
}

std::vector<double> parse_numbers(const std::string& s, const std::string& what) {
  std::vector<double> out;
  for (const auto tok : common::split_fields(s, ',')) {
    const std::string t(tok);
    double x = 0;
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
    if (t.empty() || ec != std::errc() || p != t.data() + t.size() || !std::isfinite(x))
      throw std::invalid_argument(what + ": '" + t + "' in '" + s + "' is not a finite number");
    out.push_back(x);
  }
  return out;
}

std::string numbers_text(const std::vector<double>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s.push_back(',');
    s.append(common::format_double(v[i]));
  }
  return s;
}

std::string size_text(std::int64_t w, std::int64_t h) { return std::to_string(w) + "x" + std::to_string(h); }

// A grey image restricted to the common crop and the ROI, as a view (no copy when the
// ROI is the whole image), with its mask (file and shapes) when there is one.
struct Region {
  cv::Mat mat;                 // 1-channel 8U or 16U
  cv::Mat mask;                // empty, or 8U same size (non-zero = keep)
};

// Pixels of `reg` (at x0, y0 in frame pixels) outside the shape become 0 in `mask`;
// throws when the shape keeps none of them.
template <class Shape>
void cut_by_shape(cv::Mat& mask, int x0, int y0, const Shape& shape, const std::string& name,
                  const std::string& where) {
  std::int64_t kept = 0;
  const auto [bx0, by0, bx1, by1] = shape.bounds();
  for (int y = 0; y < mask.rows; ++y) {
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    const double py = static_cast<double>(y0 + y);
    const bool row_out = py < by0 || py > by1;
    for (int x = 0; x < mask.cols; ++x) {
      if (!m[x]) continue;
      const double px = static_cast<double>(x0 + x);
      if (!row_out && px >= bx0 && px <= bx1 && shape.contains(px, py)) ++kept;
      else m[x] = 0;
    }
  }
  if (kept == 0) throw std::invalid_argument("the mask " + name + " " + shape.text() + " keeps no pixel of " + where);
}

// The shapes' mask of one region (255 = kept), rasterised once per geometry: a series'
// frames share it (a polygon's test is O(vertices) a pixel: 12 ms a 1 MP frame for a
// quadrilateral, measured, against a lock and a look-up). A few geometries are kept; a
// shape that keeps no pixel is not cached (it throws every time).
cv::Mat shape_mask(const PreprocessOptions& opt, const cv::Rect& r, std::int64_t fw, std::int64_t fh) {
  const std::string key = (opt.mask_circle ? "c" + opt.mask_circle->text() : std::string()) + "|" +
                          (opt.mask_polygon ? "p" + opt.mask_polygon->text() : std::string()) + "|" +
                          std::to_string(r.x) + "," + std::to_string(r.y) + "," + std::to_string(r.width) + "," +
                          std::to_string(r.height) + "|" + size_text(fw, fh);
  static std::mutex mu;
  static std::vector<std::pair<std::string, cv::Mat>> cache;  // most recent last
  {
    std::lock_guard<std::mutex> lk(mu);
    for (const auto& [k, m] : cache)
      if (k == key) return m;
  }
  cv::Mat m(r.height, r.width, CV_8UC1, cv::Scalar(255));
  const bool whole = r.x == 0 && r.y == 0 && r.width == fw && r.height == fh;
  const std::string where = whole ? "the " + size_text(fw, fh) + " frame"
                                  : "the ROI " + std::to_string(r.x) + "," + std::to_string(r.y) + "," +
                                        std::to_string(r.width) + "," + std::to_string(r.height);
  if (opt.mask_circle) cut_by_shape(m, r.x, r.y, *opt.mask_circle, "circle", where);
  if (opt.mask_polygon) cut_by_shape(m, r.x, r.y, *opt.mask_polygon, "polygon", where);
  std::lock_guard<std::mutex> lk(mu);
  if (cache.size() >= 4) cache.erase(cache.begin());
  cache.emplace_back(key, m);
  return m;
}

Region region_of(const GreyImage& in, const PreprocessOptions& opt) {
  if (in.empty()) throw std::invalid_argument("empty image");
  cv::Mat all = detail::view_of(in);
  std::int64_t fw = in.width, fh = in.height;  // the frame after the common crop
  if (opt.crop_width > 0 && opt.crop_height > 0) {
    if (in.width < opt.crop_width || in.height < opt.crop_height)
      throw std::invalid_argument("the frame is " + size_text(in.width, in.height) + ", smaller than the common crop " +
                                  size_text(opt.crop_width, opt.crop_height));
    fw = opt.crop_width, fh = opt.crop_height;
    all = all(cv::Rect(0, 0, static_cast<int>(fw), static_cast<int>(fh)));
  }
  cv::Rect r(0, 0, all.cols, all.rows);
  if (!opt.roi.whole()) {
    const Roi& q = opt.roi;
    if (q.x < 0 || q.y < 0 || q.width < 0 || q.height < 0 || q.x + q.width > fw || q.y + q.height > fh)
      throw std::invalid_argument("ROI " + std::to_string(q.x) + "," + std::to_string(q.y) + "," +
                                  std::to_string(q.width) + "," + std::to_string(q.height) +
                                  " is not inside the " + size_text(fw, fh) + " image");
    r = cv::Rect(static_cast<int>(q.x), static_cast<int>(q.y), static_cast<int>(q.width),
                 static_cast<int>(q.height));
  }
  Region reg;
  reg.mat = all(r);
  if (opt.mask) {
    const GreyImage& m = *opt.mask;
    cv::Mat mm = detail::view_of(m);
    const bool cropped = fw != in.width || fh != in.height;
    if ((m.width == fw && m.height == fh) || (cropped && m.width >= fw && m.height >= fh)) {
      // The frame's size (a mask drawn on a frame before the common crop: its top-left part).
      mm = mm(cv::Rect(0, 0, static_cast<int>(fw), static_cast<int>(fh)))(r);
    } else if (m.width != r.width || m.height != r.height) {
      throw std::invalid_argument("mask is " + size_text(m.width, m.height) + ", expected the frame (" +
                                  size_text(fw, fh) + ") or the ROI size");
    }
    if (mm.depth() != CV_8U) {
      cv::Mat m8;
      cv::compare(mm, 0, m8, cv::CMP_NE);
      reg.mask = m8;
    } else {
      reg.mask = mm;
    }
  }
  if (opt.mask_circle || opt.mask_polygon) {
    const cv::Mat shapes = shape_mask(opt, r, fw, fh);
    if (reg.mask.empty()) {
      reg.mask = shapes;  // shared, read-only
    } else {
      cv::Mat both;
      cv::bitwise_and(reg.mask != 0, shapes, both);
      reg.mask = both;
    }
  }
  return reg;
}

// Histogram of the unmasked pixels (bins = 256 or 65536).
template <class T>
std::vector<std::int64_t> histogram(const Region& reg) {
  std::vector<std::int64_t> h(std::size_t(std::numeric_limits<T>::max()) + 1, 0);
  for (int y = 0; y < reg.mat.rows; ++y) {
    const T* row = reg.mat.ptr<T>(y);
    if (reg.mask.empty()) {
      for (int x = 0; x < reg.mat.cols; ++x) ++h[row[x]];
    } else {
      const std::uint8_t* mrow = reg.mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < reg.mat.cols; ++x)
        if (mrow[x]) ++h[row[x]];
    }
  }
  return h;
}

// The absolute cut: pixels with value < cut become 0.
double resolve_threshold(const Threshold& t, const std::vector<std::int64_t>& hist) {
  switch (t.kind) {
    case Threshold::Kind::none: return -std::numeric_limits<double>::infinity();
    case Threshold::Kind::absolute: return t.value;
    case Threshold::Kind::percentile: {
      // Smallest v with #(pixels <= v) >= p/100 * N (numpy's method='inverted_cdf').
      std::int64_t n = 0;
      for (auto c : hist) n += c;
      if (n == 0) return 0;
      const double need = t.value / 100.0 * static_cast<double>(n);
      std::int64_t cum = 0;
      for (std::size_t v = 0; v < hist.size(); ++v) {
        cum += hist[v];
        if (hist[v] > 0 && static_cast<double>(cum) >= need) return static_cast<double>(v);
      }
      return static_cast<double>(hist.size() - 1);
    }
  }
  return 0;
}

Range range_after_threshold(const std::vector<std::int64_t>& hist, double cut) {
  Range r;
  bool dropped = false;
  for (std::size_t v = 0; v < hist.size(); ++v) {
    if (!hist[v]) continue;
    const auto value = static_cast<std::int64_t>(v);
    if (static_cast<double>(v) < cut) {
      dropped = true;
      continue;
    }
    if (!r.valid) r.lo = r.hi = value, r.valid = true;
    r.lo = std::min(r.lo, value);
    r.hi = std::max(r.hi, value);
  }
  if (dropped) {
    if (!r.valid) r.hi = 0, r.valid = true;
    r.lo = 0;
  }
  return r;
}

// Exact round-half-up of (x - lo) * 255 / (hi - lo), x clamped to [lo, hi]; hi <= lo
// gives 0 (as cv2.normalize does for a constant image).
std::uint8_t rescale_value(std::int64_t x, const Range& r) {
  if (r.hi <= r.lo) return 0;
  x = std::clamp(x, r.lo, r.hi);
  const std::int64_t num = 2 * (x - r.lo) * 255 + (r.hi - r.lo);
  return static_cast<std::uint8_t>(num / (2 * (r.hi - r.lo)));
}

// The run's tally behind report_preprocess_warnings(): sums, minima and maxima only, so
// it is the same whatever order the frames came in.
struct Tally {
  std::mutex mu;
  std::int64_t frames = 0;
  std::int64_t emptied = 0, thin = 0, constant = 0;
  std::int64_t emptied_max_lo = 0, emptied_max_hi = 0;  // the emptied frames' maxima
  double thin_least = 1;                                // the smallest fraction kept
  double cut_lo = 0, cut_hi = 0;                         // the cuts that emptied
  bool any_cut = false;
  std::int64_t constant_lo = 0, constant_hi = 0;         // the constant frames' levels
  std::string threshold;                                 // as the option was given
};
Tally& tally() {
  static Tally t;
  return t;
}

std::string threshold_text(const Threshold& t) {
  if (t.kind == Threshold::Kind::percentile) return "p" + io::format_number(t.value);
  return io::format_number(t.value);
}

void count_frame(const std::vector<std::int64_t>& hist, double cut, const Threshold& th) {
  std::int64_t n = 0, kept = 0, lo = -1, hi = -1;
  for (std::size_t v = 0; v < hist.size(); ++v) {
    if (!hist[v]) continue;
    n += hist[v];
    if (static_cast<double>(v) >= cut) kept += hist[v];
    if (lo < 0) lo = static_cast<std::int64_t>(v);
    hi = static_cast<std::int64_t>(v);
  }
  Tally& t = tally();
  std::lock_guard<std::mutex> lk(t.mu);
  ++t.frames;
  if (n == 0) return;  // everything masked: nothing to say about its pixels
  if (lo == hi) {
    t.constant_lo = t.constant ? std::min(t.constant_lo, lo) : lo;
    t.constant_hi = t.constant ? std::max(t.constant_hi, hi) : hi;
    ++t.constant;
  }
  if (th.kind == Threshold::Kind::none) return;
  const double frac = static_cast<double>(kept) / static_cast<double>(n);
  if (kept == 0 || frac < 1e-3) {
    t.threshold = threshold_text(th);
    t.cut_lo = t.any_cut ? std::min(t.cut_lo, cut) : cut;
    t.cut_hi = t.any_cut ? std::max(t.cut_hi, cut) : cut;
    t.any_cut = true;
  }
  if (kept == 0) {
    t.emptied_max_lo = t.emptied ? std::min(t.emptied_max_lo, hi) : hi;
    t.emptied_max_hi = t.emptied ? std::max(t.emptied_max_hi, hi) : hi;
    ++t.emptied;
  } else if (frac < 1e-3) {
    t.thin_least = std::min(t.thin_least, frac);
    ++t.thin;
  }
}

template <class T>
cv::Mat threshold_and_rescale(const Region& reg, const PreprocessOptions& opt,
                              PreprocessInfo& info) {
  const auto hist = histogram<T>(reg);
  const double cut = resolve_threshold(opt.threshold, hist);
  count_frame(hist, cut, opt.threshold);
  info.threshold = cut;
  info.range = range_after_threshold(hist, cut);
  const std::size_t nbins = hist.size();
  Range use = info.range;
  if (opt.rescale == Rescale::global) {
    if (!opt.global_range || !opt.global_range->valid)
      throw std::invalid_argument("global rescale needs the sequence's range");
    use = *opt.global_range;
  }
  cv::Mat out;
  if (opt.rescale == Rescale::none) {
    std::vector<T> lut(nbins);
    for (std::size_t v = 0; v < nbins; ++v)
      lut[v] = static_cast<double>(v) < cut ? T(0) : static_cast<T>(v);
    out.create(reg.mat.rows, reg.mat.cols, reg.mat.type());
    for (int y = 0; y < reg.mat.rows; ++y) {
      const T* in = reg.mat.ptr<T>(y);
      T* o = out.ptr<T>(y);
      for (int x = 0; x < reg.mat.cols; ++x) o[x] = lut[in[x]];
    }
  } else {
    std::vector<std::uint8_t> lut(nbins);
    for (std::size_t v = 0; v < nbins; ++v)
      lut[v] = rescale_value(static_cast<double>(v) < cut ? 0 : static_cast<std::int64_t>(v), use);
    out.create(reg.mat.rows, reg.mat.cols, CV_8UC1);
    for (int y = 0; y < reg.mat.rows; ++y) {
      const T* in = reg.mat.ptr<T>(y);
      std::uint8_t* o = out.ptr<std::uint8_t>(y);
      for (int x = 0; x < reg.mat.cols; ++x) o[x] = lut[in[x]];
    }
  }
  if (!reg.mask.empty()) out.setTo(0, reg.mask == 0);
  return out;
}

// Downscale by K: each output pixel is the mean of a K x K block, rounded half up
// (exactly: (2 sum + n) / 2n in integers). When K does not divide the size, the last
// column and row of blocks are partial, and their means are over the pixels they have:
// the output is ceil(w/K) x ceil(h/K) and no pixel is dropped (issue 14.7). cv::resize's
// INTER_AREA at a non-integer ratio (floor(w/K) pixels) weighs fractions of pixels and
// differed from block means by up to 60 grey levels; at integer ratios it rounds halves
// up for K = 2 and to even for K = 4 and 8, so even there it was not one rule.
template <class T>
cv::Mat block_means(const cv::Mat& in, int k) {
  const int w = in.cols, h = in.rows;
  const int ow = (w + k - 1) / k, oh = (h + k - 1) / k;
  cv::Mat out(oh, ow, in.type());
  std::vector<std::uint64_t> sum(static_cast<std::size_t>(ow));
  for (int oy = 0; oy < oh; ++oy) {
    std::fill(sum.begin(), sum.end(), 0);
    const int y0 = oy * k, y1 = std::min(h, y0 + k);
    for (int y = y0; y < y1; ++y) {
      const T* row = in.ptr<T>(y);
      for (int ox = 0, x = 0; ox < ow; ++ox) {
        std::uint64_t s = 0;
        for (const int xe = std::min(w, x + k); x < xe; ++x) s += row[x];
        sum[static_cast<std::size_t>(ox)] += s;
      }
    }
    T* o = out.ptr<T>(oy);
    const std::uint64_t rows = static_cast<std::uint64_t>(y1 - y0);
    for (int ox = 0; ox < ow; ++ox) {
      const std::uint64_t n = rows * static_cast<std::uint64_t>(std::min(w, (ox + 1) * k) - ox * k);
      o[ox] = static_cast<T>((2 * sum[static_cast<std::size_t>(ox)] + n) / (2 * n));
    }
  }
  return out;
}

// Block means over the kept pixels only (masked pixels are outside, not dark): a block
// with no kept pixel is 0 and out; `kept` (the block mask, 0/1) is filled.
template <class T>
cv::Mat block_means_masked(const cv::Mat& in, const cv::Mat& mask, int k, std::vector<std::uint8_t>& kept) {
  const int w = in.cols, h = in.rows;
  const int ow = (w + k - 1) / k, oh = (h + k - 1) / k;
  cv::Mat out(oh, ow, in.type());
  kept.assign(static_cast<std::size_t>(ow) * static_cast<std::size_t>(oh), 0);
  std::vector<std::uint64_t> sum(static_cast<std::size_t>(ow)), cnt(static_cast<std::size_t>(ow));
  for (int oy = 0; oy < oh; ++oy) {
    std::fill(sum.begin(), sum.end(), 0);
    std::fill(cnt.begin(), cnt.end(), 0);
    const int y0 = oy * k, y1 = std::min(h, y0 + k);
    for (int y = y0; y < y1; ++y) {
      const T* row = in.ptr<T>(y);
      const std::uint8_t* mrow = mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < w; ++x)
        if (mrow[x]) sum[static_cast<std::size_t>(x / k)] += row[x], ++cnt[static_cast<std::size_t>(x / k)];
    }
    T* o = out.ptr<T>(oy);
    for (int ox = 0; ox < ow; ++ox) {
      const std::uint64_t n = cnt[static_cast<std::size_t>(ox)];
      o[ox] = n ? static_cast<T>((2 * sum[static_cast<std::size_t>(ox)] + n) / (2 * n)) : T(0);
      kept[static_cast<std::size_t>(ox) + static_cast<std::size_t>(ow) * static_cast<std::size_t>(oy)] = n ? 1 : 0;
    }
  }
  return out;
}

}  // namespace

MaskCircle MaskCircle::parse(const std::string& text) {
  const auto v = parse_numbers(text, "mask circle");
  if (v.size() != 3 || !(v[2] > 0))
    throw std::invalid_argument("mask circle: '" + text + "' (expected X,Y,R in pixels, R > 0)");
  return MaskCircle{v[0], v[1], v[2]};
}
std::string MaskCircle::text() const { return numbers_text({x, y, r}); }
bool MaskCircle::contains(double px, double py) const {
  const double dx = px - x, dy = py - y;
  return dx * dx + dy * dy <= r * r;
}
std::array<double, 4> MaskCircle::bounds() const { return {x - r, y - r, x + r, y + r}; }

MaskPolygon MaskPolygon::parse(const std::string& text) {
  MaskPolygon p;
  p.xy = parse_numbers(text, "mask polygon");
  if (p.xy.size() % 2 != 0)
    throw std::invalid_argument("mask polygon: '" + text + "' has " + std::to_string(p.xy.size()) +
                                " numbers (expected pairs X1,Y1,X2,Y2,...)");
  if (p.xy.size() < 6)
    throw std::invalid_argument("mask polygon: '" + text + "' has " + std::to_string(p.xy.size() / 2) +
                                " vertices (at least 3)");
  // Degenerate: every vertex on one line (or all the same point), so the polygon keeps
  // no pixel but those on its edges. Exact cross products for integer coordinates. (Not
  // the signed area: a bow tie's two halves cancel in it.)
  const std::size_t n = p.xy.size() / 2;
  const double x0 = p.xy[0], y0 = p.xy[1];
  std::size_t k = 1;
  while (k < n && p.xy[2 * k] == x0 && p.xy[2 * k + 1] == y0) ++k;
  bool flat = true;
  for (std::size_t i = k + 1; k < n && i < n && flat; ++i)
    flat = (p.xy[2 * k] - x0) * (p.xy[2 * i + 1] - y0) - (p.xy[2 * i] - x0) * (p.xy[2 * k + 1] - y0) == 0;
  if (flat)
    throw std::invalid_argument("mask polygon: '" + text + "' is degenerate (no area: its vertices are on one line)");
  return p;
}
std::string MaskPolygon::text() const { return numbers_text(xy); }
bool MaskPolygon::contains(double px, double py) const {
  // Even-odd crossing count of a ray to +x, with a point on an edge inside. Signs of exact
  // cross products for integer coordinates (products of numbers below 2^26 are exact).
  const std::size_t n = xy.size() / 2;
  bool in = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const double ax = xy[2 * j], ay = xy[2 * j + 1], bx = xy[2 * i], by = xy[2 * i + 1];
    const double cross = (bx - ax) * (py - ay) - (px - ax) * (by - ay);
    if (cross == 0 && px >= std::min(ax, bx) && px <= std::max(ax, bx) && py >= std::min(ay, by) &&
        py <= std::max(ay, by))
      return true;  // on the edge
    if ((ay > py) != (by > py)) {
      // The edge crosses the ray's line; the crossing is right of the point when the
      // point is left of the edge directed upwards.
      if ((by > ay) ? cross > 0 : cross < 0) in = !in;
    }
  }
  return in;
}
std::array<double, 4> MaskPolygon::bounds() const {
  std::array<double, 4> b{xy[0], xy[1], xy[0], xy[1]};
  for (std::size_t i = 0; i + 1 < xy.size(); i += 2) {
    b[0] = std::min(b[0], xy[i]), b[2] = std::max(b[2], xy[i]);
    b[1] = std::min(b[1], xy[i + 1]), b[3] = std::max(b[3], xy[i + 1]);
  }
  return b;
}

Threshold Threshold::parse(const std::string& text) {
  Threshold t;
  if (text == "none") {
    t.kind = Kind::none;
    return t;
  }
  std::string num = text;
  bool pct = false;
  if (!num.empty() && (num.front() == 'p' || num.front() == 'P')) num.erase(0, 1), pct = true;
  else if (!num.empty() && num.back() == '%') num.pop_back(), pct = true;
  t.value = parse_number(num, "threshold");
  t.kind = pct ? Kind::percentile : Kind::absolute;
  if (pct && (t.value < 0 || t.value > 100))
    throw std::invalid_argument("threshold: percentile " + text + " is not in 0..100");
  return t;
}

Rescale parse_rescale(const std::string& text) {
  if (text == "frame") return Rescale::frame;
  if (text == "global") return Rescale::global;
  if (text == "none") return Rescale::none;
  throw std::invalid_argument("rescale: '" + text + "' (expected frame, global or none)");
}

Roi Roi::parse(const std::string& text) {
  auto v = parse_ints(text, "roi");
  if (v.size() != 4 || v[0] < 0 || v[1] < 0 || v[2] <= 0 || v[3] <= 0)
    throw std::invalid_argument("roi: '" + text + "' (expected x,y,width,height, width/height > 0)");
  return Roi{v[0], v[1], v[2], v[3]};
}

void Range::merge(const Range& o) {
  if (!o.valid) return;
  if (!valid) {
    *this = o;
    return;
  }
  lo = std::min(lo, o.lo);
  hi = std::max(hi, o.hi);
}

std::vector<std::uint8_t> mask_of(const GreyImage& frame, const PreprocessOptions& opt) {
  if (!opt.masked()) return {};
  PreprocessOptions o;  // the masks alone, on the whole (cropped) frame
  o.mask = opt.mask;
  o.mask_circle = opt.mask_circle;
  o.mask_polygon = opt.mask_polygon;
  o.crop_width = opt.crop_width;
  o.crop_height = opt.crop_height;
  const Region reg = region_of(frame, o);
  std::vector<std::uint8_t> kept(static_cast<std::size_t>(reg.mask.rows) * static_cast<std::size_t>(reg.mask.cols));
  for (int y = 0; y < reg.mask.rows; ++y) {
    const std::uint8_t* mr = reg.mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < reg.mask.cols; ++x)
      kept[static_cast<std::size_t>(x) + static_cast<std::size_t>(reg.mask.cols) * static_cast<std::size_t>(y)] = mr[x] ? 1 : 0;
  }
  return kept;
}

Range thresholded_range(const GreyImage& in, const PreprocessOptions& opt) {
  Region reg = region_of(in, opt);
  if (reg.mat.depth() == CV_8U) {
    auto h = histogram<std::uint8_t>(reg);
    return range_after_threshold(h, resolve_threshold(opt.threshold, h));
  }
  auto h = histogram<std::uint16_t>(reg);
  return range_after_threshold(h, resolve_threshold(opt.threshold, h));
}

GreyImage preprocess(const GreyImage& in, const PreprocessOptions& opt, PreprocessInfo* info) {
  if (opt.close_radius < 0) throw std::invalid_argument("close radius must be >= 0");
  if (opt.downscale < 1) throw std::invalid_argument("downscale factor must be >= 1");
  Region reg = region_of(in, opt);
  PreprocessInfo local;
  cv::Mat m = reg.mat.depth() == CV_8U ? threshold_and_rescale<std::uint8_t>(reg, opt, local)
                                       : threshold_and_rescale<std::uint16_t>(reg, opt, local);
  if (opt.close_radius > 0) {
    const int k = 2 * opt.close_radius + 1;
    const cv::Mat se = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k));
    cv::Mat dil;
    cv::dilate(m, dil, se);  // masked pixels are 0 here: neutral for the max
    // Masked pixels are outside, as the frame's border is to OpenCV's default border
    // value: the highest level is neutral for the erosion's min, so the mask's edge does
    // not darken the kept pixels beside it.
    if (!reg.mask.empty()) dil.setTo(dil.depth() == CV_8U ? 255 : 65535, reg.mask == 0);
    cv::erode(dil, m, se);
    if (!reg.mask.empty()) m.setTo(0, reg.mask == 0);
  }
  std::vector<std::uint8_t> kept;
  if (opt.downscale > 1) {
    if (opt.downscale > m.cols || opt.downscale > m.rows)
      throw std::invalid_argument("downscale factor larger than the image");
    if (!reg.mask.empty())
      m = m.depth() == CV_8U ? block_means_masked<std::uint8_t>(m, reg.mask, opt.downscale, kept)
                             : block_means_masked<std::uint16_t>(m, reg.mask, opt.downscale, kept);
    else
      m = m.depth() == CV_8U ? block_means<std::uint8_t>(m, opt.downscale) : block_means<std::uint16_t>(m, opt.downscale);
  } else if (!reg.mask.empty() && info) {
    kept.resize(static_cast<std::size_t>(m.cols) * static_cast<std::size_t>(m.rows));
    for (int y = 0; y < m.rows; ++y) {
      const std::uint8_t* mr = reg.mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < m.cols; ++x) kept[static_cast<std::size_t>(x) + static_cast<std::size_t>(m.cols) * static_cast<std::size_t>(y)] = mr[x] ? 1 : 0;
    }
  }
  if (info) {
    *info = std::move(local);
    info->kept = std::move(kept);
  }
  return detail::to_grey_image(m);
}

FloatImage gradient_squared(const GreyImage& in) {
  cv::Mat src = detail::view_of(in), gx, gy;
  cv::Sobel(src, gx, CV_32F, 1, 0, 3, 1.0 / 8.0);
  cv::Sobel(src, gy, CV_32F, 0, 1, 3, 1.0 / 8.0);
  cv::Mat g2 = gx.mul(gx) + gy.mul(gy);
  FloatImage f;
  f.width = in.width;
  f.height = in.height;
  f.data.resize(static_cast<std::size_t>(in.width * in.height));
  for (int y = 0; y < g2.rows; ++y) {
    const float* row = g2.ptr<float>(y);
    std::copy(row, row + g2.cols, f.data.begin() + static_cast<std::ptrdiff_t>(y) * g2.cols);
  }
  return f;
}

GreyImage to_8bit(const GreyImage& in) {
  if (in.bits == 8) return in;
  GreyImage out;
  out.width = in.width;
  out.height = in.height;
  out.bits = 8;
  out.u8.resize(in.u16.size());
  for (std::size_t i = 0; i < in.u16.size(); ++i)
    out.u8[i] = static_cast<std::uint8_t>((std::uint32_t(in.u16[i]) * 255u * 2u + 65535u) /
                                          (2u * 65535u));
  return out;
}

GreyImage to_8bit_preview(const FloatImage& f) {
  GreyImage out;
  out.width = f.width;
  out.height = f.height;
  out.bits = 8;
  out.u8.assign(f.data.size(), 0);
  if (f.data.empty()) return out;
  auto [lo, hi] = std::minmax_element(f.data.begin(), f.data.end());
  const double a = *lo, b = *hi;
  if (b <= a) return out;
  for (std::size_t i = 0; i < f.data.size(); ++i)
    out.u8[i] = static_cast<std::uint8_t>(std::lround((f.data[i] - a) * 255.0 / (b - a)));
  return out;
}

std::vector<std::string> report_preprocess_warnings(const std::string& what) {
  Tally& t = tally();
  std::vector<std::string> lines;
  {
    std::lock_guard<std::mutex> lk(t.mu);
    const auto range = [](auto lo, auto hi) {
      return lo == hi ? io::format_number(static_cast<double>(lo))
                      : io::format_number(static_cast<double>(lo)) + ".." + io::format_number(static_cast<double>(hi));
    };
    const std::string of = " of " + std::to_string(t.frames) + " frame" + (t.frames == 1 ? "" : "s");
    const std::string cut = t.threshold.find('p') == 0 ? " (cut at " + range(t.cut_lo, t.cut_hi) + ")" : "";
    if (t.frames == 1 && t.emptied == 1)
      lines.push_back(what + ": the threshold " + t.threshold + cut + " keeps no pixel: the frame's maximum is " +
                      range(t.emptied_max_lo, t.emptied_max_hi) + "; the output is all black");
    else if (t.emptied > 0)
      lines.push_back(what + ": the threshold " + t.threshold + cut + " keeps no pixel in " +
                      std::to_string(t.emptied) + of + " (their maxima: " +
                      range(t.emptied_max_lo, t.emptied_max_hi) + "); those frames are all black");
    if (t.thin > 0)
      lines.push_back(what + ": the threshold " + t.threshold + cut + " keeps under 0.1% of the pixels in " +
                      std::to_string(t.thin) + of + " (as few as " +
                      io::format_number(100 * t.thin_least, 2) + "%)");
    if (t.constant > 0 && t.constant == t.frames && t.frames > 1)
      lines.push_back(what + ": the series is constant: every one of its " + std::to_string(t.frames) +
                      " frames has a single grey level (" + range(t.constant_lo, t.constant_hi) +
                      "), so it has no topology");
    else if (t.constant > 0)
      lines.push_back(what + ": " + (t.frames == 1 ? std::string("the frame is") : std::to_string(t.constant) + of + " are") +
                      " constant (a single grey level: " + range(t.constant_lo, t.constant_hi) +
                      "), with no topology");
    t.frames = t.emptied = t.thin = t.constant = 0;
    t.thin_least = 1;
    t.any_cut = false;
  }
  for (const auto& l : lines) io::log_warn(l);
  return lines;
}

std::shared_ptr<const GreyImage> read_mask(const std::string& file) {
  auto g = to_8bit(read_grey_image(file));
  std::uint8_t hi = 0;
  for (auto v : g.u8) hi = std::max(hi, v);
  std::size_t between = 0;
  for (auto v : g.u8) between += v != 0 && v != hi;
  if (between > 0) {
    const int cut = (hi + 1) / 2;
    io::log_warn(file + ": the mask is not two-valued (" + std::to_string(between) + " of " +
                 std::to_string(g.u8.size()) + " pixels between 0 and " + std::to_string(hi) +
                 ", as in a JPEG); pixels >= " + std::to_string(cut) + " are kept");
    for (auto& v : g.u8) v = v >= cut ? 255 : 0;
  }
  return std::make_shared<GreyImage>(std::move(g));
}

}  // namespace forcescape::imaging
