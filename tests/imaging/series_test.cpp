// The streamed series on synthetic frames: rows equal a frame-by-frame computation, the
// same bytes at 1, 2 and 3 threads (folder, TIFF stack, video), W2 to the previous good
// frame, global rescale, previews, frame times, and bad frames (error naming the frame
// with the rows before it delivered, or skipped with --skip-bad).
#include <gtest/gtest.h>

#include <opencv2/videoio.hpp>
#include <algorithm>
#include <chrono>
#include <sstream>
#include <thread>

#include "forcescape/common/cancel.hpp"
#include "forcescape/imaging/apparatus.hpp"
#include "forcescape/imaging/image_series.hpp"
#include "forcescape/io/budget.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/topology/measures.hpp"
#include "forcescape/topology/wasserstein.hpp"
#include "test_support.hpp"

using namespace forcescape;
using namespace forcescape::imaging;

namespace {

fs::path make_folder(const std::string& name, int n, int w = 96, int h = 80, int channels = 1) {
  auto dir = scratch_dir(name);
  for (int k = 0; k < n; ++k)
    cv::imwrite((dir / ("frame" + std::to_string(k) + ".png")).string(),
                synthetic_frame(w, h, 100 + static_cast<unsigned>(k), CV_8U, channels));
  return dir;
}

ImageSeriesOptions base_options() {
  ImageSeriesOptions o;
  o.pre.threshold = Threshold::parse("p70");
  o.w2 = true;
  o.progress = false;
  return o;
}

struct SeriesRun {
  std::vector<FrameRow> rows;
  std::string csv;
  SeriesSummary sum;
};

SeriesRun run_series(FrameSource& src, ImageSeriesOptions o, int threads) {
  o.threads = threads;
  SeriesRun r;
  std::ostringstream csv;
  write_series_header(csv, o.w2, o.times.has_value());
  r.sum = run_image_series(src, o, [&](const FrameRow& row) {
    r.rows.push_back(row);
    write_series_row(csv, row, o.w2, o.times.has_value());
  });
  r.csv = csv.str();
  return r;
}

topology::Diagram direct_diagram(const GreyImage& raw, const ImageSeriesOptions& o) {
  GreyImage p = preprocess(raw, o.pre);
  return topology::cubical_persistence(
      topology::GridView<std::uint8_t>{p.u8.data(), p.width, p.height, 1}, o.cubical);
}

}  // namespace

TEST(ImageSeries, RowsEqualFrameByFrameComputation) {
  auto dir = make_folder("direct", 7);
  auto src = open_frames(dir.string(), ChannelMix{});
  auto o = base_options();
  SeriesRun r = run_series(*src, o, 2);
  ASSERT_EQ(r.rows.size(), 7u);
  topology::Diagram prev;
  for (int k = 0; k < 7; ++k) {
    const FrameRow& row = r.rows[k];
    EXPECT_EQ(row.frame, k);
    EXPECT_EQ(row.file, "frame" + std::to_string(k) + ".png");
    auto raw = read_grey_image((dir / row.file).string());
    auto d = direct_diagram(raw, o);
    for (int dim = 0; dim < 2; ++dim) {
      EXPECT_EQ(row.tp[dim], topology::total_persistence(d, dim));
      EXPECT_EQ(row.n[dim], static_cast<std::int64_t>(topology::generator_count(d, dim)));
      if (k == 0) {
        EXPECT_FALSE(row.w2[dim]);
      } else {
        ASSERT_TRUE(row.w2[dim]);
        EXPECT_EQ(*row.w2[dim], topology::wasserstein(prev, d, dim, {}).value);
      }
    }
    EXPECT_GT(row.n[0], 0);
    prev = std::move(d);
  }
  EXPECT_EQ(r.sum.frames, 7);
  EXPECT_EQ(r.csv.substr(0, r.csv.find('\n')),
            "frame,file,tp0,tp1,n0,n1,w2_0,w2_1,mean_lifespan0,mean_lifespan1,width,height");
  // first data row: empty W2 cells
  const std::string first = r.csv.substr(r.csv.find('\n') + 1);
  EXPECT_NE(first.find(",,,"), std::string::npos);
}

TEST(ImageSeries, SameBytesAtAnyThreadCount) {
  auto dir = make_folder("threads", 15);
  auto src = open_frames(dir.string(), ChannelMix{});
  auto o = base_options();
  const std::string one = run_series(*src, o, 1).csv;
  for (int t : {2, 3, 8}) EXPECT_EQ(run_series(*src, o, t).csv, one) << t << " threads";
  o.cubical.connectivity = topology::Connectivity::vertices;
  o.pre.close_radius = 1;
  const std::string four = run_series(*src, o, 1).csv;
  EXPECT_NE(four, one);
  EXPECT_EQ(run_series(*src, o, 2).csv, four);
}

TEST(ImageSeries, TiffStackAndVideoSourcesStreamInOrder) {
  auto dir = scratch_dir("sources");
  std::vector<cv::Mat> pages;
  for (int k = 0; k < 6; ++k) pages.push_back(synthetic_frame(64, 48, 200 + k, CV_8U, 3));
  const std::string tif = (dir / "stack.tiff").string();
  ASSERT_TRUE(cv::imwritemulti(tif, pages));
  const std::string avi = (dir / "clip.avi").string();
  {
    cv::VideoWriter vw(avi, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, cv::Size(64, 48), true);
    ASSERT_TRUE(vw.isOpened());
    for (auto& p : pages) vw.write(p);
  }
  auto o = base_options();
  for (const std::string& f : {tif, avi}) {
    auto src = open_frames(f, ChannelMix::of(Channel::green));
    SeriesRun a = run_series(*src, o, 1);
    src->rewind();
    SeriesRun b = run_series(*src, o, 2);
    EXPECT_EQ(a.rows.size(), 6u) << f;
    EXPECT_EQ(a.csv, b.csv) << f;
  }
  // a global rescale on the (sequential) video: pass 1 reads it once, pass 2 again
  o.pre.rescale = Rescale::global;
  auto src = open_frames(avi, ChannelMix::of(Channel::green));
  SeriesRun g = run_series(*src, o, 2);
  EXPECT_EQ(g.rows.size(), 6u);
  EXPECT_TRUE(g.sum.global_range.valid);
}

TEST(ImageSeries, GlobalRescaleUsesOneRange) {
  auto dir = make_folder("global", 5);
  auto src = open_frames(dir.string(), ChannelMix{});
  auto o = base_options();
  o.pre.rescale = Rescale::global;
  SeriesRun r = run_series(*src, o, 2);
  Range expect;
  for (int k = 0; k < 5; ++k) expect.merge(thresholded_range(*src->read(k), o.pre));
  EXPECT_EQ(r.sum.global_range.lo, expect.lo);
  EXPECT_EQ(r.sum.global_range.hi, expect.hi);
  auto fixed = o;
  fixed.pre.global_range = expect;
  for (int k = 0; k < 5; ++k) {
    auto d = direct_diagram(*src->read(k), fixed);
    EXPECT_EQ(r.rows[k].tp[0], topology::total_persistence(d, 0));
  }
  EXPECT_EQ(run_series(*src, o, 1).csv, r.csv);
}

TEST(ImageSeries, PreviewsTimesAndMaxFrames) {
  auto dir = make_folder("previews", 9);
  auto src = open_frames(dir.string(), ChannelMix{});
  auto o = base_options();
  o.previews = 3;
  o.preview_dir = (dir / "prev").string();
  o.times = FrameTimes::from_rate(4);
  SeriesRun r = run_series(*src, o, 2);
  for (int k : {0, 4, 8}) {
    char stem[64];
    std::snprintf(stem, sizeof stem, "frame_%06d_processed.png", k);
    auto p = read_grey_image((dir / "prev" / stem).string());
    auto expect = preprocess(*src->read(k), o.pre);
    EXPECT_EQ(p.u8, expect.u8) << stem;
  }
  EXPECT_FALSE(fs::exists(dir / "prev" / "frame_000001_processed.png"));
  EXPECT_DOUBLE_EQ(*r.rows[6].time, 1.5);
  EXPECT_NE(r.csv.find(",time\n"), std::string::npos);
  o.max_frames = 4;
  o.previews = 0;
  EXPECT_EQ(run_series(*src, o, 2).rows.size(), 4u);
}

TEST(ImageSeries, CorruptFrameStopsNamingItRowsBeforeKept) {
  auto dir = make_folder("corrupt", 10);
  std::ofstream(dir / "frame6.png", std::ios::trunc) << "truncated garbage";
  auto src = open_frames(dir.string(), ChannelMix{});
  auto o = base_options();
  for (int threads : {1, 2}) {
    std::vector<std::int64_t> seen;
    o.threads = threads;
    try {
      run_image_series(*src, o, [&](const FrameRow& row) { seen.push_back(row.frame); });
      ADD_FAILURE() << "no error";
    } catch (const io::InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("frame6.png"), std::string::npos) << msg;
      EXPECT_NE(msg.find("frame 6"), std::string::npos) << msg;
    }
    EXPECT_EQ(seen, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5}));
  }
  // --skip-bad: 9 rows, frame 7's W2 is to frame 5
  o.skip_bad = true;
  SeriesRun r = run_series(*src, o, 2);
  ASSERT_EQ(r.rows.size(), 9u);
  EXPECT_EQ(r.sum.skipped, 1);
  EXPECT_EQ(r.rows[6].frame, 7);
  auto d5 = direct_diagram(*src->read(5), o), d7 = direct_diagram(*src->read(7), o);
  EXPECT_EQ(*r.rows[6].w2[0], topology::wasserstein(d5, d7, 0, {}).value);
  EXPECT_EQ(run_series(*src, o, 1).csv, r.csv);
}

TEST(ImageSeries, FrameOfDifferentSize) {
  auto dir = make_folder("sizes", 6);
  cv::imwrite((dir / "frame3.png").string(), synthetic_frame(50, 40, 3));
  auto src = open_frames(dir.string(), ChannelMix{});
  auto o = base_options();
  std::vector<std::int64_t> seen;
  try {
    o.threads = 2;
    run_image_series(*src, o, [&](const FrameRow& row) { seen.push_back(row.frame); });
    ADD_FAILURE() << "no error";
  } catch (const io::InputError& e) {
    const std::string msg = e.what();
    // Which frame, by how much, and the way out (issue 16.4).
    EXPECT_NE(msg.find("frame3.png: frame 3: 50x40, the first frame (frame 0) is 96x80: differ by 46x40 pixels; "
                       "--common-crop crops every frame to the smallest width and height (50x40 for these two)"),
              std::string::npos)
        << msg;
  }
  EXPECT_EQ(seen.size(), 3u);
  o.skip_bad = true;
  EXPECT_EQ(run_series(*src, o, 2).rows.size(), 5u);
}

// Hand-cropped shots (issue 16.4): --common-crop cuts every frame to the smallest width
// and the smallest height from its top-left corner, so each row equals the frame cut
// by hand (cv::Mat ROI) and computed alone; same bytes at 1 and 2 threads.
TEST(ImageSeries, CommonCropCutsEveryFrameTopLeft) {
  auto dir = scratch_dir("crop");
  const int sizes[5][2] = {{60, 50}, {58, 50}, {60, 47}, {61, 52}, {60, 50}};
  for (int k = 0; k < 5; ++k)
    cv::imwrite((dir / ("f" + std::to_string(k) + ".png")).string(),
                synthetic_frame(sizes[k][0], sizes[k][1], 300 + static_cast<unsigned>(k)));
  auto src = open_frames(dir.string(), ChannelMix{});
  auto o = base_options();
  EXPECT_THROW(run_series(*src, o, 1), io::InputError);  // without the option: refused
  o.common_crop = true;
  const SeriesRun one = run_series(*src, o, 1), two = run_series(*src, o, 2);
  EXPECT_EQ(one.csv, two.csv);
  EXPECT_EQ(one.sum.crop_width, 58);
  EXPECT_EQ(one.sum.crop_height, 47);
  ASSERT_EQ(one.rows.size(), 5u);
  auto plain = base_options();
  for (int k = 0; k < 5; ++k) {
    cv::Mat m = cv::imread((dir / ("f" + std::to_string(k) + ".png")).string(), cv::IMREAD_UNCHANGED);
    const std::string cut = (dir / ("cut" + std::to_string(k) + ".png")).string();
    cv::imwrite(cut, m(cv::Rect(0, 0, 58, 47)).clone());
    const auto d = direct_diagram(read_grey_image(cut), plain);
    EXPECT_EQ(one.rows[k].width, 58);
    EXPECT_EQ(one.rows[k].height, 47);
    EXPECT_EQ(one.rows[k].tp[0], topology::total_persistence(d, 0)) << k;
    EXPECT_EQ(one.rows[k].tp[1], topology::total_persistence(d, 1)) << k;
    EXPECT_EQ(one.rows[k].n[1], static_cast<std::int64_t>(topology::generator_count(d, 1))) << k;
  }
  // A global rescale's range is taken over every cropped frame (pass 1 sees one size).
  o.pre.rescale = Rescale::global;
  const SeriesRun g = run_series(*src, o, 2);
  EXPECT_EQ(g.rows.size(), 5u);
  EXPECT_TRUE(g.sum.global_range.valid);
  EXPECT_EQ(g.csv, run_series(*src, o, 1).csv);
}

// The one common-crop pass (issue 15: `series images` and `run` both call it): the smallest
// width and height, how many frames it cuts, the same at 1 and 2 threads and through a
// sequential source; max_frames limits it; an unreadable frame is left out, or with
// `strict` (the run) is the error of the lowest such frame; the source is rewound.
TEST(CommonCrop, OnePassForSeriesAndRun) {
  auto dir = scratch_dir("onecrop");
  const int sizes[6][2] = {{60, 50}, {58, 50}, {60, 47}, {61, 52}, {60, 50}, {40, 30}};
  std::vector<std::string> files;
  for (int k = 0; k < 6; ++k) {
    files.push_back((dir / ("f" + std::to_string(k) + (k == 2 ? ".tif" : ".png"))).string());  // one decoded
    cv::imwrite(files.back(), synthetic_frame(sizes[k][0], sizes[k][1], 700 + static_cast<unsigned>(k)));
  }
  auto src = open_file_list(files, ChannelMix{}, "list");
  for (int threads : {1, 2}) {
    const CommonCrop c = common_crop(*src, 5, threads);  // the 40x30 frame is past max_frames
    EXPECT_EQ(c.width, 58) << threads;
    EXPECT_EQ(c.height, 47) << threads;
    EXPECT_EQ(c.frames, 5);
    EXPECT_EQ(c.cut, 5);  // none is 58x47
    EXPECT_EQ(common_crop(*src, -1, threads).width, 40);
  }
  const CommonCrop strict = common_crop(*src, -1, 2, true);
  EXPECT_EQ(strict.width, 40);
  EXPECT_EQ(strict.cut, 5);
  // Frames 1 and 3 unreadable: left out, or the error of frame 1 (the lowest) at any thread count.
  std::ofstream(files[1], std::ios::trunc) << "not a png";
  std::ofstream(files[3], std::ios::trunc) << "not a png";
  EXPECT_EQ(common_crop(*src, 5, 2).width, 60);
  EXPECT_EQ(common_crop(*src, 5, 2).frames, 3);
  for (int threads : {1, 2}) {
    try {
      common_crop(*src, -1, threads, true);
      ADD_FAILURE() << "no error";
    } catch (const io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("f1.png"), std::string::npos) << e.what();
    }
  }
  // A sequential source (a video: frames decoded in order, one thread) and its rewind.
  const std::string video = (dir / "v.avi").string();
  write_video(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 4);
  auto v = open_frames(video, ChannelMix{});
  ASSERT_FALSE(v->random_access());
  const CommonCrop vc = common_crop(*v, -1, 2);
  EXPECT_EQ(vc.width, 64);
  EXPECT_EQ(vc.height, 48);
  EXPECT_EQ(vc.frames, 4);
  EXPECT_EQ(vc.cut, 0);
  EXPECT_TRUE(v->read(0).has_value()) << "rewound";
}

// Masked pixels outside the complex in the series: each row equals MaskedFiltration on
// the preprocessed frame with the kept pixels preprocess() reports, and differs from the
// dark-pixel diagram where the mask cuts the bright region in two; 1 and 2 threads equal.
TEST(ImageSeries, MaskedPixelsAreOutsideTheComplex) {
  auto dir = scratch_dir("mask");
  for (int k = 0; k < 4; ++k) {
    cv::Mat f(40, 60, CV_8UC1, cv::Scalar(0));
    cv::rectangle(f, cv::Rect(5, 5, 50, 30), cv::Scalar(150 + 10 * k), cv::FILLED);  // one bright slab
    cv::circle(f, cv::Point(15, 20), 4, cv::Scalar(250), cv::FILLED);
    cv::imwrite((dir / ("m" + std::to_string(k) + ".png")).string(), f);
  }
  auto src = open_frames(dir.string(), ChannelMix{});
  ImageSeriesOptions o;
  o.progress = false;
  o.pre.threshold = Threshold::parse("none");
  o.pre.rescale = Rescale::none;
  o.pre.close_radius = 0;
  // Everything but a column band at x = 29..31 (a notch from below the frame, whose
  // doubled edge lies outside it): the frame is cut in two by the mask.
  o.pre.mask_polygon = MaskPolygon::parse("0,-5,0,39,28,39,28,-5,32,-5,32,39,59,39,59,-5");
  const SeriesRun one = run_series(*src, o, 1), two = run_series(*src, o, 2);
  EXPECT_EQ(one.csv, two.csv);
  ASSERT_EQ(one.rows.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    const auto raw = read_grey_image((dir / ("m" + std::to_string(k) + ".png")).string());
    PreprocessInfo info;
    const GreyImage p = preprocess(raw, o.pre, &info);
    ASSERT_EQ(info.kept.size(), static_cast<std::size_t>(p.size()));
    std::size_t out = 0;
    for (auto v : info.kept) out += v == 0;
    EXPECT_EQ(out, 3u * 40u);  // the band: 3 columns of 40 rows (edges x = 28, 32 kept)
    const auto d = MaskedFiltration(p, info.kept, o.cubical).diagram();
    EXPECT_EQ(one.rows[k].tp[0], topology::total_persistence(d, 0));
    // Two essential clusters (the two halves), each born at its brightest pixel.
    std::vector<double> ess;
    for (const auto& q : d.points)
      if (q.dim == 0 && q.essential) ess.push_back(q.birth);
    std::sort(ess.begin(), ess.end());
    EXPECT_EQ(ess, (std::vector<double>{150.0 + 10 * k, 250.0})) << k;
    // The dark-pixel diagram (masked = 0 in the complex) has one essential cluster.
    const auto dark = topology::cubical_persistence(
        topology::GridView<std::uint8_t>{p.u8.data(), p.width, p.height, 1}, o.cubical);
    std::size_t dark_ess = 0;
    for (const auto& q : dark.points) dark_ess += q.dim == 0 && q.essential;
    EXPECT_EQ(dark_ess, 1u);
    EXPECT_EQ(one.rows[k].n[0], static_cast<std::int64_t>(topology::generator_count(d, 0)));
  }
}

TEST(ImageSeries, AllBadAndBadOptions) {
  auto dir = scratch_dir("allbad");
  std::ofstream(dir / "a1.png") << "x";
  std::ofstream(dir / "a2.png") << "y";
  auto src = open_frames(dir.string(), ChannelMix{});
  auto o = base_options();
  o.skip_bad = true;
  EXPECT_THROW(run_series(*src, o, 2), io::InputError);
  o.cubical.dims = {0, 2};
  EXPECT_THROW(run_series(*src, o, 1), std::invalid_argument);
}

// Previews are written by the series' own PNG encoder (no codecs plugin): raw and
// processed previews read back (through OpenCV and the fast path alike) to the frame as
// read and to what the engine saw, at 8 and 16 bits, odd sizes included, thresholded
// and raw (where the processed frame is the raw one, encoded once, written twice).
TEST(ImageSeries, PreviewsReadBackToTheSamePixels) {
  for (bool raw_mode : {false, true})
  for (int depth : {CV_8U, CV_16U}) {
    auto dir = scratch_dir(std::string(depth == CV_8U ? "prev8" : "prev16") + (raw_mode ? "raw" : ""));
    for (int k = 0; k < 4; ++k)
      cv::imwrite((dir / ("p" + std::to_string(k) + ".png")).string(),
                  synthetic_frame(37, 23, 700 + static_cast<unsigned>(k), depth));
    auto src = open_frames(dir.string(), ChannelMix{});
    auto o = base_options();
    o.pre.rescale = Rescale::none;  // 16-bit input stays 16-bit
    if (raw_mode) {
      o.pre.threshold = Threshold::parse("none");
      o.pre.close_radius = 0;
    }
    o.previews = 4;
    o.preview_dir = (dir / "prev").string();
    run_series(*src, o, 2);
    for (int k = 0; k < 4; ++k) {
      char stem[64];
      std::snprintf(stem, sizeof stem, "frame_%06d", k);
      const auto raw_path = (dir / "prev" / (std::string(stem) + "_raw.png")).string();
      const auto pro_path = (dir / "prev" / (std::string(stem) + "_processed.png")).string();
      const auto frame = *src->read(k);
      const auto expect = preprocess(frame, o.pre);
      if (raw_mode) {
        EXPECT_EQ(expect.u8.size() + expect.u16.size(), frame.u8.size() + frame.u16.size());
        EXPECT_TRUE(expect.u8 == frame.u8 && expect.u16 == frame.u16) << "raw options changed pixels";
      }
      for (const auto& [path, want] : {std::pair{raw_path, frame}, std::pair{pro_path, expect}}) {
        const GreyImage got = read_grey_image(path);
        EXPECT_EQ(got.bits, want.bits) << path;
        EXPECT_EQ(got.width, want.width) << path;
        EXPECT_EQ(got.u8, want.u8) << path;
        EXPECT_EQ(got.u16, want.u16) << path;
        const cv::Mat cvm = cv::imread(path, cv::IMREAD_UNCHANGED);  // libpng agrees
        ASSERT_EQ(cvm.cols, want.width) << path;
        ASSERT_EQ(cvm.rows, want.height) << path;
        for (int y = 0; y < cvm.rows; ++y)
          for (int x = 0; x < cvm.cols; ++x) {
            const std::size_t i = static_cast<std::size_t>(x + cvm.cols * y);
            const int v = want.bits == 8 ? want.u8[i] : want.u16[i];
            const int c = want.bits == 8 ? cvm.at<std::uint8_t>(y, x) : cvm.at<std::uint16_t>(y, x);
            ASSERT_EQ(c, v) << path << " at " << x << "," << y;
          }
      }
    }
  }
}

// The memory budget is checked before a frame's complex is built: one line naming the
// file, the frame and the estimate, the rows before it delivered; a budget refusal is not
// a bad frame, so --skip-bad does not skip it. A budget that fits changes nothing.
TEST(ImageSeries, MemoryBudgetRefusesNamingTheFrame) {
  auto dir = make_folder("budget", 4);
  auto src = open_frames(dir.string(), ChannelMix{});
  auto o = base_options();
  const std::string ref = run_series(*src, o, 2).csv;
  struct Restore {
    ~Restore() { io::set_memory_budget(0); }
  } restore;
  const double need = io::estimate_cubical_bytes(96 * 80, true);
  io::set_memory_budget(static_cast<std::uint64_t>(need));  // exactly enough
  EXPECT_EQ(run_series(*src, o, 2).csv, ref);
  io::set_memory_budget(static_cast<std::uint64_t>(need) - 1);
  for (bool skip : {false, true})
    for (int threads : {1, 3}) {
      o.skip_bad = skip;
      o.threads = threads;
      std::int64_t rows = 0;
      try {
        run_image_series(*src, o, [&](const FrameRow&) { ++rows; });
        ADD_FAILURE() << "no error";
      } catch (const io::BudgetError& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.find((dir / "frame0.png").string() +
                           ": frame 0: the cubical complex of 96 x 80 pixels with dim 1 needs about "),
                  0u)
            << msg;
        EXPECT_NE(msg.find("above the memory budget of"), std::string::npos) << msg;
        EXPECT_NE(msg.find("--memory-budget"), std::string::npos) << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
      }
      EXPECT_EQ(rows, 0);
    }
  // dim 0 only needs less: the same budget lets it through
  o.cubical.dims = {0};
  o.skip_bad = false;
  EXPECT_EQ(run_series(*src, o, 2).rows.size(), 4u);
}

// The preview writer thread (previews overlap the frames): every frame a preview, the
// same CSV and the same preview bytes at 1, 2, 3 and 8 threads, and as many files.
TEST(ImageSeries, PreviewWriterSameBytesAtAnyThreadCount) {
  auto dir = make_folder("prevthreads", 10);
  auto src = open_frames(dir.string(), ChannelMix{});
  auto o = base_options();
  o.previews = 10;
  auto snapshot = [&](int threads) {
    o.preview_dir = (dir / ("prev" + std::to_string(threads))).string();
    std::string all = run_series(*src, o, threads).csv;
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(o.preview_dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names.size(), 20u) << threads;
    for (const auto& n : names) {
      std::ifstream in(fs::path(o.preview_dir) / n, std::ios::binary);
      all += n + ":" + std::string(std::istreambuf_iterator<char>(in), {});
    }
    return all;
  };
  const std::string one = snapshot(1);
  for (int t : {2, 3, 8}) EXPECT_EQ(snapshot(t), one) << t << " threads";
}

// A cancellation (common/cancel.hpp) is not a bad frame: the run stops with
// common::Cancelled, --skip-bad or not, at any thread count, with the previews queued so
// far written and no thread left behind; the rows before the flag was set were delivered.
TEST(ImageSeries, CancelledStopsTheRunNotSkippedAsABadFrame) {
  auto dir = make_folder("cancel", 12);
  auto src = open_frames(dir.string(), ChannelMix{});
  auto o = base_options();
  o.previews = 12;
  o.preview_dir = (dir / "prev").string();
  for (bool skip : {false, true})
    for (int threads : {1, 2, 3}) {
      o.skip_bad = skip;
      o.threads = threads;
      std::atomic<bool> stop{false};
      common::CancelScope scope(&stop);
      std::int64_t rows = 0;
      try {
        run_image_series(*src, o, [&](const FrameRow&) {
          if (++rows == 3) stop = true;
        });
        ADD_FAILURE() << "not cancelled";
      } catch (const common::Cancelled&) {
      }
      EXPECT_GE(rows, 3);
      EXPECT_LT(rows, 12) << threads << " threads";
      EXPECT_TRUE(fs::exists(dir / "prev" / "frame_000000_processed.png"));
    }
}

// Regression: the main loop once missed a worker's "frame done" that arrived while it was
// writing a row (its lock released), and waited forever. A slow sink makes that window
// wide; many short runs at several thread counts must all finish with the same rows.
TEST(ImageSeries, SlowSinkNeverLosesAWakeup) {
  auto dir = scratch_dir("slowsink");
  for (int k = 0; k < 24; ++k)
    cv::imwrite((dir / (std::string("s") + std::to_string(k) + ".png")).string(),
                synthetic_frame(24, 20, 500 + static_cast<unsigned>(k)));
  auto src = open_frames(dir.string(), ChannelMix{});
  auto o = base_options();
  const std::string ref = run_series(*src, o, 1).csv;
  for (int rep = 0; rep < 6; ++rep)
    for (int t : {2, 3, 4}) {
      o.threads = t;
      std::ostringstream csv;
      write_series_header(csv, true, false);
      run_image_series(*src, o, [&](const FrameRow& row) {
        if ((row.frame + rep) % 3 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
        write_series_row(csv, row, true, false);
      });
      ASSERT_EQ(csv.str(), ref) << t << " threads, rep " << rep;
    }
}
