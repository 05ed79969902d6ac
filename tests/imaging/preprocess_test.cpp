// The preprocessing steps one at a time, against hand-computed values and against the
// OpenCV calls the thesis' pipeline names (dilate/erode with MORPH_ELLIPSE, INTER_AREA).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "forcescape/imaging/apparatus.hpp"
#include "forcescape/imaging/preprocess.hpp"
#include "test_support.hpp"

using namespace forcescape::imaging;

namespace {

GreyImage from_mat(const cv::Mat& m) {
  GreyImage g;
  g.width = m.cols;
  g.height = m.rows;
  g.bits = m.depth() == CV_16U ? 16 : 8;
  cv::Mat c = m.clone();
  if (g.bits == 8) g.u8.assign(c.datastart, c.dataend);
  else g.u16.assign(reinterpret_cast<const std::uint16_t*>(c.datastart),
                    reinterpret_cast<const std::uint16_t*>(c.dataend));
  return g;
}

GreyImage row(std::vector<std::uint8_t> v) {
  GreyImage g;
  g.width = static_cast<std::int64_t>(v.size());
  g.height = 1;
  g.u8 = std::move(v);
  return g;
}

PreprocessOptions no_close() {
  PreprocessOptions o;
  o.close_radius = 0;
  return o;
}

// Exact round-half-up of (x - lo) * 255 / (hi - lo).
int exact_rescale(int x, int lo, int hi) {
  return static_cast<int>(std::floor((x - lo) * 255.0 / (hi - lo) + 0.5));
}

}  // namespace

TEST(Threshold, BelowIsZeroAtOrAboveKept) {
  auto o = no_close();
  o.rescale = Rescale::none;
  auto out = preprocess(row({0, 89, 90, 91, 200, 255}), o);
  EXPECT_EQ(out.u8, (std::vector<std::uint8_t>{0, 0, 90, 91, 200, 255}));
  o.threshold = Threshold::parse("none");
  EXPECT_EQ(preprocess(row({0, 89, 90}), o).u8, (std::vector<std::uint8_t>{0, 89, 90}));
  o.threshold = Threshold::parse("90.5");
  EXPECT_EQ(preprocess(row({90, 91}), o).u8, (std::vector<std::uint8_t>{0, 91}));
}

TEST(Threshold, Percentile) {
  // 100 pixels valued 0..99: p90 -> smallest v with #(<= v) >= 90, i.e. 89: keeps 89..99
  std::vector<std::uint8_t> v(100);
  for (int i = 0; i < 100; ++i) v[i] = static_cast<std::uint8_t>(i);
  auto o = no_close();
  o.rescale = Rescale::none;
  o.threshold = Threshold::parse("p90");
  PreprocessInfo info;
  auto out = preprocess(row(v), o, &info);
  EXPECT_EQ(info.threshold, 89);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(out.u8[i], i < 89 ? 0 : i);
  o.threshold = Threshold::parse("100%");
  preprocess(row(v), o, &info);
  EXPECT_EQ(info.threshold, 99);
  o.threshold = Threshold::parse("p0");
  preprocess(row(v), o, &info);
  EXPECT_EQ(info.threshold, 0);
  EXPECT_THROW(Threshold::parse("p101"), std::invalid_argument);
  EXPECT_THROW(Threshold::parse("ninety"), std::invalid_argument);
}

TEST(Rescale, ExactRoundHalfUpMinMax) {
  auto o = no_close();
  // after threshold 90: {0, 0, 90, 91, 200}: lo = 0, hi = 200
  auto out = preprocess(row({5, 89, 90, 91, 200}), o);
  EXPECT_EQ(out.u8, (std::vector<std::uint8_t>{0, 0, static_cast<std::uint8_t>(exact_rescale(90, 0, 200)),
                                               static_cast<std::uint8_t>(exact_rescale(91, 0, 200)),
                                               255}));
  // nothing dropped: lo = min of the frame
  o.threshold = Threshold::parse("none");
  out = preprocess(row({100, 101, 102, 110}), o);
  EXPECT_EQ(out.u8, (std::vector<std::uint8_t>{0, 26, 51, 255}));  // 25.5 -> 26, 51 exactly
  // constant frame -> 0 (as cv2.normalize)
  EXPECT_EQ(preprocess(row({7, 7, 7}), o).u8, (std::vector<std::uint8_t>{0, 0, 0}));
  // every 16-bit value against the formula
  cv::Mat m16 = synthetic_frame(64, 50, 5, CV_16U);
  auto g16 = from_mat(m16);
  PreprocessInfo info;
  auto r16 = preprocess(g16, o, &info);
  EXPECT_EQ(r16.bits, 8);
  double lo = 0, hi = 0;
  cv::minMaxLoc(m16, &lo, &hi);
  EXPECT_EQ(info.range.lo, static_cast<std::int64_t>(lo));
  EXPECT_EQ(info.range.hi, static_cast<std::int64_t>(hi));
  for (std::size_t i = 0; i < g16.u16.size(); ++i)
    ASSERT_EQ(r16.u8[i], exact_rescale(g16.u16[i], static_cast<int>(lo), static_cast<int>(hi)));
}

TEST(Rescale, GlobalRangeClampsAndIsRequired) {
  auto o = no_close();
  o.threshold = Threshold::parse("none");
  o.rescale = Rescale::global;
  EXPECT_THROW(preprocess(row({1, 2}), o), std::invalid_argument);
  o.global_range = Range{10, 20, true};
  EXPECT_EQ(preprocess(row({5, 10, 15, 20, 30}), o).u8,
            (std::vector<std::uint8_t>{0, 0, 128, 255, 255}));
  Range a{3, 9, true}, b{1, 5, true}, none;
  a.merge(b);
  a.merge(none);
  EXPECT_EQ(a.lo, 1);
  EXPECT_EQ(a.hi, 9);
}

TEST(Rescale, NoneKeeps16Bit) {
  auto o = no_close();
  o.rescale = Rescale::none;
  o.threshold = Threshold::parse("1000");
  cv::Mat m16 = synthetic_frame(20, 10, 6, CV_16U);
  auto g = from_mat(m16);
  auto out = preprocess(g, o);
  ASSERT_EQ(out.bits, 16);
  for (std::size_t i = 0; i < g.u16.size(); ++i)
    ASSERT_EQ(out.u16[i], g.u16[i] < 1000 ? 0 : g.u16[i]);
  auto e = to_8bit(out);
  for (std::size_t i = 0; i < g.u16.size(); ++i)
    ASSERT_EQ(e.u8[i], static_cast<int>(std::floor(out.u16[i] * 255.0 / 65535.0 + 0.5)));
}

TEST(Closing, EqualsOpenCvDilateThenErodeWithEllipse) {
  cv::Mat m = synthetic_frame(73, 61, 7, CV_8U);
  for (int r : {1, 2, 3, 5}) {
    PreprocessOptions o;
    o.threshold = Threshold::parse("none");
    o.rescale = Rescale::none;
    o.close_radius = r;
    const cv::Mat se = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
    cv::Mat d, expect;
    cv::dilate(m, d, se);
    cv::erode(d, expect, se);
    EXPECT_EQ(max_abs_diff(as_mat(preprocess(from_mat(m), o)), expect), 0) << "R=" << r;
  }
  // a one-pixel dark gap inside a bright region is closed
  cv::Mat g(9, 9, CV_8U, cv::Scalar(200));
  g.at<std::uint8_t>(4, 4) = 0;
  PreprocessOptions o;
  o.threshold = Threshold::parse("none");
  o.rescale = Rescale::none;
  o.close_radius = 1;
  EXPECT_EQ(preprocess(from_mat(g), o).u8[4 + 9 * 4], 200);
}

TEST(RoiMaskDownscale, CropMaskAndAreaMean) {
  cv::Mat m = synthetic_frame(80, 60, 8, CV_8U);
  PreprocessOptions o;
  o.threshold = Threshold::parse("none");
  o.rescale = Rescale::none;
  o.close_radius = 0;
  o.roi = Roi::parse("10,5,40,30");
  auto c = preprocess(from_mat(m), o);
  EXPECT_EQ(c.width, 40);
  EXPECT_EQ(c.height, 30);
  EXPECT_EQ(max_abs_diff(as_mat(c), m(cv::Rect(10, 5, 40, 30))), 0);
  o.roi = Roi::parse("50,5,40,30");
  EXPECT_THROW(preprocess(from_mat(m), o), std::invalid_argument);
  EXPECT_THROW(Roi::parse("1,2,3"), std::invalid_argument);

  // mask: a bright masked-out pixel does not set the max, and stays 0
  cv::Mat g(4, 4, CV_8U, cv::Scalar(100));
  g.at<std::uint8_t>(0, 0) = 250;
  g.at<std::uint8_t>(3, 3) = 150;
  cv::Mat mask(4, 4, CV_8U, cv::Scalar(255));
  mask.at<std::uint8_t>(0, 0) = 0;
  PreprocessOptions q;
  q.close_radius = 0;
  q.threshold = Threshold::parse("none");
  q.mask = std::make_shared<GreyImage>(from_mat(mask));
  auto r = preprocess(from_mat(g), q);
  EXPECT_EQ(r.u8[0], 0);
  EXPECT_EQ(r.u8[15], 255);  // 150 is the max of the kept pixels
  EXPECT_EQ(r.u8[1], 0);     // 100 the min
  q.mask = std::make_shared<GreyImage>(from_mat(cv::Mat(3, 3, CV_8U, cv::Scalar(1))));
  EXPECT_THROW(preprocess(from_mat(g), q), std::invalid_argument);

  // downscale: K x K block means; where K divides the size (and K is odd: no halves to
  // round) that is cv::resize INTER_AREA
  PreprocessOptions s;
  s.threshold = Threshold::parse("none");
  s.rescale = Rescale::none;
  s.close_radius = 0;
  s.downscale = 3;
  cv::Mat expect, m78 = m(cv::Rect(0, 0, 78, 60));
  cv::resize(m78, expect, cv::Size(26, 20), 0, 0, cv::INTER_AREA);
  auto d = preprocess(from_mat(m78.clone()), s);
  EXPECT_EQ(d.width, 26);
  EXPECT_EQ(max_abs_diff(as_mat(d), expect), 0);
  EXPECT_EQ(preprocess(from_mat(m), s).width, 27);  // 80 = 26 * 3 + 2: a partial column
}

// Issue 14.7: when K does not divide the size, cv::resize(INTER_AREA) to floor(w/K)
// weighed fractions of pixels and differed from the documented K x K block means by up
// to 83 grey levels (stripes, measured). Now the block means exactly, the last blocks
// partial (means over the pixels they have), rounded half up, against numpy.
TEST(Downscale, BlockMeansEqualNumpyAtAnyK) {
  auto dir = scratch_dir("downscale");
  if (!python_has("cv2, numpy")) {
    FORCESCAPE_MISSING_ORACLE() << FORCESCAPE_PYTHON << " lacks cv2/numpy (python3-opencv, python3-numpy)";
    return;
  }
  std::mt19937 rng(7);
  struct Case {
    int w, h, k, depth;
  };
  const Case cases[] = {{83, 61, 4, CV_8U}, {80, 60, 3, CV_8U}, {50, 37, 7, CV_16U}, {64, 48, 4, CV_8U},
                        {65, 49, 2, CV_16U}, {9, 5, 5, CV_8U},  {31, 33, 8, CV_8U}};
  for (const Case& c : cases) {
    cv::Mat a(c.h, c.w, c.depth);
    std::uniform_int_distribution<int> v(0, c.depth == CV_8U ? 255 : 65535);
    for (int y = 0; y < c.h; ++y)
      for (int x = 0; x < c.w; ++x) {
        const int val = (x % 2) ? v(rng) : (c.depth == CV_8U ? 255 : 65535) * (y % 3 == 0);  // stripes + noise
        if (c.depth == CV_8U) a.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(val);
        else a.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(val);
      }
    const std::string tag = std::to_string(c.w) + "x" + std::to_string(c.h) + "_k" + std::to_string(c.k);
    const fs::path in = dir / (tag + ".png"), want = dir / (tag + "_numpy.png");
    ASSERT_TRUE(cv::imwrite(in.string(), a));
    const std::string py =
        "import sys, cv2, numpy as np\n"
        "a = cv2.imread(sys.argv[1], cv2.IMREAD_UNCHANGED).astype(np.float64)\n"
        "k = int(sys.argv[3]); h, w = a.shape\n"
        "H, W = -(-h // k), -(-w // k)\n"
        "p = np.full((H * k, W * k), np.nan); p[:h, :w] = a\n"
        "m = np.nanmean(p.reshape(H, k, W, k), axis=(1, 3))\n"
        "out = np.floor(m + 0.5).astype(cv2.imread(sys.argv[1], cv2.IMREAD_UNCHANGED).dtype)\n"
        "cv2.imwrite(sys.argv[2], out)\n";
    std::ofstream(dir / "oracle.py") << py;
    std::string log;
    ASSERT_EQ(run_shell(std::string(FORCESCAPE_PYTHON) + " '" + (dir / "oracle.py").string() + "' '" + in.string() +
                            "' '" + want.string() + "' " + std::to_string(c.k),
                        &log),
              0)
        << log;
    PreprocessOptions o;
    o.threshold = Threshold::parse("none");
    o.rescale = Rescale::none;
    o.close_radius = 0;
    o.downscale = c.k;
    const GreyImage got = preprocess(from_mat(a), o);
    const cv::Mat ref = cv::imread(want.string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(got.width, ref.cols) << tag;
    ASSERT_EQ(got.height, ref.rows) << tag;
    EXPECT_EQ(max_abs_diff(as_mat(got), ref), 0) << tag;
  }
}

TEST(GradientSquared, UnitRampIsOne) {
  cv::Mat ramp(10, 12, CV_8U);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 12; ++x) ramp.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(3 * x);
  auto f = gradient_squared(from_mat(ramp));
  for (int y = 1; y < 9; ++y)
    for (int x = 1; x < 11; ++x) EXPECT_FLOAT_EQ(f.data[x + 12 * y], 9.0f);
  auto p = to_8bit_preview(f);
  EXPECT_EQ(p.width, 12);
}

TEST(Options, ParseErrors) {
  EXPECT_THROW(parse_rescale("sometimes"), std::invalid_argument);
  EXPECT_EQ(parse_rescale("global"), Rescale::global);
  PreprocessOptions o;
  o.close_radius = -1;
  EXPECT_THROW(preprocess(row({1}), o), std::invalid_argument);
  o.close_radius = 0;
  o.downscale = 0;
  EXPECT_THROW(preprocess(row({1}), o), std::invalid_argument);
  EXPECT_THROW(preprocess(GreyImage{}, PreprocessOptions{}), std::invalid_argument);
}

// ---- Apparatus masks (issue 16.4) ------------------------------------------------------

namespace {

// The kept pixels of a frame under a shape, as preprocess() reports them.
std::vector<std::uint8_t> kept_of(const PreprocessOptions& shapes, int w, int h) {
  PreprocessOptions o = shapes;
  o.threshold = Threshold::parse("none");
  o.rescale = Rescale::none;
  o.close_radius = 0;
  PreprocessInfo info;
  preprocess(from_mat(cv::Mat(h, w, CV_8U, cv::Scalar(7))), o, &info);
  return info.kept;
}

std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

// Pixel (x, y) is the point (x, y); the circle's boundary is inside: a radius-5 circle at
// a pixel centre keeps the 81 lattice points with dx^2 + dy^2 <= 25 (Gauss' count), among
// them (15, 10), (10, 15), (13, 14) (9 + 16 = 25), not (14, 14) (32).
TEST(MaskShapes, CircleKeepsPixelCentresBoundaryIncluded) {
  PreprocessOptions o;
  o.mask_circle = MaskCircle::parse("10,10,5");
  const auto k = kept_of(o, 21, 21);
  std::size_t n = 0;
  for (auto v : k) n += v;
  EXPECT_EQ(n, 81u);
  const auto at = [&](int x, int y) { return k[static_cast<std::size_t>(x + 21 * y)]; };
  EXPECT_EQ(at(15, 10), 1);
  EXPECT_EQ(at(10, 15), 1);
  EXPECT_EQ(at(13, 14), 1);
  EXPECT_EQ(at(14, 14), 0);
  EXPECT_EQ(at(16, 10), 0);
  // Independently: every pixel against the definition, at a centre between pixels and a
  // radius that is not an integer; a circle partly off the frame keeps its part.
  for (const char* c : {"7.5,9.5,6.2", "0,0,8", "20,3,4.5"}) {
    PreprocessOptions q;
    q.mask_circle = MaskCircle::parse(c);
    const auto kk = kept_of(q, 21, 17);
    const auto v = *q.mask_circle;
    for (int y = 0; y < 17; ++y)
      for (int x = 0; x < 21; ++x)
        EXPECT_EQ(kk[static_cast<std::size_t>(x + 21 * y)],
                  (x - v.x) * (x - v.x) + (y - v.y) * (y - v.y) <= v.r * v.r ? 1 : 0)
            << c << " at " << x << "," << y;
  }
}

// The polygon's edges and vertices are inside; even-odd where edges cross (a bow tie's
// two triangles are kept, the crossing point too).
TEST(MaskShapes, PolygonKeepsInsideAndEdges) {
  PreprocessOptions o;
  o.mask_polygon = MaskPolygon::parse("2,2,6,2,6,6,2,6");  // a square: 5 x 5 lattice points
  auto k = kept_of(o, 10, 10);
  std::size_t n = 0;
  for (auto v : k) n += v;
  EXPECT_EQ(n, 25u);
  o.mask_polygon = MaskPolygon::parse("0,0,10,0,0,10");  // x, y >= 0, x + y <= 10: 66 points
  k = kept_of(o, 12, 12);
  n = 0;
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 12; ++x) {
      EXPECT_EQ(k[static_cast<std::size_t>(x + 12 * y)], x + y <= 10 ? 1 : 0) << x << "," << y;
      n += k[static_cast<std::size_t>(x + 12 * y)];
    }
  EXPECT_EQ(n, 66u);
  // A bow tie (0,0)-(8,8)-(8,0)-(0,8): the triangles left and right of the crossing at
  // (4, 4), i.e. |y - 4| <= |x - 4| ... within the square.
  o.mask_polygon = MaskPolygon::parse("0,0,8,8,8,0,0,8");
  k = kept_of(o, 9, 9);
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 9; ++x)
      EXPECT_EQ(k[static_cast<std::size_t>(x + 9 * y)], std::abs(y - 4) <= std::abs(x - 4) ? 1 : 0) << x << "," << y;
  // With a mask file and a circle: the intersection of all three.
  cv::Mat half(12, 12, CV_8U, cv::Scalar(0));
  half(cv::Rect(0, 0, 6, 12)).setTo(255);
  o.mask_polygon = MaskPolygon::parse("0,0,10,0,0,10");
  o.mask_circle = MaskCircle::parse("0,0,5");
  o.mask = std::make_shared<GreyImage>(from_mat(half));
  k = kept_of(o, 12, 12);
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 12; ++x)
      EXPECT_EQ(k[static_cast<std::size_t>(x + 12 * y)], x < 6 && x + y <= 10 && x * x + y * y <= 25 ? 1 : 0);
}

// Shapes are in frame pixels: with an ROI the kept pixels are the frame's, cut to it.
TEST(MaskShapes, FrameCoordinatesUnderTheRoiAndTheCommonCrop) {
  PreprocessOptions o;
  o.mask_circle = MaskCircle::parse("12,9,4");
  o.roi = Roi::parse("8,6,10,8");
  const auto k = kept_of(o, 30, 20);
  ASSERT_EQ(k.size(), 80u);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 10; ++x) {
      const int fx = x + 8, fy = y + 6;
      EXPECT_EQ(k[static_cast<std::size_t>(x + 10 * y)], (fx - 12) * (fx - 12) + (fy - 9) * (fy - 9) <= 16 ? 1 : 0);
    }
  // The common crop: the top-left crop_width x crop_height of the frame, then the ROI.
  PreprocessOptions c;
  c.threshold = Threshold::parse("none");
  c.rescale = Rescale::none;
  c.close_radius = 0;
  c.crop_width = 25;
  c.crop_height = 18;
  cv::Mat m = synthetic_frame(27, 19, 5, CV_8U);
  const auto out = preprocess(from_mat(m), c);
  EXPECT_EQ(out.width, 25);
  EXPECT_EQ(out.height, 18);
  EXPECT_EQ(max_abs_diff(as_mat(out), m(cv::Rect(0, 0, 25, 18))), 0);
  EXPECT_EQ(refusal([&] { preprocess(from_mat(m(cv::Rect(0, 0, 24, 19)).clone()), c); }),
            "the frame is 24x19, smaller than the common crop 25x18");
  // A mask drawn on a larger frame before the crop: its top-left part.
  cv::Mat big(19, 27, CV_8U, cv::Scalar(255));
  big.at<std::uint8_t>(0, 0) = 0;
  c.mask = std::make_shared<GreyImage>(from_mat(big));
  PreprocessInfo info;
  preprocess(from_mat(m), c, &info);
  ASSERT_EQ(info.kept.size(), 25u * 18u);
  EXPECT_EQ(info.kept[0], 0);
  EXPECT_EQ(info.kept[1], 1);
}

// One line each: bad numbers, a degenerate polygon, a shape outside the frame.
TEST(MaskShapes, RefusalsSayWhatIsWrong) {
  EXPECT_EQ(refusal([] { MaskCircle::parse("10,10"); }), "mask circle: '10,10' (expected X,Y,R in pixels, R > 0)");
  EXPECT_EQ(refusal([] { MaskCircle::parse("10,10,0"); }), "mask circle: '10,10,0' (expected X,Y,R in pixels, R > 0)");
  EXPECT_EQ(refusal([] { MaskCircle::parse("10,10,-3"); }), "mask circle: '10,10,-3' (expected X,Y,R in pixels, R > 0)");
  EXPECT_EQ(refusal([] { MaskCircle::parse("10,ten,3"); }), "mask circle: 'ten' in '10,ten,3' is not a finite number");
  EXPECT_EQ(refusal([] { MaskCircle::parse("10,nan,3"); }), "mask circle: 'nan' in '10,nan,3' is not a finite number");
  EXPECT_EQ(refusal([] { MaskCircle::parse("1e999,1,3"); }), "mask circle: '1e999' in '1e999,1,3' is not a finite number");
  EXPECT_EQ(refusal([] { MaskPolygon::parse("0,0,5,0,5"); }),
            "mask polygon: '0,0,5,0,5' has 5 numbers (expected pairs X1,Y1,X2,Y2,...)");
  EXPECT_EQ(refusal([] { MaskPolygon::parse("0,0,5,0"); }), "mask polygon: '0,0,5,0' has 2 vertices (at least 3)");
  EXPECT_EQ(refusal([] { MaskPolygon::parse("0,0,5,5,10,10"); }),
            "mask polygon: '0,0,5,5,10,10' is degenerate (no area: its vertices are on one line)");
  EXPECT_EQ(refusal([] { MaskPolygon::parse("0,0,4,0,4,0,0,0"); }),
            "mask polygon: '0,0,4,0,4,0,0,0' is degenerate (no area: its vertices are on one line)");
  EXPECT_EQ(refusal([] { MaskPolygon::parse("0,0,,4,4,0"); }), "mask polygon: '' in '0,0,,4,4,0' is not a finite number");
  PreprocessOptions o;
  o.mask_circle = MaskCircle::parse("40,5,3.5");
  EXPECT_EQ(refusal([&] { kept_of(o, 30, 20); }), "the mask circle 40,5,3.5 keeps no pixel of the 30x20 frame");
  o.mask_circle.reset();
  o.mask_polygon = MaskPolygon::parse("-10,-10,-1,-10,-1,-1");
  EXPECT_EQ(refusal([&] { kept_of(o, 30, 20); }), "the mask polygon -10,-10,-1,-10,-1,-1 keeps no pixel of the 30x20 frame");
  o.mask_polygon = MaskPolygon::parse("0,0,5,0,5,5,0,5");
  o.roi = Roi::parse("10,10,5,5");
  EXPECT_EQ(refusal([&] { kept_of(o, 30, 20); }), "the mask polygon 0,0,5,0,5,5,0,5 keeps no pixel of the ROI 10,10,5,5");
}

// Masked pixels are outside, not dark: the closing's erosion does not see them (as it
// does not see the frame's border), and the downscale averages the kept pixels only. The
// expected values come from the definitions, pixel by pixel: closing = erosion of the
// dilation, each the min/max over the kept pixels under the ellipse (getStructuringElement).
TEST(MaskShapes, ClosingAndDownscaleIgnoreMaskedPixels) {
  cv::Mat m = synthetic_frame(31, 23, 11, CV_8U);
  PreprocessOptions o;
  o.threshold = Threshold::parse("none");
  o.rescale = Rescale::none;
  o.close_radius = 2;
  o.mask_circle = MaskCircle::parse("15,11,9");
  PreprocessInfo info;
  const GreyImage out = preprocess(from_mat(m), o, &info);
  const cv::Mat se = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5));
  const int W = 31, H = 23;
  const auto in = [&](int x, int y) { return x >= 0 && y >= 0 && x < W && y < H && (x - 15) * (x - 15) + (y - 11) * (y - 11) <= 81; };
  std::vector<int> dil(W * H, 0), clo(W * H, 0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      int best = 0;  // max over kept neighbours (the pixel itself when kept)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx)
          if (se.at<std::uint8_t>(dy + 2, dx + 2) && in(x + dx, y + dy)) best = std::max<int>(best, m.at<std::uint8_t>(y + dy, x + dx));
      dil[x + W * y] = best;
    }
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      if (!in(x, y)) continue;
      int least = 255;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx)
          if (se.at<std::uint8_t>(dy + 2, dx + 2) && in(x + dx, y + dy)) least = std::min(least, dil[(x + dx) + W * (y + dy)]);
      clo[x + W * y] = least;
    }
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      EXPECT_EQ(out.u8[static_cast<std::size_t>(x + W * y)], clo[x + W * y]) << x << "," << y;
      EXPECT_EQ(info.kept[static_cast<std::size_t>(x + W * y)], in(x, y) ? 1 : 0);
    }
  // Downscale by 4 (partial blocks at the edges): the mean of each block's kept pixels,
  // rounded half up; a block without kept pixels is out.
  o.close_radius = 0;
  o.downscale = 4;
  const GreyImage ds = preprocess(from_mat(m), o, &info);
  ASSERT_EQ(ds.width, 8);
  ASSERT_EQ(ds.height, 6);
  for (int by = 0; by < 6; ++by)
    for (int bx = 0; bx < 8; ++bx) {
      long sum = 0, n = 0;
      for (int y = 4 * by; y < std::min(H, 4 * by + 4); ++y)
        for (int x = 4 * bx; x < std::min(W, 4 * bx + 4); ++x)
          if (in(x, y)) sum += m.at<std::uint8_t>(y, x), ++n;
      const auto at = static_cast<std::size_t>(bx + 8 * by);
      EXPECT_EQ(info.kept[at], n ? 1 : 0) << bx << "," << by;
      EXPECT_EQ(ds.u8[at], n ? (2 * sum + n) / (2 * n) : 0) << bx << "," << by;
    }
}

// mask_of: the kept map of a whole frame (after the common crop, no ROI), as diagram
// image and per-frame measures over the mask use it.
TEST(MaskShapes, MaskOfWholeFrameAfterTheCrop) {
  PreprocessOptions o;
  EXPECT_TRUE(mask_of(from_mat(cv::Mat(19, 27, CV_8U, cv::Scalar(3))), o).empty());
  o.mask_circle = MaskCircle::parse("20,10,6");
  o.roi = Roi::parse("1,1,4,4");  // ignored: the whole frame
  o.crop_width = 25;
  o.crop_height = 18;
  const auto k = mask_of(from_mat(cv::Mat(19, 27, CV_8U, cv::Scalar(3))), o);
  ASSERT_EQ(k.size(), 25u * 18u);
  for (int y = 0; y < 18; ++y)
    for (int x = 0; x < 25; ++x)
      EXPECT_EQ(k[static_cast<std::size_t>(x + 25 * y)], (x - 20) * (x - 20) + (y - 10) * (y - 10) <= 36 ? 1 : 0);
}
