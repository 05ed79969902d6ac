// imaging::header_bit_depth and check_one_bit_depth (issue 14.1: `forcescape run` checks
// one bit depth per series before any frame is computed, from the frames' headers).
// The header's answer is compared with the depth the frame decodes to, on files OpenCV
// writes in every format and depth it can; the refusal's exact line; frames outside the
// selection and unreadable headers.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/io/error.hpp"
#include "test_support.hpp"

using namespace forcescape::imaging;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const forcescape::io::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

// The header says what the decoder gives, format by format (8- and 16-bit, grey and
// colour, 1-bit PNG, PGM/PPM with both maxvals, big- and little-endian TIFF).
TEST(HeaderBitDepth, EqualsTheDecodedDepth) {
  auto dir = scratch_dir("formats");
  struct Case {
    std::string name;
    int depth, channels;
    std::vector<int> params;
  };
  const std::vector<Case> cases = {
      {"g8.png", CV_8U, 1, {}},         {"g16.png", CV_16U, 1, {}},       {"c8.png", CV_8U, 3, {}},
      {"c16.png", CV_16U, 3, {}},       {"bilevel.png", CV_8U, 1, {cv::IMWRITE_PNG_BILEVEL, 1}},
      {"g8.tif", CV_8U, 1, {}},         {"g16.tif", CV_16U, 1, {}},       {"c16.tif", CV_16U, 3, {}},
      {"c8.tif", CV_8U, 3, {}},         {"g8.pgm", CV_8U, 1, {}},         {"g16.pgm", CV_16U, 1, {}},
      {"c16.ppm", CV_16U, 3, {}},       {"ascii.pgm", CV_8U, 1, {cv::IMWRITE_PXM_BINARY, 0}},
      {"ascii16.pgm", CV_16U, 1, {cv::IMWRITE_PXM_BINARY, 0}},
      {"g8.jpg", CV_8U, 1, {}},         {"c8.jpg", CV_8U, 3, {}},         {"g8.bmp", CV_8U, 1, {}},
      {"c8.bmp", CV_8U, 3, {}},         {"c8.webp", CV_8U, 3, {}},        {"c8.ras", CV_8U, 3, {}},
  };
  int checked = 0;
  for (const auto& c : cases) {
    const std::string f = (dir / c.name).string();
    ASSERT_TRUE(cv::imwrite(f, synthetic_frame(20, 14, 7, c.depth, c.channels), c.params)) << c.name;
    const int decoded = read_grey_image(f).bits;
    EXPECT_EQ(header_bit_depth(f), decoded) << c.name;
    EXPECT_EQ(decoded, c.depth == CV_16U ? 16 : 8) << c.name;
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(cases.size()));
  // A big-endian TIFF ("MM"), written by hand: 2x1 16-bit grey, BitsPerSample inline.
  {
    const unsigned char tif[] = {'M', 'M', 0, 42, 0, 0, 0, 8,  // header, IFD at 8
                                 0, 8,                         // 8 entries
                                 1, 0, 0, 3, 0, 0, 0, 1, 0, 2, 0, 0,      // width 2
                                 1, 1, 0, 3, 0, 0, 0, 1, 0, 1, 0, 0,      // height 1
                                 1, 2, 0, 3, 0, 0, 0, 1, 0, 16, 0, 0,     // BitsPerSample 16
                                 1, 3, 0, 3, 0, 0, 0, 1, 0, 1, 0, 0,      // no compression
                                 1, 6, 0, 3, 0, 0, 0, 1, 0, 1, 0, 0,      // black is zero
                                 1, 17, 0, 4, 0, 0, 0, 1, 0, 0, 0, 110,   // strip at 110
                                 1, 22, 0, 3, 0, 0, 0, 1, 0, 1, 0, 0,     // rows per strip 1
                                 1, 23, 0, 4, 0, 0, 0, 1, 0, 0, 0, 4,     // strip bytes 4
                                 0, 0, 0, 0,                              // no next IFD
                                 0x12, 0x34, 0xab, 0xcd};
    const std::string f = (dir / "be16.tif").string();
    std::ofstream(f, std::ios::binary).write(reinterpret_cast<const char*>(tif), sizeof tif);
    EXPECT_EQ(header_bit_depth(f), 16);
    EXPECT_EQ(read_grey_image(f).bits, 16);
  }
  // Headers that do not tell: 0 (the caller decodes or lets the frame's read refuse it).
  std::ofstream(dir / "short.png") << "\x89PNG\r\n";
  std::ofstream(dir / "text.png") << "not an image at all";
  std::ofstream(dir / "bad.pgm") << "P5\n# only a comment";
  EXPECT_EQ(header_bit_depth((dir / "short.png").string()), 0);
  EXPECT_EQ(header_bit_depth((dir / "text.png").string()), 0);
  EXPECT_EQ(header_bit_depth((dir / "bad.pgm").string()), 0);
  EXPECT_EQ(header_bit_depth((dir / "missing.png").string()), 0);
}

// The run's check (issue 14.1): the first selected frame whose depth differs is refused
// in one line naming its file, its frame number and both depths, the reference being the
// first selected frame that has a depth; frames outside the selection are not looked at.
TEST(CheckOneBitDepth, RefusesTheFirstSelectedFrameOfAnotherDepth) {
  auto dir = scratch_dir("mixed");
  std::vector<std::string> files;
  for (int k = 0; k < 6; ++k) {
    std::string name = "f";  // (not "f" + to_string(k): GCC 12's -Wrestrict false positive)
    name += std::to_string(k);
    name += ".png";
    files.push_back((dir / name).string());
    cv::imwrite(files.back(), synthetic_frame(12, 10, 40 + k, k == 3 || k == 5 ? CV_8U : CV_16U));
  }
  EXPECT_EQ(error_of([&] { check_one_bit_depth(files, {0, 1, 2, 3, 4, 5}); }),
            files[3] + ": frame 3: 8-bit, but the series is 16-bit (frame 0, f0.png): mixed bit depths in one series "
                       "are refused; convert the frames to one depth first");
  EXPECT_EQ(error_of([&] { check_one_bit_depth(files, {0, 2, 4}); }), "(no error)");
  EXPECT_EQ(error_of([&] { check_one_bit_depth(files, {3, 4}); }),
            files[4] + ": frame 4: 16-bit, but the series is 8-bit (frame 3, f3.png): mixed bit depths in one series "
                       "are refused; convert the frames to one depth first");
  EXPECT_EQ(error_of([&] { check_one_bit_depth(files, {3, 5}); }), "(no error)");
  // An unreadable first frame is no reference (its own read refuses it later).
  std::ofstream(files[0]) << "not a png";
  EXPECT_EQ(error_of([&] { check_one_bit_depth(files, {0, 1, 2}); }), "(no error)");
  EXPECT_NE(error_of([&] { check_one_bit_depth(files, {0, 1, 3}); })
                .find(": frame 3: 8-bit, but the series is 16-bit (frame 1, f1.png)"),
            std::string::npos);
  // A header the probe does not read (JPEG 2000) is decoded.
  const std::string jp2 = (dir / "f6.jp2").string();
  ASSERT_TRUE(cv::imwrite(jp2, synthetic_frame(64, 64, 9, CV_8U)));
  files.push_back(jp2);
  EXPECT_EQ(header_bit_depth(jp2), 0);
  EXPECT_EQ(error_of([&] { check_one_bit_depth(files, {1, 6}); }),
            jp2 + ": frame 6: 8-bit, but the series is 16-bit (frame 1, f1.png): mixed bit depths in one series "
                  "are refused; convert the frames to one depth first");
}
