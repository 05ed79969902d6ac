// Private bridge between cv::Mat and GreyImage (never installed, never in public headers).
#pragma once
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/imaging/image_io.hpp"

namespace forcescape::imaging::detail {

// 1-channel 8/16-bit Mat from a decoded image: colour -> channel or BGR2GRAY luminance.
cv::Mat to_single_channel(const cv::Mat& m, Channel channel, const std::string& name);
// Copies a 1-channel 8/16-bit Mat into a GreyImage.
GreyImage to_grey_image(const cv::Mat& grey);
// A linear channel mix (or a single channel) of a decoded 8/16-bit image.
cv::Mat mix_channels(const cv::Mat& m, const ChannelMix& mix, const std::string& name);
// The whole file, or io::InputError naming it.
std::vector<std::uint8_t> read_bytes(const std::string& path);
// Decodes file bytes (IMREAD_UNCHANGED) after a structural PNG check; io::InputError.
cv::Mat decode_mat(const std::vector<std::uint8_t>& bytes, const std::string& name);
// What an OpenCV exception says, short: its condition and function, not the source path
// and the version banner of what() (issue 14.5); a header over OpenCV's pixel limit
// becomes "image too large".
std::string opencv_reason(const cv::Exception& e);
// A message with the libraries' captured stderr folded in: "what (libpng: ...)".
std::string with_chatter(const std::string& what, const std::string& chatter);
// A decode that succeeded but made a library talk: one warning line naming the file.
void warn_chatter(const std::string& name, const std::string& chatter);
// A non-owning Mat header over a GreyImage's pixels.
cv::Mat view_of(const GreyImage& img);

// Size cap on images an OpenCV decoder may allocate (fuzz finding F1: a 151-byte BMP
// header made imdecode allocate 800 MB before reading a pixel; OpenCV's own cap,
// OPENCV_IO_MAX_IMAGE_PIXELS = 2^30, is read once when libopencv_imgcodecs loads, so it
// cannot be lowered from inside the process). While a DecodeCap lives on a thread, a
// cv::Mat allocation above kMaxDecodedPixels pixels or kMaxDecodedBytes bytes on that
// thread throws ImageTooLarge before any memory is taken. Other threads and code
// outside decoding are not affected.
inline constexpr std::uint64_t kMaxDecodedPixels = std::uint64_t{1} << 26;  // 8192 x 8192
inline constexpr std::uint64_t kMaxDecodedBytes = std::uint64_t{1} << 29;   // 512 MiB
struct ImageTooLarge {
  std::uint64_t rows = 0, cols = 0, bytes = 0;
  std::string message() const;  // "image too large: declares R x C pixels (...)"
};
class DecodeCap {
 public:
  DecodeCap();
  ~DecodeCap();
  DecodeCap(const DecodeCap&) = delete;
  DecodeCap& operator=(const DecodeCap&) = delete;
};

}  // namespace forcescape::imaging::detail
