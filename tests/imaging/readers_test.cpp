// Readers on files the tests write themselves with OpenCV: numbered folders (natural
// order), globs, 8/16-bit grey and colour (channels, luminance, mixes), multi-page TIFF,
// a short MJPEG video, frame times, and bad input.
#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/videoio.hpp>

#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/imaging/image_io.hpp"
#include "forcescape/io/error.hpp"
#include "test_support.hpp"

using namespace forcescape::imaging;
using forcescape::io::InputError;

namespace {

cv::Mat constant(int w, int h, int type, double v) { return cv::Mat(h, w, type, cv::Scalar::all(v)); }

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no InputError>";
}

}  // namespace

TEST(NaturalOrder, NumbersCompareAsNumbers) {
  EXPECT_TRUE(natural_less("f2.png", "f10.png"));
  EXPECT_FALSE(natural_less("f10.png", "f2.png"));
  EXPECT_TRUE(natural_less("Step09-0002.jpg", "Step09-0010.jpg"));
  EXPECT_TRUE(natural_less("a9", "b1"));
  EXPECT_TRUE(natural_less("img_1_7", "img_1_12"));
  EXPECT_TRUE(natural_less("f01", "f1") != natural_less("f1", "f01"));  // total order
  EXPECT_FALSE(natural_less("same", "same"));
}

TEST(FolderReader, OrdersByNumberAndSkipsNonImages) {
  auto dir = scratch_dir("folder");
  const int numbers[] = {10, 2, 1, 9, 100};
  for (int n : numbers)
    cv::imwrite((dir / (std::string("f") + std::to_string(n) + ".png")).string(), constant(8, 6, CV_8UC1, n));
  std::ofstream(dir / "notes.txt") << "not a frame\n";
  cv::imwrite((dir / ".hidden.png").string(), constant(8, 6, CV_8UC1, 7));
  auto files = list_frame_folder(dir.string());
  ASSERT_EQ(files.size(), 5u);
  auto src = open_frames(dir.string(), ChannelMix{});
  ASSERT_EQ(src->size(), 5);
  const int expect[] = {1, 2, 9, 10, 100};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(src->name(i), "f" + std::to_string(expect[i]) + ".png");
    auto img = src->read(i);
    ASSERT_TRUE(img);
    EXPECT_EQ(img->u8[0], expect[i]);
  }
  EXPECT_FALSE(src->read(5));
}

TEST(GlobReader, QuotedGlobInNumberOrder) {
  auto dir = scratch_dir("glob");
  for (int n : {3, 20, 1})
    cv::imwrite((dir / ("cam_" + std::to_string(n) + ".png")).string(), constant(4, 4, CV_8UC1, n));
  cv::imwrite((dir / "other_5.png").string(), constant(4, 4, CV_8UC1, 5));
  auto src = open_frames((dir / "cam_*.png").string(), ChannelMix{});
  ASSERT_EQ(src->size(), 3);
  EXPECT_EQ(src->read(0)->u8[0], 1);
  EXPECT_EQ(src->read(1)->u8[0], 3);
  EXPECT_EQ(src->read(2)->u8[0], 20);
  EXPECT_NE(error_of([&] { open_frames((dir / "nothing_*.png").string(), ChannelMix{}); })
                .find("no files match"),
            std::string::npos);
}

TEST(ImageIo, GreyRoundTrip8And16Bit) {
  auto dir = scratch_dir("io");
  cv::Mat g8 = synthetic_frame(37, 23, 1, CV_8U), g16 = synthetic_frame(37, 23, 2, CV_16U);
  for (const char* ext : {".png", ".tif"}) {
    cv::imwrite((dir / (std::string("g8") + ext)).string(), g8);
    cv::imwrite((dir / (std::string("g16") + ext)).string(), g16);
    auto a = read_grey_image((dir / (std::string("g8") + ext)).string());
    auto b = read_grey_image((dir / (std::string("g16") + ext)).string(), Channel::green);
    EXPECT_EQ(a.bits, 8);
    EXPECT_EQ(b.bits, 16);
    EXPECT_EQ(a.width, 37);
    EXPECT_EQ(a.height, 23);
    EXPECT_TRUE(a.u16.empty());
    EXPECT_TRUE(b.u8.empty());
    EXPECT_EQ(max_abs_diff(as_mat(a), g8), 0);
    EXPECT_EQ(max_abs_diff(as_mat(b), g16), 0);
  }
  // write_png and back
  auto a = read_grey_image((dir / "g16.png").string());
  write_png((dir / "w16.png").string(), a);
  EXPECT_EQ(max_abs_diff(cv::imread((dir / "w16.png").string(), cv::IMREAD_UNCHANGED), g16), 0);
  EXPECT_EQ(cv::imread((dir / "w16.png").string(), cv::IMREAD_UNCHANGED).depth(), CV_16U);
}

TEST(ImageIo, ColourChannelsLuminanceAndMixes) {
  auto dir = scratch_dir("colour");
  for (int depth : {CV_8U, CV_16U}) {
    cv::Mat bgr = synthetic_frame(41, 29, 3, depth, 3);
    // make the channels independent
    std::vector<cv::Mat> ch;
    cv::split(bgr, ch);
    cv::randu(ch[0], 0, depth == CV_8U ? 255 : 65535);
    cv::merge(ch, bgr);
    const std::string f = (dir / (depth == CV_8U ? "c8.png" : "c16.png")).string();
    cv::imwrite(f, bgr);
    cv::Mat lum, mix;
    cv::cvtColor(bgr, lum, cv::COLOR_BGR2GRAY);
    cv::transform(bgr, mix, cv::Matx13f(0.f, 1.f, -0.5f));
    EXPECT_EQ(max_abs_diff(as_mat(read_grey_image(f)), lum), 0);
    EXPECT_EQ(max_abs_diff(as_mat(read_grey_image(f, Channel::blue)), ch[0]), 0);
    EXPECT_EQ(max_abs_diff(as_mat(read_grey_image(f, Channel::green)), ch[1]), 0);
    EXPECT_EQ(max_abs_diff(as_mat(read_grey_image(f, Channel::red)), ch[2]), 0);
    EXPECT_EQ(max_abs_diff(as_mat(read_grey_image(f, ChannelMix::parse("green-red/2"))), mix), 0);
    EXPECT_EQ(max_abs_diff(as_mat(read_grey_image(f, ChannelMix::parse("g - 0.5*r"))), mix), 0);
  }
  // a 4-channel (BGRA) PNG
  cv::Mat bgra(10, 12, CV_8UC4, cv::Scalar(10, 200, 30, 128));
  cv::imwrite((dir / "a.png").string(), bgra);
  EXPECT_EQ(read_grey_image((dir / "a.png").string(), Channel::green).u8[0], 200);
}

TEST(ChannelMixParse, AcceptsMixesRejectsNonsense) {
  auto m = ChannelMix::parse("green-red/2");
  EXPECT_FALSE(m.luminance);
  EXPECT_DOUBLE_EQ(m.green, 1);
  EXPECT_DOUBLE_EQ(m.red, -0.5);
  EXPECT_DOUBLE_EQ(m.blue, 0);
  auto w = ChannelMix::parse("0.7*green + 0.3 * Blue");
  EXPECT_DOUBLE_EQ(w.green, 0.7);
  EXPECT_DOUBLE_EQ(w.blue, 0.3);
  EXPECT_TRUE(ChannelMix::parse("luminance").luminance);
  EXPECT_EQ(ChannelMix::parse("red").single(), Channel::red);
  for (const char* bad : {"", "purple", "green-", "green red", "green/0", "2*"})
    EXPECT_THROW(ChannelMix::parse(bad), std::invalid_argument) << bad;
}

TEST(TiffStack, EveryPageInOrder) {
  auto dir = scratch_dir("tiff");
  std::vector<cv::Mat> pages;
  for (int k = 0; k < 4; ++k) pages.push_back(synthetic_frame(30, 20, 10 + k, CV_16U));
  const std::string f = (dir / "stack.tif").string();
  ASSERT_TRUE(cv::imwritemulti(f, pages));
  auto src = open_frames(f, ChannelMix{});
  ASSERT_EQ(src->size(), 4);
  for (int k = 0; k < 4; ++k) {
    auto img = src->read(k);
    ASSERT_TRUE(img);
    EXPECT_EQ(img->bits, 16);
    EXPECT_EQ(max_abs_diff(as_mat(*img), pages[k]), 0) << "page " << k;
    EXPECT_EQ(src->name(k), "stack.tif");
  }
  EXPECT_FALSE(src->read(4));
}

// Issue 14.5: a page of a depth we do not read named the stack, not the page.
TEST(TiffStackReader, UnsupportedPageNamesItsFrame) {
  auto dir = scratch_dir("tiff_float");
  const std::string f = (dir / "stack.tif").string();
  ASSERT_TRUE(cv::imwritemulti(f, std::vector<cv::Mat>{constant(8, 6, CV_16UC1, 300), constant(8, 6, CV_32FC1, 0.5)}));
  auto src = open_frames(f, ChannelMix{});
  ASSERT_EQ(src->size(), 2);
  EXPECT_TRUE(src->read(0));
  EXPECT_EQ(error_of([&] { src->read(1); }), f + ": frame 1: unsupported pixel depth (only 8- and 16-bit unsigned)");
}

TEST(VideoReader, ShortMjpegVideoInOrderAndRewind) {
  auto dir = scratch_dir("video");
  const std::string f = (dir / "clip.avi").string();
  {
    cv::VideoWriter vw(f, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(64, 48), true);
    ASSERT_TRUE(vw.isOpened());
    for (int k = 0; k < 6; ++k) vw.write(constant(64, 48, CV_8UC3, 30 + 30 * k));
  }
  auto src = open_frames(f, ChannelMix::of(Channel::green));
  EXPECT_FALSE(src->random_access());
  for (int pass = 0; pass < 2; ++pass) {
    int k = 0;
    while (auto img = src->read(k)) {
      EXPECT_EQ(img->width, 64);
      EXPECT_EQ(img->height, 48);
      EXPECT_NEAR(img->u8[64 * 24 + 32], 30 + 30 * k, 4) << "frame " << k;  // MJPEG is lossy
      ++k;
    }
    EXPECT_EQ(k, 6);
    src->rewind();
  }
}

// Issue 14.3 (reopened): a video with 2,000 zeroed bytes mid-file gave 27-28 frames for
// 30, exit 0, no warning: FFmpeg decoded one damaged frame with an error line (folded
// into a warning) and skipped the chunks it could not parse, renumbering every later
// frame. Now the damaged frame is refused naming it, and a video that ends before the
// frame count its container declares is refused at the first missing frame. Reading
// on after an error (what --skip-bad does) goes on with the next frame, and ends.
namespace {

struct VideoRead {
  std::vector<GreyImage> frames;  // in order; a bad frame leaves no entry
  std::vector<std::pair<std::int64_t, std::string>> errors;
  std::int64_t end = -1;  // the first index that returned nullopt
};

// Every frame of the video, going on after an error as the series does with --skip-bad.
VideoRead read_all(FrameSource& src) {
  VideoRead r;
  for (std::int64_t i = 0; i < 1000; ++i) {
    try {
      auto img = src.read(i);
      if (!img) {
        r.end = i;
        break;
      }
      r.frames.push_back(std::move(*img));
    } catch (const InputError& e) {
      r.errors.emplace_back(i, e.what());
    }
  }
  return r;
}

bool same_pixels(const GreyImage& a, const GreyImage& b) {
  return a.width == b.width && a.height == b.height && a.u8 == b.u8;
}

}  // namespace

TEST(VideoDamage, ZeroedBytesMidFileNameTheDamagedFrameAndTheMissingOnes) {
  auto dir = scratch_dir("video_damage");
  const std::string good = (dir / "clip.avi").string(), bad = (dir / "bad.avi").string();
  write_video(good, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30);
  damaged_copy(good, bad, 0.5, 2000);
  auto g = open_video(good, ChannelMix::of(Channel::green));
  const VideoRead ref = read_all(*g);
  ASSERT_TRUE(ref.errors.empty()) << ref.errors[0].second;
  ASSERT_EQ(ref.frames.size(), 30u);

  auto b = open_video(bad, ChannelMix::of(Channel::green));
  const VideoRead r = read_all(*b);
  ASSERT_FALSE(r.errors.empty()) << "a damaged video read without an error (" << r.frames.size() << " frames)";
  const auto [k, first] = r.errors.front();
  EXPECT_EQ(first.rfind(bad + ": frame " + std::to_string(k) + ": ", 0), 0u) << first;
  EXPECT_LT(k, 30);
  // what came before the first error is the video's own frames 0..k-1
  ASSERT_GE(r.frames.size(), static_cast<std::size_t>(k));
  for (std::int64_t j = 0; j < k; ++j) EXPECT_TRUE(same_pixels(r.frames[j], ref.frames[j])) << "frame " << j;
  // the frames FFmpeg lost are said, at the first missing one, with the declared count
  const std::string& last = r.errors.back().second;
  EXPECT_NE(last.find("its container declares 30 frames, " + std::to_string(r.end - 1) + " could be read"),
            std::string::npos) << last;
  EXPECT_EQ(r.errors.back().first, r.end - 1);
  EXPECT_LT(static_cast<std::int64_t>(r.frames.size()) + static_cast<std::int64_t>(r.errors.size()), 31);
  EXPECT_EQ(first.find(" @ 0x"), std::string::npos) << "no pointer in the message: " << first;
  EXPECT_EQ(first.find('\n'), std::string::npos);
  // the end stays the end, and a rewind reads the same again
  EXPECT_FALSE(b->read(r.end + 1));
  b->rewind();
  const VideoRead again = read_all(*b);
  EXPECT_EQ(again.errors, r.errors);
  EXPECT_EQ(again.frames.size(), r.frames.size());
}

TEST(VideoDamage, CutShortIsMissingFramesAtTheFirstOne) {
  auto dir = scratch_dir("video_cut");
  const std::string good = (dir / "clip.avi").string(), cut = (dir / "cut.avi").string();
  write_video(good, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30);
  damaged_copy(good, cut, 0.6, -1);  // an interrupted copy: the index at the end is gone
  auto src = open_video(cut, ChannelMix::of(Channel::green));
  const VideoRead r = read_all(*src);
  ASSERT_FALSE(r.errors.empty()) << "a cut video read without an error (" << r.frames.size() << " frames)";
  const auto [k, msg] = r.errors.back();
  EXPECT_EQ(k, r.end - 1);
  EXPECT_LT(k, 30);
  EXPECT_EQ(msg.rfind(cut + ": frame " + std::to_string(k) + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find("declares 30 frames"), std::string::npos) << msg;
}

// The same for an MPEG-4 part 2 MP4. FFmpeg decodes it on several threads, so which of
// two neighbouring frames carries the decoder's line may vary (OPENCV_FFMPEG_CAPTURE_OPTIONS
// "threads;1" does not change that: it reaches the demuxer, not the decoder; measured,
// docs/imaging.md): "never silent" is asserted, and that the line says the damage may be
// in a neighbour.
TEST(VideoDamage, DamagedMp4IsNeverSilentlyShort) {
  auto dir = scratch_dir("video_mp4");
  const std::string good = (dir / "clip.mp4").string(), bad = (dir / "bad.mp4").string();
  write_video(good, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 30);
  damaged_copy(good, bad, 0.5, 2000);
  auto g = open_video(good, ChannelMix::of(Channel::green));
  const VideoRead ref = read_all(*g);
  ASSERT_TRUE(ref.errors.empty()) << ref.errors[0].second;
  ASSERT_EQ(ref.frames.size(), 30u);
  auto b = open_video(bad, ChannelMix::of(Channel::green));
  const VideoRead r = read_all(*b);
  if (r.errors.empty()) {  // then every frame must be there and right
    ASSERT_EQ(r.frames.size(), 30u);
    for (std::size_t j = 0; j < 30; ++j) EXPECT_TRUE(same_pixels(r.frames[j], ref.frames[j])) << "frame " << j;
  }
  for (const auto& [k, msg] : r.errors) {
    EXPECT_EQ(msg.rfind(bad + ": frame " + std::to_string(k) + ": ", 0), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
    if (msg.find("the decoder reported") != std::string::npos || msg.find("cannot decode the frame") != std::string::npos) {
      EXPECT_NE(msg.find(" (this frame or a neighbour: the decoder of 'mp4v' runs on several threads)"), std::string::npos)
          << msg;
    }
  }
  EXPECT_GE(r.end, 0);
}

TEST(FrameTimesTest, RateAndFile) {
  auto r = FrameTimes::from_rate(120);
  EXPECT_DOUBLE_EQ(r.at(240), 2.0);
  auto dir = scratch_dir("times");
  std::ofstream(dir / "t.csv") << "time_s,other\n0.0,1\n0.5,2\n\n# comment\n1.25,3\n";
  auto t = FrameTimes::from_file((dir / "t.csv").string());
  EXPECT_EQ(t.count(), 3);
  EXPECT_DOUBLE_EQ(t.at(2), 1.25);
  EXPECT_NE(error_of([&] { t.at(3); }).find("t.csv"), std::string::npos);
  std::ofstream(dir / "bad.txt") << "0\n1\nx\n";
  EXPECT_NE(error_of([&] { FrameTimes::from_file((dir / "bad.txt").string()); }).find(":3:"),
            std::string::npos);
}

TEST(BadInput, MissingCorruptAndEmpty) {
  auto dir = scratch_dir("bad");
  const std::string missing = (dir / "nope.png").string();
  EXPECT_NE(error_of([&] { read_grey_image(missing); }).find(missing), std::string::npos);
  EXPECT_NE(error_of([&] { read_grey_image(dir.string()); }).find("directory"), std::string::npos);
  std::ofstream(dir / "text.png") << "this is not a PNG\n";
  EXPECT_NE(error_of([&] { read_grey_image((dir / "text.png").string()); }).find("text.png"),
            std::string::npos);
  // truncated PNG
  std::vector<uchar> buf;
  cv::imencode(".png", synthetic_frame(64, 64, 3), buf);
  {
    std::ofstream o(dir / "trunc.png", std::ios::binary);
    o.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(buf.size() / 2));
  }
  EXPECT_NE(error_of([&] { read_grey_image((dir / "trunc.png").string()); }).find("trunc.png: truncated PNG"),
            std::string::npos);
  // truncated JPEG
  cv::imencode(".jpg", synthetic_frame(64, 64, 3), buf);
  {
    std::ofstream o(dir / "trunc.jpg", std::ios::binary);
    o.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(buf.size() * 2 / 3));
  }
  EXPECT_NE(error_of([&] { read_grey_image((dir / "trunc.jpg").string()); }).find("trunc.jpg: truncated JPEG"),
            std::string::npos);
  // a whole JPEG reads
  {
    std::ofstream o(dir / "ok.jpg", std::ios::binary);
    o.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
  }
  EXPECT_EQ(read_grey_image((dir / "ok.jpg").string()).width, 64);
  // float TIFF: unsupported depth
  cv::imwrite((dir / "f.tif").string(), cv::Mat(4, 4, CV_32F, cv::Scalar(0.5)));
  EXPECT_NE(error_of([&] { read_grey_image((dir / "f.tif").string()); }).find("depth"),
            std::string::npos);
  // folders
  auto empty = scratch_dir("empty");
  EXPECT_NE(error_of([&] { open_frames(empty.string(), ChannelMix{}); }).find("no image files"),
            std::string::npos);
  EXPECT_NE(error_of([&] { open_frames((dir / "no_such_dir").string(), ChannelMix{}); })
                .find("no such"),
            std::string::npos);
  // a frame that fails names the file and the frame index
  cv::imwrite((dir / "a1.png").string(), constant(4, 4, CV_8UC1, 1));
  std::ofstream(dir / "a2.png") << "garbage";
  auto src = open_frames((dir / "a*.png").string(), ChannelMix{});
  EXPECT_TRUE(src->read(0));
  const std::string e = error_of([&] { src->read(1); });
  EXPECT_NE(e.find("a2.png: frame 1:"), std::string::npos) << e;
  // a file that is neither image nor video
  std::ofstream(dir / "data.bin") << "xyz";
  EXPECT_THROW(open_frames((dir / "data.bin").string(), ChannelMix{}), InputError);
}

// The PNG fast path (libdeflate, when built with it) must give cv::imdecode's pixels for
// every encoding OpenCV writes: all filters (adaptive per row), all compression levels
// and strategies, 8/16-bit, grey/BGR/BGRA, odd sizes.
TEST(PngDecode, EqualsOpenCvOnManyEncodings) {
  const int strategies[] = {cv::IMWRITE_PNG_STRATEGY_DEFAULT, cv::IMWRITE_PNG_STRATEGY_FILTERED,
                            cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY, cv::IMWRITE_PNG_STRATEGY_RLE,
                            cv::IMWRITE_PNG_STRATEGY_FIXED};
  const cv::Size sizes[] = {{1, 1}, {3, 2}, {17, 13}, {64, 48}, {257, 129}};
  int checked = 0;
  unsigned seed = 1;
  for (cv::Size sz : sizes)
    for (int depth : {CV_8U, CV_16U})
      for (int ch : {1, 3, 4})
        for (int level : {0, 1, 6, 9})
          for (int strategy : strategies) {
            cv::Mat m = synthetic_frame(sz.width, sz.height, ++seed, depth, ch == 1 ? 1 : 3);
            if (ch == 4) cv::cvtColor(m, m, cv::COLOR_BGR2BGRA);
            if (seed % 2) {  // half of them noisy, so every filter type gets used
              cv::Mat noise(m.size(), m.type());
              cv::randu(noise, 0, depth == CV_8U ? 40 : 10000);
              m += noise;
            }
            std::vector<uchar> buf;
            ASSERT_TRUE(cv::imencode(".png", m, buf,
                                     {cv::IMWRITE_PNG_COMPRESSION, level, cv::IMWRITE_PNG_STRATEGY, strategy}));
            const cv::Mat ref = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
            const std::vector<std::uint8_t> bytes(buf.begin(), buf.end());
            std::vector<cv::Mat> planes;
            cv::split(ref, planes);
            if (ch == 1) {
              ASSERT_EQ(max_abs_diff(as_mat(decode_grey_image(bytes, "t.png")), ref), 0);
            } else {
              cv::Mat lum;
              cv::cvtColor(ref, lum, ch == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
              ASSERT_EQ(max_abs_diff(as_mat(decode_grey_image(bytes, "t.png")), lum), 0);
              ASSERT_EQ(max_abs_diff(as_mat(decode_grey_image(bytes, "t.png", Channel::blue)), planes[0]), 0);
              ASSERT_EQ(max_abs_diff(as_mat(decode_grey_image(bytes, "t.png", Channel::green)), planes[1]), 0);
              ASSERT_EQ(max_abs_diff(as_mat(decode_grey_image(bytes, "t.png", Channel::red)), planes[2]), 0)
                  << sz << " depth " << depth << " level " << level << " strategy " << strategy;
            }
            ++checked;
          }
  EXPECT_EQ(checked, 5 * 2 * 3 * 4 * 5);
}

TEST(PngDecode, DamagedImageDataIsAClearError) {
  std::vector<uchar> buf;
  cv::imencode(".png", synthetic_frame(80, 60, 9), buf);
  std::vector<std::uint8_t> bytes(buf.begin(), buf.end());
  // find the first IDAT and flip a byte inside its data
  for (std::size_t i = 8; i + 8 < bytes.size(); ++i)
    if (std::memcmp(&bytes[i], "IDAT", 4) == 0) {
      bytes[i + 20] ^= 0x5a;
      break;
    }
  const std::string e = error_of([&] { decode_grey_image(bytes, "damaged.png"); });
  EXPECT_NE(e.find("damaged.png: "), std::string::npos) << e;
  EXPECT_NE(e.find("corrupt"), std::string::npos) << e;
}

namespace {
void put32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v, bool big_endian) {
  for (int k = 0; k < 4; ++k) b[at + k] = static_cast<std::uint8_t>(v >> (big_endian ? 24 - 8 * k : 8 * k));
}
}  // namespace

// A header declaring a huge image must be refused before anything of that size is
// allocated (fuzz findings F1: BMP through OpenCV, F9: the PNG fast path), with one line.
TEST(BadInput, HugeDeclaredImagesAreRefusedWithoutAllocating) {
  // BMP, 24-bit, 262144 x 1024 declared, a few bytes of pixels (805 MB if allocated).
  std::vector<std::uint8_t> bmp(54 + 96, 0);
  bmp[0] = 'B', bmp[1] = 'M';
  put32(bmp, 2, static_cast<std::uint32_t>(bmp.size()), false);
  put32(bmp, 10, 54, false);
  put32(bmp, 14, 40, false);
  put32(bmp, 18, 262144, false);
  put32(bmp, 22, 1024, false);
  bmp[26] = 1, bmp[28] = 24;
  const std::string eb = error_of([&] { decode_grey_image(bmp, "huge.bmp"); });
  EXPECT_EQ(eb.rfind("huge.bmp: ", 0), 0u) << eb;
  EXPECT_NE(eb.find("image too large: declares 262144 x 1024 pixels"), std::string::npos) << eb;

  // PNG (fast path), a real 8x8 RGBA16 frame whose IHDR is rewritten: 65536 x 65536
  // (32 GiB) is over the cap; 4096 x 4096 is within it but far more than its data holds.
  std::vector<uchar> buf;
  cv::imencode(".png", cv::Mat(8, 8, CV_16UC4, cv::Scalar::all(1000)), buf);
  for (std::uint32_t side : {65536u, 4096u}) {
    std::vector<std::uint8_t> png(buf.begin(), buf.end());
    put32(png, 16, side, true);  // IHDR width, height (their CRC is not checked)
    put32(png, 20, side, true);
    const std::string e = error_of([&] { decode_grey_image(png, "huge.png"); });
    EXPECT_EQ(e.rfind("huge.png: ", 0), 0u) << e;
    EXPECT_NE(e.find(side == 65536u ? "image too large: declares 65536 x 65536 pixels"
                                    : "corrupt PNG (declares 4096 x 4096 pixels, more than its"),
              std::string::npos)
        << e;
  }
}

// Fuzz finding F11: OpenCV's TIFF decoder sizes its strip buffer from RowsPerStrip as
// written, even past the image's height (a 213-byte file asked for 772 MB). A real TIFF
// whose RowsPerStrip is rewritten to 20,000 rows for its 6: refused with one line by
// both readers, before OpenCV allocates; the file as written decodes as before.
namespace {
// The first directory's RowsPerStrip (tag 278) set to `rows`; false if it has none.
bool set_rows_per_strip(std::vector<std::uint8_t>& t, std::uint32_t rows) {
  const bool le = t[0] == 'I';
  auto u16 = [&](std::size_t at) { return le ? t[at] | t[at + 1] << 8 : t[at] << 8 | t[at + 1]; };
  std::uint32_t ifd = 0;
  for (int k = 0; k < 4; ++k) ifd |= std::uint32_t(t[4 + (le ? k : 3 - k)]) << (8 * k);
  const int n = u16(ifd);
  for (int e = 0; e < n; ++e) {
    const std::size_t at = ifd + 2 + 12 * static_cast<std::size_t>(e);
    if (u16(at) != 278) continue;
    if (u16(at + 2) == 3) {  // SHORT
      t[at + 8] = static_cast<std::uint8_t>(le ? rows : rows >> 8);
      t[at + 9] = static_cast<std::uint8_t>(le ? rows >> 8 : rows);
    } else {
      put32(t, at + 8, rows, !le);
    }
    return true;
  }
  return false;
}
}  // namespace

TEST(BadInput, TiffStripsTallerThanTheImageAreRefusedBeforeOpenCvAllocates) {
  const cv::Mat page = synthetic_frame(8199, 6, 3);
  std::vector<uchar> buf;
  ASSERT_TRUE(cv::imencode(".tif", page, buf));
  std::vector<std::uint8_t> good(buf.begin(), buf.end()), bad = good;
  ASSERT_TRUE(set_rows_per_strip(bad, 20000));
  EXPECT_EQ(max_abs_diff(as_mat(decode_grey_image(good, "good.tif")), page), 0);
  const std::string e = error_of([&] { decode_grey_image(bad, "tall.tif"); });
  EXPECT_EQ(e, "tall.tif: damaged TIFF: declares 8199 x 6 pixels in strips of 20000 rows (OpenCV would allocate "
               "8199 x 20000 x 4 bytes to decode them; the limit is 512 MiB)");
  auto dir = scratch_dir("tiff_tall");
  const std::string f = (dir / "tall.tif").string();
  {
    std::ofstream o(f, std::ios::binary);
    o.write(reinterpret_cast<const char*>(bad.data()), static_cast<std::streamsize>(bad.size()));
  }
  auto src = open_frames(f, ChannelMix{});
  const std::string es = error_of([&] { src->read(0); });
  EXPECT_NE(es.find(f + ": frame 0: damaged TIFF: declares 8199 x 6 pixels in strips of 20000 rows"), std::string::npos)
      << es;
}

// Fuzz finding F12: a damaged DICOM file made OpenCV's DICOM decoder (GDCM) fail an
// assertion, which aborted the whole process. A file with the DICOM signature ("DICM"
// after the 128-byte preamble) is refused with one line, in memory and as a stack.
TEST(BadInput, DicomFilesAreRefusedNotHandedToGdcm) {
  std::vector<std::uint8_t> d(140, 'v');
  std::memcpy(d.data() + 128, "DICMB", 5);
  const std::string e = error_of([&] { decode_grey_image(d, "scan.dcm"); });
  EXPECT_EQ(e.rfind("scan.dcm: a DICOM file: not read", 0), 0u) << e;
  auto dir = scratch_dir("dicom");
  const std::string f = (dir / "scan.tif").string();
  {
    std::ofstream o(f, std::ios::binary);
    o.write(reinterpret_cast<const char*>(d.data()), static_cast<std::streamsize>(d.size()));
  }
  const std::string es = error_of([&] { open_frames(f, ChannelMix{}); });
  EXPECT_EQ(es.rfind(f + ": a DICOM file: not read", 0), 0u) << es;
}

// Issue 14.1: an 8-bit frame in a 16-bit series (folder, glob, multi-page TIFF) was read
// as is, so a threshold and the diagrams meant different things frame to frame. Refused,
// naming the first frame whose depth differs and both depths, whatever the read order.
TEST(MixedBitDepths, RefusedNamingTheFrameAndBothDepths) {
  auto dir = scratch_dir("mixed");
  for (int k = 0; k < 4; ++k)
    cv::imwrite((dir / ("f" + std::to_string(k) + ".png")).string(),
                synthetic_frame(12, 10, 40 + k, k == 2 ? CV_8U : CV_16U));
  for (const std::string& spec : {dir.string(), (dir / "f*.png").string()}) {
    auto src = open_frames(spec, ChannelMix{});
    // frame 3 read first: the reference is still frame 0's depth
    EXPECT_EQ(src->read(3)->bits, 16);
    const std::string e = error_of([&] { src->read(2); });
    EXPECT_EQ(e, (dir / "f2.png").string() +
                     ": frame 2: 8-bit, but the series is 16-bit (frame 0, f0.png): mixed bit depths in "
                     "one series are refused; convert the frames to one depth first")
        << spec;
    EXPECT_EQ(src->read(0)->bits, 16);
    EXPECT_EQ(src->read(1)->bits, 16);
  }
  // a first frame that cannot be read: the reference is the first readable one
  std::ofstream(dir / "f0.png") << "not a png";
  auto src = open_frames(dir.string(), ChannelMix{});
  EXPECT_NE(error_of([&] { src->read(2); }).find("8-bit, but the series is 16-bit (frame 1, f1.png)"),
            std::string::npos);

  std::vector<cv::Mat> pages{synthetic_frame(12, 10, 1, CV_8U), synthetic_frame(12, 10, 2, CV_8U),
                             synthetic_frame(12, 10, 3, CV_16U)};
  const std::string f = (dir / "stack.tif").string();
  ASSERT_TRUE(cv::imwritemulti(f, pages));
  auto tif = open_frames(f, ChannelMix{});
  EXPECT_EQ(error_of([&] { tif->read(2); }),
            f + ": frame 2: 16-bit, but the series is 8-bit (frame 0): mixed bit depths in one series "
                "are refused; convert the frames to one depth first");
  EXPECT_EQ(tif->read(1)->bits, 8);
}

namespace {

std::uint32_t crc32_of(const std::string& s) {
  std::uint32_t c = 0xffffffffu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

std::string be32(std::uint32_t v) {
  return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}

std::string png_chunk(const std::string& type, const std::string& data) {
  return be32(static_cast<std::uint32_t>(data.size())) + type + data + be32(crc32_of(type + data));
}

// zlib stream of stored (uncompressed) deflate blocks: no zlib needed to write a PNG.
std::string zlib_stored(const std::string& raw) {
  std::string z = "\x78\x01";
  std::size_t pos = 0;
  do {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - pos);
    z += char(pos + n == raw.size() ? 1 : 0);
    z += char(n & 0xff);
    z += char(n >> 8);
    z += char(~n & 0xff);
    z += char((~n >> 8) & 0xff);
    z += raw.substr(pos, n);
    pos += n;
  } while (pos < raw.size());
  std::uint32_t a = 1, b = 0;
  for (unsigned char c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
  return z + be32((b << 16) | a);
}

// A palette PNG: `rows` are the filtered scanlines (filter byte first) of all passes.
std::string palette_png(std::uint32_t w, std::uint32_t h, int depth, bool interlaced,
                        const std::string& plte, const std::string& rows) {
  std::string ihdr = be32(w) + be32(h);
  ihdr += char(depth);
  ihdr += char(3);
  ihdr += char(0);
  ihdr += char(0);
  ihdr += char(interlaced ? 1 : 0);
  return std::string("\x89PNG\r\n\x1a\n", 8) + png_chunk("IHDR", ihdr) + png_chunk("PLTE", plte) +
         png_chunk("IDAT", zlib_stored(rows)) + png_chunk("IEND", "");
}

void write_file(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

}  // namespace

// Issue 14.2: libpng pads a palette with black, so an index past the PLTE entries
// decoded as a black pixel with exit 0. Refused naming the file and the first such pixel,
// for plain and interlaced palettes; a good palette PNG still decodes as OpenCV does.
TEST(PalettePng, IndexPastThePaletteIsAnError) {
  auto dir = scratch_dir("palette");
  const std::string plte = std::string("\xc8\x64\x32\x0a\x14\x1e", 6);  // 2 entries
  // rows: a filter byte (0), then one index a pixel
  write_file(dir / "good.png", palette_png(4, 2, 8, false, plte, std::string("\0\0\1\1\0" "\0\1\1\0\1", 10)));
  auto g = read_grey_image((dir / "good.png").string(), Channel::red);
  cv::Mat ref = cv::imread((dir / "good.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(ref.channels(), 3);
  cv::Mat red;
  cv::extractChannel(ref, red, 2);
  EXPECT_EQ(max_abs_diff(as_mat(g), red), 0);

  write_file(dir / "bad.png", palette_png(4, 2, 8, false, plte, std::string("\0\0\1\1\0" "\0\1\1\5\1", 10)));
  EXPECT_EQ(error_of([&] { read_grey_image((dir / "bad.png").string()); }),
            (dir / "bad.png").string() +
                ": corrupt PNG (palette index 5 at pixel (2,1) is past the palette's 2 entries)");
  // 4-bit, Adam7 interlaced, 3x3: passes 1 (0,0), 2 none (x0=4), 3 none (y0=4),
  // 4 (2,0), 5 (0,2),(2,2), 6 (1,0),(1,2), 7 row 1: (0,1),(1,1),(2,1). Index 3 at (1,1).
  const std::string rows = std::string("\0\x10", 2) + std::string("\0\x10", 2) +
                           std::string("\0\x11", 2) + std::string("\0\x10", 2) + std::string("\0\x10", 2) +
                           std::string("\0\x13\x10", 3);
  write_file(dir / "adam7.png", palette_png(3, 3, 4, true, plte, rows));
  EXPECT_EQ(error_of([&] { read_grey_image((dir / "adam7.png").string()); }),
            (dir / "adam7.png").string() +
                ": corrupt PNG (palette index 3 at pixel (1,1) is past the palette's 2 entries)");
  cv::Mat a7 = cv::imread((dir / "adam7.png").string(), cv::IMREAD_UNCHANGED);  // libpng's reading
  ASSERT_FALSE(a7.empty());
  EXPECT_EQ(a7.at<cv::Vec3b>(1, 1), cv::Vec3b(0, 0, 0));  // the silent black pixel
  EXPECT_EQ(a7.at<cv::Vec3b>(1, 0), cv::Vec3b(0x1e, 0x14, 0x0a));
}

// Issue 14.4: a dangling symlink among a folder's frames ended the listing with "cannot
// list the folder: No such file or directory"; in a glob it was dropped (the frames
// renumbered); as the input file it said "no such file". Now each names the link.
TEST(DanglingSymlink, FolderGlobAndFileNameTheLink) {
  auto dir = scratch_dir("dangling");
  for (int k : {0, 2}) cv::imwrite((dir / ("f" + std::to_string(k) + ".png")).string(), constant(4, 4, CV_8UC1, k));
  fs::create_symlink(dir / "gone.png", dir / "f1.png");
  const std::string link = (dir / "f1.png").string();
  const std::string said = link + ": is a dangling symbolic link (to '" + (dir / "gone.png").string() +
                           "', which does not exist)";
  EXPECT_EQ(error_of([&] { open_frames(dir.string(), ChannelMix{}); }), said + "; the folder's frames would be renumbered");
  EXPECT_EQ(error_of([&] { open_frames((dir / "f*.png").string(), ChannelMix{}); }), said + "; the frames would be renumbered");
  EXPECT_EQ(error_of([&] { read_grey_image(link); }), said);
  EXPECT_EQ(error_of([&] { open_frames(link, ChannelMix{}); }), said);
  fs::create_symlink(dir / "nowhere", dir / "folder");
  EXPECT_EQ(error_of([&] { open_frames((dir / "folder").string(), ChannelMix{}); }),
            (dir / "folder").string() + ": is a dangling symbolic link (to '" + (dir / "nowhere").string() +
                "', which does not exist)");
  // a dangling link that is no image is not a frame: skipped, as other files are
  fs::remove(dir / "f1.png");
  fs::create_symlink(dir / "gone.txt", dir / "notes.txt");
  EXPECT_EQ(open_frames(dir.string(), ChannelMix{})->size(), 2);
}
