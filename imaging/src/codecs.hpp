// The image and video codecs (OpenCV imgcodecs, videoio) live in a plugin of ours,
// libforcescape_codecs.so (imaging/plugin/codecs_plugin.cpp), loaded with dlopen the first
// time a file needs them. imgcodecs links GDAL and videoio links ffmpeg: linked into the
// executables they made the dynamic loader map ~180 more libraries and run their
// constructors before main (0.2-0.3 s CPU for every forcescape-cv run, a third of
// `diagram image` on a 2048^2 PNG, which goes through the libdeflate fast path
// (png_fast.cpp) and never decodes with OpenCV). The library itself (forcescape_imaging)
// and so forcescape-cv link only opencv_core and opencv_imgproc.
//
// The plugin hands out one table of functions through the C-linkage entry point
// forcescape_codecs_v1(). Both sides share libopencv_core (cv::Mat crosses as is, the
// process's default cv::Mat allocator with the DecodeCap is core's) and libstdc++
// (OpenCV's exceptions and ImageTooLarge propagate through the table's functions
// unchanged, so the callers' messages are those of the former direct calls).
//
// Where the plugin is looked for, in order (the first that loads wins):
//   1. $FORCESCAPE_CODECS_PLUGIN, if set and not empty (then nothing else is tried);
//   2. next to the executable (the directory of /proc/self/exe);
//   3. where this build tree puts it (baked in at configure time);
//   4. <executable dir>/<bin-to-lib>/libforcescape_codecs.so (an install: ../lib).
// If none loads, the call throws io::InputError "<file being read>: ..." naming every
// place tried and why it failed, on one line (write_png: std::runtime_error, same text).
#pragma once
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace forcescape::imaging::detail {

inline constexpr std::uint32_t kCodecsAbi = 2;  // 2: imencode replaced imwrite
inline constexpr const char* kCodecsPluginName = "libforcescape_codecs.so";
inline constexpr const char* kCodecsEntryPoint = "forcescape_codecs_v1";

// The plugin's table. Every function may throw what the OpenCV call it wraps throws.
struct CodecsV1 {
  std::uint32_t abi;          // kCodecsAbi
  std::uint32_t size;         // sizeof(CodecsV1) as the plugin was built
  const char* opencv_version; // CV_VERSION the plugin was built against
  // cv::imdecode(*buf, flags)
  cv::Mat (*imdecode)(const cv::Mat& buf, int flags);
  // cv::imencode(ext, img, out): the file itself is written by io::OutputFile (aside,
  // checked, renamed), which cv::imwrite could not do.
  bool (*imencode)(const std::string& ext, const cv::Mat& img, std::vector<std::uint8_t>& out);
  // cv::imcount(path, flags)
  std::size_t (*imcount)(const std::string& path, int flags);
  // cv::imreadmulti(path, mats, start, count, flags)
  bool (*imreadmulti)(const std::string& path, std::vector<cv::Mat>& mats, int start, int count,
                      int flags);
  // A cv::VideoCapture behind an opaque handle.
  void* (*video_new)();
  void (*video_delete)(void* cap);
  bool (*video_open)(void* cap, const std::string& path, int api);  // open(path, api) && isOpened()
  bool (*video_read)(void* cap, cv::Mat& out);
  double (*video_get)(void* cap, int prop);
  void (*video_release)(void* cap);
};

// The loaded table, loading the plugin on first use (thread-safe). `file` is the file
// being read or written, for the message if the plugin cannot be loaded: throws
// io::InputError "<file>: ..." (as_runtime_error: std::runtime_error with the same text).
const CodecsV1& codecs(const std::string& file, bool as_runtime_error = false);

}  // namespace forcescape::imaging::detail

// The plugin's entry point (defined in the plugin only).
extern "C" const forcescape::imaging::detail::CodecsV1* forcescape_codecs_v1();
