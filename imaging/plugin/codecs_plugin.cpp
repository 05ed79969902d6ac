// libforcescape_codecs.so: the OpenCV imgcodecs and videoio calls of forcescape_imaging,
// in a plugin loaded with dlopen on first use (see imaging/src/codecs.hpp for why and
// how). Thin wrappers only: what OpenCV returns or throws goes back unchanged.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "codecs.hpp"

namespace {

using forcescape::imaging::detail::CodecsV1;

cv::Mat imdecode(const cv::Mat& buf, int flags) { return cv::imdecode(buf, flags); }
bool imencode(const std::string& ext, const cv::Mat& img, std::vector<std::uint8_t>& out) {
  return cv::imencode(ext, img, out);
}
std::size_t imcount(const std::string& path, int flags) { return cv::imcount(path, flags); }
bool imreadmulti(const std::string& path, std::vector<cv::Mat>& mats, int start, int count, int flags) {
  return cv::imreadmulti(path, mats, start, count, flags);
}

cv::VideoCapture& cap(void* p) { return *static_cast<cv::VideoCapture*>(p); }
void* video_new() { return new cv::VideoCapture(); }
void video_delete(void* p) { delete static_cast<cv::VideoCapture*>(p); }
bool video_open(void* p, const std::string& path, int api) { return cap(p).open(path, api) && cap(p).isOpened(); }
bool video_read(void* p, cv::Mat& out) { return cap(p).read(out); }
double video_get(void* p, int prop) { return cap(p).get(prop); }
void video_release(void* p) { cap(p).release(); }

const CodecsV1 kTable = {
    forcescape::imaging::detail::kCodecsAbi,
    sizeof(CodecsV1),
    CV_VERSION,
    imdecode,
    imencode,
    imcount,
    imreadmulti,
    video_new,
    video_delete,
    video_open,
    video_read,
    video_get,
    video_release,
};

}  // namespace

extern "C" __attribute__((visibility("default"))) const CodecsV1* forcescape_codecs_v1() { return &kTable; }
