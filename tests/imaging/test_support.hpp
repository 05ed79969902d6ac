// Helpers for the imaging tests: a scratch folder per test, seeded synthetic
// photoelastic-like frames (bright blobs), and a shell runner.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <sstream>
#include <string>

#include "../support/require.hpp"
#include "forcescape/imaging/image_io.hpp"

namespace fs = std::filesystem;

inline fs::path scratch_dir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  // The pid too: two build trees' suites may run the same test at the same time.
  fs::path p = fs::temp_directory_path() / "forcescape_imaging_tests" /
               (std::string(info->test_suite_name()) + "." + info->name() + "." + name + "." +
                std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// A frame of Gaussian blobs on a dim noisy background; depth CV_8U or CV_16U,
// 1 or 3 channels (colour: the blobs are brighter in green, as in PeGS frames).
inline cv::Mat synthetic_frame(int w, int h, unsigned seed, int depth = CV_8U, int channels = 1,
                               int blobs = 12) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0, w), uy(0, h), ur(3, 0.06 * std::min(w, h) + 4),
      ua(0.3, 1.0);
  cv::Mat f(h, w, CV_64F, cv::Scalar(0));
  for (int b = 0; b < blobs; ++b) {
    const double cx = ux(rng), cy = uy(rng), r = ur(rng), a = ua(rng);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double d2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (r * r);
        if (d2 < 16) f.at<double>(y, x) += a * std::exp(-d2);
      }
  }
  std::normal_distribution<double> noise(0.08, 0.03);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) f.at<double>(y, x) += noise(rng);
  const double maxv = depth == CV_16U ? 65535.0 : 255.0;
  cv::Mat g;
  f.convertTo(g, depth, maxv * 0.8);
  if (channels == 1) return g;
  cv::Mat r = g * 0.5, bl = g * 0.25;
  cv::Mat out;
  cv::merge(std::vector<cv::Mat>{bl, g, r}, out);  // BGR
  return out;
}

// n distinct frames (a moving disc on seeded noise), as VideoWriter writes them.
inline void write_video(const std::string& path, int fourcc, int n) {
  cv::VideoWriter vw(path, cv::CAP_FFMPEG, fourcc, 10, cv::Size(64, 48), true);
  ASSERT_TRUE(vw.isOpened()) << path;
  cv::RNG rng(7);
  for (int k = 0; k < n; ++k) {
    cv::Mat img(48, 64, CV_8UC3);
    rng.fill(img, cv::RNG::UNIFORM, 0, 40);
    cv::circle(img, cv::Point(10 + k, 24), 8, cv::Scalar(0, 200, 0), -1);
    vw.write(img);
  }
}

// A copy of `from` with `count` bytes zeroed at `at` (a fraction of its size), or cut
// to that fraction when count < 0.
inline void damaged_copy(const std::string& from, const std::string& to, double at, long count) {
  std::ifstream in(from, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t p = static_cast<std::size_t>(at * static_cast<double>(bytes.size()));
  if (count < 0) bytes.resize(p);
  else
    for (std::size_t k = p; k < p + static_cast<std::size_t>(count) && k < bytes.size(); ++k) bytes[k] = 0;
  std::ofstream(to, std::ios::binary) << bytes;
}

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs a shell command; returns the exit status, stdout+stderr in `output`.
inline int run_shell(const std::string& cmd, std::string* output = nullptr) {
  const fs::path log = fs::temp_directory_path() /
                       ("forcescape_imaging_cmd_" + std::to_string(::getpid()) + ".log");
  const int rc = std::system((cmd + " > '" + log.string() + "' 2>&1").c_str());
  if (output) *output = read_text(log);
  fs::remove(log);
  if (rc == -1) return -1;
  return WEXITSTATUS(rc);
}

inline cv::Mat as_mat(const forcescape::imaging::GreyImage& g) {
  if (g.bits == 16)
    return cv::Mat(static_cast<int>(g.height), static_cast<int>(g.width), CV_16UC1,
                   const_cast<std::uint16_t*>(g.u16.data()))
        .clone();
  return cv::Mat(static_cast<int>(g.height), static_cast<int>(g.width), CV_8UC1,
                 const_cast<std::uint8_t*>(g.u8.data()))
      .clone();
}

inline int max_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  double mx = 0;
  cv::minMaxLoc(d, nullptr, &mx);
  return static_cast<int>(mx);
}

inline std::string shared_data() { return FORCESCAPE_SHARED_DATA; }
inline std::string step09_dir() { return shared_data() + "/photoelastic/pegs2_step09"; }
inline bool have_step09() { return fs::exists(step09_dir() + "/Step09-0001.jpg"); }
inline bool python_has(const std::string& modules) {
  return run_shell(std::string(FORCESCAPE_PYTHON) + " -c 'import " + modules + "'") == 0;
}
