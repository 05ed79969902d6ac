// imaging::image_measures (mean brightness and mean G^2 per frame and per slab, issue
// 16.1) against OpenCV-Python and numpy (oracle_measures.py, through /usr/bin/python3):
// random 8- and 16-bit frames, a ROI, a circle mask, a common crop, slabs that do not
// divide the region, more slabs than pixels, a fully masked frame (NaN). Brightness must
// be equal to the bit (integer sums), G^2 within the summation order (cv2's float32
// field) and within float32 rounding of the squares (numpy's float64 stencil).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "forcescape/imaging/image_measures.hpp"
#include "test_support.hpp"

using namespace forcescape::imaging;

namespace {

#ifndef FORCESCAPE_MEASURES_ORACLE
#error "FORCESCAPE_MEASURES_ORACLE (tests/imaging/oracle_measures.py) must be defined"
#endif

struct Row {
  std::int64_t n = 0;
  double brightness = 0, g2_cv = 0, g2_np = 0;
};

// One frame and region, ours and the oracle's.
struct Case {
  std::string file;
  PreprocessOptions pre;
  int slabs = 0;
  char axis = 'y';
  std::string args;  // the same region for the oracle
  double g2_rel = 1e-11;  // G^2 against numpy's float64 stencil
};

// Every case in one oracle run (cv2 takes a second to import): case -> name -> row.
std::vector<std::map<std::string, Row>> oracle(const std::vector<Case>& cases) {
  std::string cmd = std::string(FORCESCAPE_PYTHON) + " '" + FORCESCAPE_MEASURES_ORACLE + "'";
  for (const Case& c : cases) {
    std::string a = "'" + c.file + "' " + c.args;
    if (c.slabs > 0) a += " --slabs " + std::to_string(c.slabs) + " --axis " + c.axis;
    cmd += " --case \"" + a + "\"";
  }
  std::string out;
  const int rc = run_shell(cmd, &out);
  EXPECT_EQ(rc, 0) << cmd << "\n" << out;
  std::vector<std::map<std::string, Row>> rows(cases.size());
  std::istringstream in(out);
  std::size_t i = 0;
  std::string name, b, c, d;
  Row r;
  while (in >> i >> name >> r.n >> b >> c >> d && i < rows.size()) {
    r.brightness = std::stod(b), r.g2_cv = std::stod(c), r.g2_np = std::stod(d);
    rows[i][name] = r;
  }
  return rows;
}

cv::Mat random_frame(int w, int h, int depth, unsigned seed) {
  cv::Mat m(h, w, depth);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, depth == CV_8U ? 256 : 65536);
  return m;
}

void expect_close(double ours, double ref, double rel, const std::string& name, const char* what) {
  EXPECT_LE(std::abs(ours - ref), rel * std::abs(ref)) << name << ": " << what << ": " << ours << " vs " << ref;
}

bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

// Our measures of each case against the oracle's.
void check(const std::vector<Case>& cases) {
  const auto refs = oracle(cases);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const auto& ref = refs[i];
    std::ostringstream trace;
    trace << "case " << i << ": " << c.args << " slabs " << c.slabs << " " << c.axis;
    SCOPED_TRACE(trace.str());
    const GreyImage img = read_grey_image(c.file);
    const ImageMeasures m = image_measures(img, c.pre, c.slabs, c.axis);
    ASSERT_EQ(ref.size(), static_cast<std::size_t>(c.slabs + 1)) << "oracle output";
    const auto compare = [&](const std::string& name, std::int64_t n, double b, double g) {
      const Row& r = ref.at(name);
      EXPECT_EQ(n, r.n) << name << ": kept pixels";
      if (std::isnan(r.brightness)) {
        EXPECT_TRUE(std::isnan(b) && std::isnan(g)) << name << ": no pixel kept, expected NaN";
        return;
      }
      EXPECT_EQ(b, r.brightness) << name << ": mean brightness (integer sums: equal to the bit)";
      expect_close(g, r.g2_cv, 1e-11, name, "mean G^2 against cv2.Sobel's float32 field");
      expect_close(g, r.g2_np, c.g2_rel, name, "mean G^2 against numpy's float64 stencil");
    };
    compare("all", m.pixels, m.mean_brightness, m.mean_g2);
    ASSERT_EQ(m.slab_brightness.size(), static_cast<std::size_t>(c.slabs));
    std::int64_t total = 0;
    for (int k = 0; k < c.slabs; ++k) {
      const auto s = static_cast<std::size_t>(k);
      std::string name = "s";
      name += std::to_string(k);
      compare(name, m.slab_pixels[s], m.slab_brightness[s], m.slab_g2[s]);
      total += m.slab_pixels[s];
    }
    if (c.slabs > 0) {
      EXPECT_EQ(total, m.pixels) << "the slabs partition the region's kept pixels";
    }
    // Slabs do not change the whole region's numbers (its sums are the same, in the same order).
    const ImageMeasures plain = image_measures(img, c.pre);
    EXPECT_TRUE(plain.pixels == m.pixels && same(plain.mean_brightness, m.mean_brightness) &&
                same(plain.mean_g2, m.mean_g2))
        << "with and without slabs";
  }
}

void require_oracle() {
  static const bool have = python_has("cv2, numpy");  // one import check per run
  if (!have) FORCESCAPE_MISSING_ORACLE() << FORCESCAPE_PYTHON << " lacks cv2/numpy (python3-opencv, python3-numpy)";
}

PreprocessOptions with_roi(const char* roi) {
  PreprocessOptions p;
  p.roi = Roi::parse(roi);
  return p;
}

}  // namespace

TEST(ImageMeasures, EightBitRoiAndSlabsAgainstOpenCvPython) {
  require_oracle();
  if (IsSkipped() || HasFatalFailure()) return;
  const auto dir = scratch_dir("m");
  const std::string f = (dir / "f.png").string(), g = (dir / "g.png").string();
  cv::imwrite(f, random_frame(37, 29, CV_8U, 1));
  cv::imwrite(g, random_frame(30, 20, CV_8U, 3));
  PreprocessOptions left;
  left.mask_circle = MaskCircle::parse("4,10,3");  // the left columns only: the right slabs are empty
  check({
      {f, with_roi("3,4,23,17"), 5, 'x', "--roi 3,4,23,17"},  // 23 columns in 5 slabs: 5,4,5,4,5
      {f, with_roi("3,4,23,17"), 4, 'y', "--roi 3,4,23,17"},
      {f, PreprocessOptions{}, 0, 'y', ""},
      {g, left, 6, 'x', "--circle 4,10,3"},
      {g, with_roi("10,5,4,9"), 6, 'x', "--roi 10,5,4,9"},  // 4 columns, 6 slabs: two without a pixel
  });
  const auto m = image_measures(read_grey_image(g), with_roi("10,5,4,9"), 6, 'x');
  int empty = 0;
  for (double v : m.slab_brightness) empty += std::isnan(v);
  EXPECT_EQ(empty, 2);
}

TEST(ImageMeasures, SixteenBitCircleCropAndSlabsAgainstOpenCvPython) {
  require_oracle();
  if (IsSkipped() || HasFatalFailure()) return;
  const auto dir = scratch_dir("m");
  const std::string f = (dir / "f.png").string(), g = (dir / "g.png").string();
  cv::imwrite(f, random_frame(41, 33, CV_16U, 2));
  cv::imwrite(g, random_frame(40, 30, CV_16U, 4));
  PreprocessOptions circle;
  circle.mask_circle = MaskCircle::parse("20,15,11.5");
  PreprocessOptions roi_circle = circle;
  roi_circle.roi = Roi::parse("5,2,30,26");
  PreprocessOptions crop;
  crop.crop_width = 35, crop.crop_height = 27;  // G^2 still sees the cut pixels as neighbours
  PreprocessOptions crop_circle = crop;
  crop_circle.mask_circle = MaskCircle::parse("30,20,9");
  // 16-bit gradients squared in float32: within 1e-6 of the float64 stencil.
  check({
      {f, circle, 4, 'y', "--circle 20,15,11.5", 1e-6},
      {f, roi_circle, 7, 'x', "--roi 5,2,30,26 --circle 20,15,11.5", 1e-6},
      {g, crop, 3, 'y', "--crop 35,27", 1e-6},
      {g, crop_circle, 5, 'x', "--crop 35,27 --circle 30,20,9", 1e-6},
  });
}

TEST(ImageMeasures, FullyMaskedFrameIsNaN) {
  require_oracle();
  if (IsSkipped() || HasFatalFailure()) return;
  const auto dir = scratch_dir("m");
  const std::string f = (dir / "f.png").string(), g = (dir / "g.png").string();
  const std::string none = (dir / "none.png").string(), half = (dir / "half.png").string();
  cv::imwrite(f, random_frame(25, 19, CV_16U, 5));
  cv::imwrite(g, random_frame(25, 19, CV_8U, 6));
  cv::imwrite(none, cv::Mat(19, 25, CV_8U, cv::Scalar(0)));
  cv::Mat top(19, 25, CV_8U, cv::Scalar(0));
  top(cv::Rect(0, 0, 25, 9)).setTo(255);
  cv::imwrite(half, top);
  PreprocessOptions masked, half_masked;
  masked.mask = read_mask(none);
  half_masked.mask = read_mask(half);
  check({
      {f, masked, 3, 'x', "--mask '" + none + "'", 1e-6},
      {g, half_masked, 4, 'y', "--mask '" + half + "'"},  // the bottom slabs are masked out
  });
  const auto m = image_measures(read_grey_image(f), masked, 3, 'x');
  EXPECT_EQ(m.pixels, 0);
  EXPECT_TRUE(std::isnan(m.mean_brightness) && std::isnan(m.mean_g2));
}

TEST(ImageMeasures, BadOptionsAreOneLine) {
  GreyImage g;
  g.width = 10, g.height = 8, g.bits = 8;
  g.u8.assign(80, 7);
  PreprocessOptions pre;
  const auto message = [&](int slabs, char axis) {
    try {
      image_measures(g, pre, slabs, axis);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(2, 'z'), "image measures: the slab axis must be x or y");
  EXPECT_EQ(message(-1, 'x'), "image measures: slabs must be in 0..1000000");
  pre.roi = Roi::parse("5,0,6,8");
  EXPECT_EQ(message(0, 'y'), "the ROI lies off the frame");
  pre.roi = Roi{};
  pre.crop_width = 12, pre.crop_height = 8;
  EXPECT_EQ(message(0, 'y'), "the frame is 10x8, smaller than the common crop 12x8");
  // A constant frame: brightness 7, G^2 0 everywhere, every slab alike.
  pre.crop_width = pre.crop_height = 0;
  const auto m = image_measures(g, pre, 3, 'y');
  EXPECT_EQ(m.mean_brightness, 7);
  EXPECT_EQ(m.mean_g2, 0);
  EXPECT_EQ(m.slab_pixels, (std::vector<std::int64_t>{30, 20, 30}));  // 8 rows: 3,2,3
}
