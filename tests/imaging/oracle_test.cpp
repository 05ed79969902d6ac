// The preprocessing and the whole series against OpenCV-Python (+ numpy, GUDHI) on the
// real PeGS2 Step09 frames (../shared/data/photoelastic; RGB, fringes in green).
// Exact rounding path: identical pixels. cv2.normalize path: within one grey level
// (its float rounding differs from exact round-half-up; docs/imaging.md).
// Skipped visibly when the data or the python modules are missing.
#include <gtest/gtest.h>

#include <cctype>
#include <sstream>

#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/imaging/image_series.hpp"
#include "forcescape/imaging/preprocess.hpp"
#include "test_support.hpp"

using namespace forcescape::imaging;

namespace {

void require_oracle() {
  if (!have_step09()) FORCESCAPE_MISSING_DATA() << "real frames not found under " << step09_dir();
  if (!python_has("cv2, numpy"))
    FORCESCAPE_MISSING_ORACLE() << FORCESCAPE_PYTHON << " lacks cv2/numpy (python3-opencv, python3-numpy)";
}

std::vector<std::string> step09_files() {
  std::vector<std::string> f;
  for (int k = 1; k <= 4; ++k) f.push_back(step09_dir() + "/Step09-000" + std::to_string(k) + ".jpg");
  return f;
}

// Runs the oracle on all four frames; returns its stdout.
std::string oracle(const fs::path& out, const std::string& channel, const std::string& threshold,
                   int radius, bool gudhi) {
  std::string cmd = std::string(FORCESCAPE_PYTHON) + " '" + FORCESCAPE_IMAGING_ORACLE +
                    "' --channel " + channel + " --threshold " + threshold + " --radius " +
                    std::to_string(radius) + " --outdir '" + out.string() + "'" +
                    (gudhi ? " --gudhi" : "");
  for (auto& f : step09_files()) cmd += " '" + f + "'";
  // The oracle's own exit status: its stdout goes to the log by a redirection, not
  // through a pipe (`cmd | tee log` gave tee's status, 0 even when the oracle failed).
  std::string text;
  const fs::path log = out / "oracle_stdout.txt";
  const int rc = run_shell("{ " + cmd + " > '" + log.string() + "'; }", &text);
  EXPECT_EQ(rc, 0) << "oracle failed (exit " << rc << "): " << cmd << "\n" << text;
  return read_text(log);
}

struct Case {
  const char* channel;
  const char* threshold;
  int radius;
};
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.channel << " threshold " << c.threshold << " R " << c.radius;
}

}  // namespace

class OracleOnStep09 : public ::testing::TestWithParam<Case> {};

TEST_P(OracleOnStep09, PreprocessEqualsOpenCvPython) {
  require_oracle();
  if (IsSkipped() || HasFatalFailure()) return;  // a skip or failure in a helper only leaves the helper
  const Case c = GetParam();
  auto out = scratch_dir("oracle");
  oracle(out, c.channel, c.threshold, c.radius, false);
  PreprocessOptions o;
  o.threshold = Threshold::parse(c.threshold);
  o.close_radius = c.radius;
  const auto mix = ChannelMix::parse(c.channel);
  const auto files = step09_files();
  for (std::size_t k = 0; k < files.size(); ++k) {
    cv::Mat ours = as_mat(preprocess(read_grey_image(files[k], mix), o));
    cv::Mat exact = cv::imread((out / (std::to_string(k) + "_exact.png")).string(), cv::IMREAD_UNCHANGED);
    cv::Mat cvnorm = cv::imread((out / (std::to_string(k) + "_cvnorm.png")).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(exact.empty());
    EXPECT_EQ(ours.size(), exact.size());
    EXPECT_EQ(max_abs_diff(ours, exact), 0) << files[k];
    EXPECT_LE(max_abs_diff(ours, cvnorm), 1) << files[k];
    cv::Mat ne;
    cv::compare(ours, cvnorm, ne, cv::CMP_NE);
    const int differ = cv::countNonZero(ne);
    std::printf("  %s %s t=%s R=%d: %d of %d pixels differ by 1 from cv2.normalize\n",
                fs::path(files[k]).filename().c_str(), c.channel, c.threshold, c.radius, differ,
                ours.rows * ours.cols);
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, OracleOnStep09,
                         ::testing::Values(Case{"green", "90", 2}, Case{"green", "p90", 2},
                                           Case{"luminance", "90", 2}, Case{"red", "p75", 3},
                                           Case{"green", "none", 0}, Case{"green-red/2", "p95", 1}),
                         [](const ::testing::TestParamInfo<Case>& p) {
                           std::string n = std::string(p.param.channel) + "_t" +
                                           p.param.threshold + "_R" +
                                           std::to_string(p.param.radius);
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(OracleOnStep09Series, TpAndCountsEqualGudhiOnOpenCvPythonFrames) {
  require_oracle();
  if (IsSkipped() || HasFatalFailure()) return;  // a skip or failure in a helper only leaves the helper
  if (!python_has("gudhi")) FORCESCAPE_MISSING_ORACLE() << FORCESCAPE_PYTHON << " lacks gudhi (python3-gudhi)";
  auto out = scratch_dir("series");
  std::istringstream lines(oracle(out, "green", "p90", 2, true));
  ImageSeriesOptions o;
  o.pre.threshold = Threshold::parse("p90");
  o.threads = 2;
  o.progress = false;
  auto src = open_frames(step09_dir(), ChannelMix::of(Channel::green));
  ASSERT_EQ(src->size(), 4);
  std::vector<FrameRow> rows;
  run_image_series(*src, o, [&](const FrameRow& r) { rows.push_back(r); });
  ASSERT_EQ(rows.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    int idx = -1;
    double tp0 = 0, tp1 = 0;
    long n0 = 0, n1 = 0;
    ASSERT_TRUE(lines >> idx >> tp0 >> tp1 >> n0 >> n1);
    EXPECT_EQ(idx, k);
    EXPECT_EQ(rows[k].file, "Step09-000" + std::to_string(k + 1) + ".jpg");
    EXPECT_EQ(rows[k].tp[0], tp0) << k;
    EXPECT_EQ(rows[k].tp[1], tp1) << k;
    EXPECT_EQ(rows[k].n[0], n0) << k;
    EXPECT_EQ(rows[k].n[1], n1) << k;
    std::printf("  Step09-000%d green p90 R=2: tp0 %.17g tp1 %.17g n0 %ld n1 %ld\n", k + 1, tp0,
                tp1, n0, n1);
  }
}
