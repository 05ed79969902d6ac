// The command-line contract of `forcescape preprocess` and `forcescape series images`
// (docs/cli.md, "The command contract"): outputs, headers, exit codes and one-line errors.
#include <gtest/gtest.h>

#include "forcescape/imaging/image_io.hpp"
#include "forcescape/imaging/preprocess.hpp"
#include "test_support.hpp"

using namespace forcescape::imaging;

namespace {

const std::string kExe = FORCESCAPE_EXE;

std::string q(const fs::path& p) { return std::string("'") + p.string() + "'"; }

// n frames img_0.png .. img_{n-1}.png (n > 10 puts img_10 lexically before img_2).
fs::path folder(const std::string& name, int n) {
  auto dir = scratch_dir(name);
  for (int k = 0; k < n; ++k)
    cv::imwrite((dir / ("img_" + std::to_string(k) + ".png")).string(),
                synthetic_frame(90, 70, 300 + static_cast<unsigned>(k), CV_8U, 3));
  return dir;
}

int lines_of(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

}  // namespace

TEST(CliPreprocess, WritesThe8BitPngOfTheLibrary) {
  auto dir = scratch_dir("pre");
  cv::Mat m = synthetic_frame(120, 90, 1, CV_16U);
  cv::imwrite((dir / "in.png").string(), m);
  std::string log;
  ASSERT_EQ(run_shell(kExe + " preprocess " + q(dir / "in.png") + " " + q(dir / "out.png") +
                          " --threshold 20000 --close-radius 3", &log), 0) << log;
  cv::Mat out = cv::imread((dir / "out.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(out.depth(), CV_8U);
  PreprocessOptions o;
  o.threshold = Threshold::parse("20000");
  o.close_radius = 3;
  auto expect = preprocess(read_grey_image((dir / "in.png").string()), o);
  EXPECT_EQ(max_abs_diff(out, as_mat(expect)), 0);
  // defaults: threshold 90, frame rescale, R = 2, luminance of a colour frame
  cv::imwrite((dir / "c.png").string(), synthetic_frame(64, 64, 2, CV_8U, 3));
  ASSERT_EQ(run_shell(kExe + " preprocess " + q(dir / "c.png") + " " + q(dir / "c_out.png")), 0);
  auto def = preprocess(read_grey_image((dir / "c.png").string()), PreprocessOptions{});
  EXPECT_EQ(max_abs_diff(cv::imread((dir / "c_out.png").string(), cv::IMREAD_UNCHANGED), as_mat(def)), 0);
}

TEST(CliPreprocess, RealFrameEqualsOpenCvPython) {
  if (!have_step09()) FORCESCAPE_MISSING_DATA() << "real frames not found under " << step09_dir();
  if (!python_has("cv2, numpy"))
    FORCESCAPE_MISSING_ORACLE() << FORCESCAPE_PYTHON << " lacks cv2/numpy (python3-opencv, python3-numpy)";
  auto dir = scratch_dir("real");
  const std::string in = step09_dir() + "/Step09-0002.jpg";
  ASSERT_EQ(run_shell(std::string(FORCESCAPE_PYTHON) + " '" + FORCESCAPE_IMAGING_ORACLE +
                      "' --channel green --threshold 90 --radius 2 --outdir " + q(dir) + " '" + in + "'"),
            0);
  ASSERT_EQ(run_shell(kExe + " preprocess '" + in + "' " + q(dir / "ours.png") + " --channel green"), 0);
  cv::Mat ours = cv::imread((dir / "ours.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(max_abs_diff(ours, cv::imread((dir / "0_exact.png").string(), cv::IMREAD_UNCHANGED)), 0);
  EXPECT_LE(max_abs_diff(ours, cv::imread((dir / "0_cvnorm.png").string(), cv::IMREAD_UNCHANGED)), 1);
}

TEST(CliPreprocess, BadInputOneLineNamingTheFile) {
  auto dir = scratch_dir("prebad");
  std::string log;
  EXPECT_EQ(run_shell(kExe + " preprocess " + q(dir / "missing.png") + " " + q(dir / "o.png"), &log), 1);
  EXPECT_NE(log.find("missing.png"), std::string::npos) << log;
  EXPECT_EQ(lines_of(log), 1) << log;
  std::ofstream(dir / "junk.png") << "junk";
  EXPECT_EQ(run_shell(kExe + " preprocess " + q(dir / "junk.png") + " " + q(dir / "o.png"), &log), 1);
  EXPECT_NE(log.find("junk.png"), std::string::npos) << log;
  EXPECT_EQ(run_shell(kExe + " preprocess a.png b.png --bogus 1", &log), 2);
  EXPECT_EQ(run_shell(kExe + " preprocess a.png", &log), 2);
  EXPECT_EQ(run_shell(kExe + " preprocess a.png b.png --threshold lots", &log), 2);
  EXPECT_EQ(run_shell(kExe + " preprocess --help", &log), 0);
}

TEST(CliSeries, ContractColumnsThreadsAndGlob) {
  auto dir = folder("series", 12);
  std::string log;
  ASSERT_EQ(run_shell(kExe + " series images " + q(dir) + " --out " + q(dir / "a.csv") +
                          " --threads 1 --previews 0", &log), 0) << log;
  const std::string a = read_text(dir / "a.csv");
  EXPECT_EQ(a.substr(0, a.find('\n')), "frame,file,tp0,tp1,n0,n1,mean_lifespan0,mean_lifespan1,width,height");
  EXPECT_EQ(lines_of(a), 13);
  EXPECT_NE(a.find("\n0,img_0.png,"), std::string::npos);
  EXPECT_NE(a.find("\n2,img_2.png,"), std::string::npos);
  EXPECT_NE(a.find("\n11,img_11.png,"), std::string::npos);
  ASSERT_EQ(run_shell(kExe + " series images " + q(dir) + " --out " + q(dir / "b.csv") +
                          " --threads 2 --w2 --channel green --threshold p80 --rescale global", &log), 0)
      << log;
  const std::string b = read_text(dir / "b.csv");
  EXPECT_EQ(b.substr(0, b.find('\n')),
            "frame,file,tp0,tp1,n0,n1,w2_0,w2_1,mean_lifespan0,mean_lifespan1,width,height");
  EXPECT_TRUE(fs::exists(dir / "b_previews" / "frame_000000_processed.png"));
  ASSERT_EQ(run_shell(kExe + " series images " + q(dir / "img_*.png") + " --out " + q(dir / "c.csv") +
                          " --threads 1 --w2 --channel green --threshold p80 --rescale global --previews 0",
                      &log), 0) << log;
  EXPECT_EQ(read_text(dir / "c.csv"), b);
  // unquoted: the shell expands the glob (lexically: img_10 would precede img_2); the
  // command orders the files by number all the same
  ASSERT_EQ(run_shell(kExe + " series images " + dir.string() + "/img_*.png --out " + q(dir / "e.csv") +
                          " --w2 --channel green --threshold p80 --rescale global --previews 0", &log), 0) << log;
  EXPECT_EQ(read_text(dir / "e.csv"), b);
  ASSERT_EQ(run_shell(kExe + " series images " + q(dir) + " --out " + q(dir / "d.csv") +
                          " --dims 0 --threshold none --rate 120 --previews 0", &log), 0) << log;
  const std::string d = read_text(dir / "d.csv");
  EXPECT_NE(d.find(",time\n"), std::string::npos);
  EXPECT_NE(d.find("\n1,img_1.png,"), std::string::npos);
}

TEST(CliSeries, BadInput) {
  auto dir = folder("seriesbad", 6);
  std::string log;
  EXPECT_EQ(run_shell(kExe + " series images " + q(dir / "nope") + " --out " + q(dir / "x.csv"), &log), 1);
  EXPECT_NE(log.find("nope"), std::string::npos);
  EXPECT_EQ(lines_of(log), 1) << log;
  auto empty = scratch_dir("empty");
  EXPECT_EQ(run_shell(kExe + " series images " + q(empty) + " --out " + q(dir / "x.csv"), &log), 1);
  EXPECT_NE(log.find("no image files"), std::string::npos) << log;
  {  // frame 3 cut short, as by an interrupted copy
    const std::string bytes = read_text(dir / "img_3.png");
    std::ofstream(dir / "img_3.png", std::ios::trunc | std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  EXPECT_EQ(run_shell(kExe + " series images " + q(dir) + " --out " + q(dir / "x.csv") + " --previews 0",
                      &log), 1);
  EXPECT_NE(log.find("img_3.png: frame 3: truncated PNG"), std::string::npos) << log;
  EXPECT_EQ(lines_of(log), 1) << log;
  EXPECT_EQ(lines_of(read_text(dir / "x.csv")), 4);  // header + frames 0..2 kept
  EXPECT_EQ(run_shell(kExe + " series images " + q(dir) + " --out " + q(dir / "y.csv") +
                          " --skip-bad --previews 0", &log), 0) << log;
  EXPECT_NE(log.find("warning"), std::string::npos) << log;
  EXPECT_EQ(lines_of(read_text(dir / "y.csv")), 6);
  EXPECT_EQ(run_shell(kExe + " series images " + q(dir) + " --out " + q(dir / "z.csv") + " --dims 2", &log), 2);
  EXPECT_EQ(run_shell(kExe + " series images " + q(dir), &log), 2);  // no --out
  EXPECT_EQ(run_shell(kExe + " series pictures x --out y", &log), 2);
}

namespace {

// Runs a command; its stderr alone in *err (stdout thrown away).
int run_stderr(const std::string& cmd, std::string* err) {
  const fs::path log = fs::temp_directory_path() /
                       ("forcescape_imaging_err_" + std::to_string(::getpid()) + ".log");
  const int rc = run_shell("{ " + cmd + " 2> '" + log.string() + "' > /dev/null; }");
  *err = read_text(log);
  fs::remove(log);
  return rc;
}

std::vector<std::string> warnings_in(const std::string& err) {
  std::vector<std::string> out;
  std::istringstream in(err);
  for (std::string l; std::getline(in, l);)
    if (l.find("warning: ") != std::string::npos) out.push_back(l);
  return out;
}

cv::Mat scaled_frame(unsigned seed, double max_value) {
  cv::Mat f = synthetic_frame(60, 40, seed), g;
  double mx = 0;
  cv::minMaxLoc(f, nullptr, &mx);
  f.convertTo(g, CV_8U, max_value / mx);
  return g;
}

}  // namespace

// Issue 14.3: a threshold that empties a frame (an underexposed frame, max 82, against the
// default 90) wrote an all-black image and a row of zeros without a word. Now one warning
// a run (not a frame) on stderr, with the frames' maxima and the count; the same for a
// constant series. preprocess, series images and run.
TEST(CliWarnings, EmptiedAndConstantFramesSaidOncePerRun) {
  auto dir = scratch_dir("warn");
  cv::imwrite((dir / "under.png").string(), scaled_frame(1, 82));
  std::string err;
  ASSERT_EQ(run_stderr(kExe + " preprocess " + q(dir / "under.png") + " " + q(dir / "o.png"), &err), 0) << err;
  EXPECT_EQ(err, "forcescape: warning: " + (dir / "under.png").string() +
                     ": the threshold 90 keeps no pixel: the frame's maximum is 82; the output is all black\n");
  ASSERT_EQ(run_stderr(kExe + " preprocess " + q(dir / "under.png") + " " + q(dir / "o.png") + " --threshold 80", &err), 0);
  EXPECT_EQ(err, "");

  fs::create_directories(dir / "series");
  for (int k = 0; k < 6; ++k)  // frames 1, 3, 5 underexposed (maxima 61, 71, 81)
    cv::imwrite((dir / "series" / ("f" + std::to_string(k) + ".png")).string(),
                scaled_frame(10 + k, k % 2 ? 51 + 5 * k : 200));
  for (const char* threads : {"1", "2"}) {
    ASSERT_EQ(run_stderr(kExe + " series images " + q(dir / "series") + " --out " + q(dir / "s.csv") +
                             " --threads " + threads, &err),
              0)
        << err;
    EXPECT_EQ(warnings_in(err), std::vector<std::string>{
                                    "forcescape: warning: folder " + (dir / "series").string() +
                                    ": the threshold 90 keeps no pixel in 3 of 6 frames (their maxima: "
                                    "56..76); those frames are all black"})
        << err;
  }
  fs::create_directories(dir / "flat");
  for (int k = 0; k < 3; ++k)
    cv::imwrite((dir / "flat" / ("f" + std::to_string(k) + ".png")).string(), cv::Mat(20, 30, CV_8UC1, cv::Scalar(120)));
  ASSERT_EQ(run_stderr(kExe + " series images " + q(dir / "flat") + " --out " + q(dir / "s.csv"), &err), 0) << err;
  EXPECT_EQ(warnings_in(err), std::vector<std::string>{
                                  "forcescape: warning: folder " + (dir / "flat").string() +
                                  ": the series is constant: every one of its 3 frames has a single grey "
                                  "level (120), so it has no topology"})
      << err;

  // the run (pipeline/src/run.cpp): the same line, once
  std::ofstream(dir / "run.toml") << "[run]\nstore = \"" << (dir / "run.h5").string()
                                  << "\"\n[frames]\nsource = \"" << (dir / "series").string()
                                  << "\"\nrate = 10\n[compute]\ndims = [0]\n";
  ASSERT_EQ(run_stderr(kExe + " run " + q(dir / "run.toml"), &err), 0) << err;
  EXPECT_EQ(warnings_in(err), std::vector<std::string>{
                                  "forcescape: warning: " + (dir / "series").string() +
                                  ": the threshold 90 keeps no pixel in 3 of 6 frames (their maxima: "
                                  "56..76); those frames are all black"})
      << err;
}
