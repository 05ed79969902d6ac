// The command-line contract of `forcescape preprocess` and `forcescape series images`
// (docs/cli.md, "The command contract"): outputs, headers, exit codes and one-line errors.
#include <gtest/gtest.h>

#include <regex>

#include "forcescape/imaging/image_io.hpp"
#include "forcescape/imaging/image_measures.hpp"
#include "forcescape/imaging/preprocess.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/budget.hpp"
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

// --image-measures (issue 16.1): the columns are appended after the default ones (which do
// not change), each value is imaging::image_measures() of the frame as read (that function
// is checked against OpenCV-Python in measures_test.cpp), the same bytes at 1 and 2
// threads, empty cells for a frame whose region keeps no pixel, one-line option errors.
TEST(CliSeries, ImageMeasuresColumnsAreTheLibrarysAtAnyThreadCount) {
  auto dir = scratch_dir("imeasures");
  const int n = 5;
  for (int k = 0; k < n; ++k) {  // 16-bit noise, the last frame dark outside the mask
    cv::Mat m(37, 45, CV_16U);
    cv::RNG rng(40 + static_cast<unsigned>(k));
    rng.fill(m, cv::RNG::UNIFORM, 0, 65536);
    cv::imwrite((dir / ("f" + std::to_string(k) + ".png")).string(), m);
  }
  const std::string opts = " --previews 0 --roi 3,2,38,31 --mask-circle 22,18,14.5 --threshold none";
  std::string log;
  ASSERT_EQ(run_shell(kExe + " series images " + q(dir) + " --out " + q(dir / "plain.csv") + opts, &log), 0) << log;
  ASSERT_EQ(run_shell(kExe + " series images " + q(dir) + " --out " + q(dir / "a.csv") + opts +
                          " --image-measures --slabs 4 --slab-axis x --threads 1", &log), 0) << log;
  ASSERT_EQ(run_shell(kExe + " series images " + q(dir) + " --out " + q(dir / "b.csv") + opts +
                          " --image-measures --slabs 4 --slab-axis x --threads 2", &log), 0) << log;
  const std::string a = read_text(dir / "a.csv"), plain = read_text(dir / "plain.csv");
  EXPECT_EQ(read_text(dir / "b.csv"), a) << "1 and 2 threads";
  std::istringstream ai(a), pi(plain);
  std::string line, pline;
  std::getline(ai, line);
  std::getline(pi, pline);
  EXPECT_EQ(line, pline + ",mean_brightness,mean_g2,mean_brightness_s0,mean_brightness_s1,mean_brightness_s2,"
                          "mean_brightness_s3,mean_g2_s0,mean_g2_s1,mean_g2_s2,mean_g2_s3");
  PreprocessOptions pre;
  pre.roi = Roi::parse("3,2,38,31");
  pre.mask_circle = MaskCircle::parse("22,18,14.5");
  int rows = 0;
  while (std::getline(ai, line) && std::getline(pi, pline)) {
    const auto m = image_measures(read_grey_image((dir / ("f" + std::to_string(rows) + ".png")).string()), pre, 4, 'x');
    std::string cells;
    for (double x : {m.mean_brightness, m.mean_g2}) (cells += ',') += forcescape::io::format_or_empty(x);
    for (const auto* v : {&m.slab_brightness, &m.slab_g2})
      for (double x : *v) (cells += ',') += forcescape::io::format_or_empty(x);
    EXPECT_EQ(line, pline + cells) << "frame " << rows;
    ++rows;
  }
  EXPECT_EQ(rows, n);
  // A mask that keeps nothing: a row all the same, its image cells empty.
  cv::imwrite((dir / "zero.png").string(), cv::Mat(37, 45, CV_8U, cv::Scalar(0)));
  ASSERT_EQ(run_shell(kExe + " series images " + q(dir) + " --out " + q(dir / "z.csv") +
                          " --previews 0 --max-frames 1 --image-measures --slabs 2 --mask " + q(dir / "zero.png"), &log), 0)
      << log;
  const std::string z = read_text(dir / "z.csv");
  EXPECT_NE(z.find(",45,37,,,,,,\n"), std::string::npos) << z;
  // Option errors: one line, exit 2.
  for (const auto& [args, msg] : std::vector<std::pair<std::string, std::string>>{
           {" --slabs 3", "--slabs needs --image-measures"},
           {" --image-measures --slabs 3 --slab-axis z", "--slab-axis must be x or y"},
           {" --image-measures --slab-axis x", "--slab-axis needs --slabs N"},
           {" --image-measures --slabs -1", "--slabs must be in 0..10000"}}) {
    EXPECT_EQ(run_shell(kExe + " series images " + q(dir) + " --out " + q(dir / "x.csv") + args, &log), 2) << args;
    EXPECT_NE(log.find(msg), std::string::npos) << log;
    EXPECT_EQ(lines_of(log), 1) << log;
  }
}

// The image measures are of the frame as read: after --channel (here green of a colour
// frame), before threshold, rescale and closing (which change the tp columns only).
TEST(CliSeries, ImageMeasuresOfTheChannelAsRead) {
  auto dir = folder("imchannel", 3);  // colour frames
  std::string log;
  for (const char* chain : {" --threshold none --rescale none --close-radius 0", " --threshold p80 --close-radius 3"}) {
    ASSERT_EQ(run_shell(kExe + " series images " + q(dir) + " --out " + q(dir / "g.csv") + " --previews 0" + chain +
                            " --channel green --image-measures --slabs 2 --slab-axis y", &log), 0) << log;
    std::istringstream in(read_text(dir / "g.csv"));
    std::string line;
    std::getline(in, line);
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(std::getline(in, line));
      const auto m = image_measures(read_grey_image((dir / ("img_" + std::to_string(k) + ".png")).string(), Channel::green),
                                    PreprocessOptions{}, 2, 'y');
      std::string cells;
      for (double x : {m.mean_brightness, m.mean_g2, m.slab_brightness[0], m.slab_brightness[1], m.slab_g2[0], m.slab_g2[1]})
        (cells += ',') += forcescape::io::format_or_empty(x);
      ASSERT_GE(line.size(), cells.size());
      EXPECT_EQ(line.substr(line.size() - cells.size()), cells) << chain << " frame " << k;
    }
  }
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
  std::string line;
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
  // its summary lines: times at 3 digits, no float noise (were 0.00010085000000000066 s)
  for (std::istringstream in(err); std::getline(in, line);)
    if (line.find("forcescape: run: ") == 0) {
      EXPECT_FALSE(std::regex_search(line, std::regex("[0-9]\\.?[0-9]{7,}"))) << line;
    }
  EXPECT_EQ(warnings_in(err), std::vector<std::string>{
                                  "forcescape: warning: " + (dir / "series").string() +
                                  ": the threshold 90 keeps no pixel in 3 of 6 frames (their maxima: "
                                  "56..76); those frames are all black"})
      << err;
}

namespace {

std::uint32_t crc32_bytes(const std::string& s) {
  std::uint32_t c = 0xffffffffu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}
std::string be32s(std::uint32_t v) { return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)}; }
std::string chunk_of(const std::string& type, const std::string& data, bool bad_crc = false) {
  return be32s(static_cast<std::uint32_t>(data.size())) + type + data +
         be32s(crc32_bytes(type + data) ^ (bad_crc ? 1u : 0u));
}
// A 16x8 grey+alpha PNG (OpenCV decodes it, not the fast path) with `extra` chunks
// before its image data (one stored deflate block).
std::string grey_alpha_png(const std::string& extra) {
  std::string raw;
  for (int y = 0; y < 8; ++y) {
    raw += '\0';
    for (int x = 0; x < 16; ++x) raw += std::string{char(x * 8 + y), char(255)};
  }
  std::string z = "\x78\x01";
  z += char(1);
  z += char(raw.size() & 0xff);
  z += char(raw.size() >> 8);
  z += char(~raw.size() & 0xff);
  z += char((~raw.size() >> 8) & 0xff);
  z += raw;
  std::uint32_t a = 1, b = 0;
  for (unsigned char c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
  z += be32s((b << 16) | a);
  std::string ihdr = be32s(16) + be32s(8) + std::string("\x08\x04\x00\x00\x00", 5);
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk_of("IHDR", ihdr) + extra + chunk_of("IDAT", z) +
         chunk_of("IEND", "");
}

// A TIFF of OpenCV's whose IFD is made to declare 60000 x 60000 pixels.
void huge_tiff(const fs::path& p) {
  ASSERT_TRUE(cv::imwrite(p.string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(7))));
  std::string b = read_text(p);
  ASSERT_EQ(b.substr(0, 2), "II");
  const auto u16 = [&](std::size_t o) { return unsigned(std::uint8_t(b[o])) | unsigned(std::uint8_t(b[o + 1])) << 8; };
  const std::size_t ifd = u16(4) | std::size_t(u16(6)) << 16;
  for (unsigned k = 0; k < u16(ifd); ++k) {
    const std::size_t e = ifd + 2 + 12 * k;
    if (u16(e) != 256 && u16(e) != 257) continue;
    b[e + 8] = char(60000 & 0xff);
    b[e + 9] = char(60000 >> 8);
    if (u16(e + 2) == 4) b[e + 10] = b[e + 11] = 0;
  }
  std::ofstream(p, std::ios::binary) << b;
}

}  // namespace

// Issue 14.5: libpng's own lines ("libpng warning: iCCP: too short") reached stderr next
// to ours, and OpenCV's assertion text ("OpenCV(4.6.0) ./modules/imgcodecs/src/
// loadsave.cpp:77: error: (-215:Assertion failed) pixels <= CV_IO_MAX_IMAGE_PIXELS ...")
// was the message for an oversized TIFF. Now stderr is exactly one line of ours.
TEST(CliChatter, LibraryLinesFoldedIntoOneLine) {
  auto dir = scratch_dir("chatter");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"crc.png", chunk_of("tEXt", std::string("Comment\0hi", 10), true)},
      {"iccp.png", chunk_of("iCCP", std::string("x\0\0junk", 7))},
      {"srgb.png", chunk_of("sRGB", "\x07")}};
  std::string err;
  for (const auto& [name, extra] : cases) {
    std::ofstream(dir / name, std::ios::binary) << grey_alpha_png(extra);
    ASSERT_EQ(run_stderr(kExe + " diagram image " + q(dir / name) + " --out " + q(dir / "d.csv"), &err), 0) << err;
    EXPECT_EQ(lines_of(err), 1) << err;
    EXPECT_EQ(err.rfind("forcescape: warning: " + (dir / name).string() + ": decoded, but libpng warning: ", 0), 0u) << err;
    // the series says it once for its frame, in one line too
    fs::create_directories(dir / ("s_" + name));
    fs::copy_file(dir / name, dir / ("s_" + name) / "f0.png");
    ASSERT_EQ(run_stderr(kExe + " series images " + q(dir / ("s_" + name)) + " --out " + q(dir / "s.csv") + " --threshold 0", &err), 0) << err;
    EXPECT_EQ(warnings_in(err).size(), 1u) << err;
    EXPECT_EQ(err.find("libpng warning", err.find("libpng warning") + 1), std::string::npos) << err;
  }
  huge_tiff(dir / "huge.tif");
  for (const std::string& cmd : {" diagram image " + q(dir / "huge.tif") + " --out " + q(dir / "d.csv"),
                                " preprocess " + q(dir / "huge.tif") + " " + q(dir / "o.png")}) {
    EXPECT_EQ(run_stderr(kExe + cmd, &err), 1) << err;
    EXPECT_EQ(lines_of(err), 1) << err;
    EXPECT_NE(err.find((dir / "huge.tif").string() + ": image too large: its header declares more pixels than OpenCV decodes (2^30)"),
              std::string::npos) << err;
    EXPECT_EQ(err.find("Assertion"), std::string::npos) << err;
    EXPECT_EQ(err.find(".cpp"), std::string::npos) << err;
  }
  // as a multi-page TIFF (imcount / imreadmulti)
  EXPECT_NE(run_stderr(kExe + " series images " + q(dir / "huge.tif") + " --out " + q(dir / "s.csv"), &err), 0);
  EXPECT_EQ(lines_of(err), 1) << err;
  EXPECT_EQ(err.find("Assertion"), std::string::npos) << err;
}

// Issue 14.6: engine messages that name no file. A run's signal with a time column that
// goes back said "source: times not strictly increasing at sample 3"; now the signal's
// file and column. Numbers in messages without float noise (5 / 3 s, not
// 1.6666666666666667 s).
TEST(CliMessages, EngineErrorsNameTheInputAndRoundNumbers) {
  auto dir = scratch_dir("msg");
  for (int k = 0; k < 6; ++k)
    cv::imwrite((dir / ("f" + std::to_string(k) + ".png")).string(), synthetic_frame(30, 20, 70 + k));
  const auto run_with = [&](const std::string& signal) {
    std::ofstream(dir / "sig.csv") << signal;
    std::ofstream(dir / "run.toml") << "[run]\nstore = \"" << (dir / "run.h5").string() << "\"\n[frames]\nsource = \""
                                    << dir.string() << "\"\nrate = 3\n[signals.force]\nfile = \""
                                    << (dir / "sig.csv").string()
                                    << "\"\ntime = \"time\"\ncolumn = \"force\"\n[compute]\ndims = [0]\n";
    std::string err;
    EXPECT_EQ(run_stderr(kExe + " run " + q(dir / "run.toml") + " --restart", &err), 1) << err;
    // the plan goes to stderr first; the error is the last line, and one line
    const auto cut = err.rfind('\n', err.size() >= 2 ? err.size() - 2 : 0);
    return cut == std::string::npos ? err : err.substr(cut + 1);
  };
  EXPECT_EQ(run_with("time,force\n0,1\n1,2\n2,3\n1.5,4\n3,5\n"),
            "forcescape run: " + (dir / "sig.csv").string() +
                ": signal 'force', time column 'time': times not strictly increasing at sample 3\n");
  EXPECT_EQ(run_with("time,force\n0,1\n0.5,2\n1,3\n"),
            "forcescape run: " + (dir / "sig.csv").string() +
                ": signal 'force' covers t = 0..1 s but the selected frames span 0..1.66667 s (no extrapolation)\n");
}

// Issue 14.8 (the budget's calibration): the cubical estimate must be an upper bound of
// what `diagram image` really takes (peak RSS above a tiny image's), or the budget lets
// through what it should refuse. A 2048^2 checkerboard with dims 0,1 took 4 % more than
// the former 80 bytes a pixel.
TEST(CliBudget, CubicalEstimateBoundsThePeak) {
  if (!fs::exists("/usr/bin/time")) {
    FORCESCAPE_MISSING_ORACLE() << "/usr/bin/time (Debian package time)";
    return;
  }
  auto dir = scratch_dir("budget");
  const auto peak_bytes = [&](const fs::path& img, const std::string& dims) {
    std::string out;
    EXPECT_EQ(run_shell("/usr/bin/time -f 'maxrss %M' " + kExe + "-cv diagram image " + q(img) + " --dims " + dims +
                            " --memory-budget 20G --out /dev/null",
                        &out),
              0)
        << out;
    const auto at = out.rfind("maxrss ");
    return at == std::string::npos ? 0.0 : 1024.0 * std::stod(out.substr(at + 7));
  };
  cv::imwrite((dir / "tiny.png").string(), cv::Mat(16, 16, CV_8UC1, cv::Scalar(3)));
  const double base = peak_bytes(dir / "tiny.png", "0");
  const int n = 2048;
  cv::Mat board(n, n, CV_8UC1), noise(n, n, CV_8UC1);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) board.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(255 * ((x + y) % 2));
  cv::randu(noise, 0, 256);
  cv::imwrite((dir / "board.png").string(), board);
  cv::imwrite((dir / "noise.png").string(), noise);
  for (const char* name : {"board.png", "noise.png"})
    for (const bool dim1 : {false, true}) {
      const double used = peak_bytes(dir / name, dim1 ? "0,1" : "0") - base;
      const double est = forcescape::io::estimate_cubical_bytes(std::uint64_t(n) * n, dim1);
      EXPECT_GE(est, used) << name << " dims " << (dim1 ? "0,1" : "0") << ": " << used / n / n << " bytes/pixel";
      EXPECT_LE(est, 2.0 * used) << name << " dims " << (dim1 ? "0,1" : "0") << ": " << used / n / n << " bytes/pixel";
    }
}

// Issue 14.3 (reopened): `series images` of a video with 2,000 zeroed bytes mid-file
// wrote 27 rows for 30 frames, exit 0, no warning. Now it stops at the damaged frame
// with one line naming it (the rows before it written), and with --skip-bad it skips
// that frame and says that the container's 30 frames were not all there; the same bytes
// at 1 and 2 threads, with the frame or the global rescale.
TEST(CliVideo, DamagedVideoStopsNamingTheFrameOrSaysWhatItSkipped) {
  auto dir = scratch_dir("video");
  const fs::path good = dir / "clip.avi", bad = dir / "bad.avi";
  write_video(good.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30);
  damaged_copy(good.string(), bad.string(), 0.5, 2000);
  std::string err;
  ASSERT_EQ(run_stderr(kExe + " series images " + q(good) + " --out " + q(dir / "g.csv"), &err), 0) << err;
  EXPECT_EQ(lines_of(read_text(dir / "g.csv")), 31);
  for (const std::string rescale : {"frame", "global"}) {
    const std::string base = kExe + " series images " + q(bad) + " --rescale " + rescale + " --out ";
    EXPECT_EQ(run_stderr(base + q(dir / "s.csv"), &err), 1) << err;
    std::smatch m;
    const std::string last = err.substr(err.rfind('\n', err.size() - 2) + 1);
    ASSERT_TRUE(std::regex_search(last, m, std::regex("^forcescape series: " + bad.string() + ": frame ([0-9]+): damaged: the decoder reported: \\[mjpeg\\] [^\n]*\n$")))
        << err;
    const int k = std::stoi(m[1]);
    EXPECT_LT(k, 30);
    EXPECT_EQ(lines_of(read_text(dir / "s.csv")), 1 + k) << "the rows before the damaged frame";
    std::string csv1;
    for (const char* threads : {"1", "2"}) {
      EXPECT_EQ(run_stderr(base + q(dir / "k.csv") + " --skip-bad --threads " + threads, &err), 0) << err;
      const auto w = warnings_in(err);
      ASSERT_GE(w.size(), 2u) << err;
      EXPECT_NE(w.front().find(bad.string() + ": frame " + std::to_string(k) + ": damaged: "), std::string::npos) << err;
      EXPECT_NE(w.back().find("missing: the video ends here, but its container declares 30 frames"), std::string::npos) << err;
      for (const auto& l : w) EXPECT_NE(l.find("(skipped)"), std::string::npos) << l;
      const std::string csv = read_text(dir / "k.csv");
      EXPECT_LT(lines_of(csv), 31 - static_cast<int>(w.size()) + 1);
      if (csv1.empty()) csv1 = csv;
      EXPECT_EQ(csv, csv1) << "threads " << threads;
    }
  }
}
