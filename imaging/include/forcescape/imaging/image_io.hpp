// Reading and writing single grey images (8/16-bit PNG, TIFF, JPEG, ... through OpenCV,
// which stays out of this header). Colour input is reduced to one channel or to
// luminance with OpenCV's BGR2GRAY weights (0.299 R + 0.587 G + 0.114 B, fixed-point
// rounded as cv::cvtColor does), so results equal cv2.cvtColor in OpenCV-Python.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace forcescape::imaging {

enum class Channel { luminance, red, green, blue };

struct GreyImage {                    // exactly one of u8/u16 is non-empty
  std::int64_t width = 0, height = 0; // row-major, x fastest: u8[x + width*y]
  int bits = 8;                       // 8 or 16
  std::vector<std::uint8_t> u8;
  std::vector<std::uint16_t> u16;

  std::int64_t size() const { return width * height; }
  bool empty() const { return width == 0 || height == 0; }
};

// "luminance|red|green|blue" -> Channel; throws std::invalid_argument otherwise.
Channel parse_channel(const std::string& name);
const char* channel_name(Channel c);

// 8/16-bit grey or colour (colour -> the channel; luminance by OpenCV's BGR2GRAY weights).
// A grey file ignores `channel`. Throws forcescape::io::InputError("<file>: <what>") on a
// missing/unreadable/non-image file or an unsupported depth (float, 32-bit).
GreyImage read_grey_image(const std::string& path, Channel channel = Channel::luminance);

// Decodes an image held in memory (the bytes of a PNG/TIFF/... file); `name` is used in
// error messages. Same conversions as read_grey_image.
GreyImage decode_grey_image(const std::vector<std::uint8_t>& bytes, const std::string& name,
                            Channel channel = Channel::luminance);

// Writes an 8- or 16-bit grey PNG. Throws std::runtime_error when it cannot be written.
void write_png(const std::string& path, const GreyImage& img);

}  // namespace forcescape::imaging
