// Single-image reading/writing through OpenCV (imgcodecs): the only place where a
// decoded cv::Mat becomes a GreyImage.
#include "forcescape/imaging/image_io.hpp"

#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "forcescape/io/error.hpp"
#include "mat_convert.hpp"

namespace forcescape::imaging {

Channel parse_channel(const std::string& name) {
  if (name == "luminance") return Channel::luminance;
  if (name == "red") return Channel::red;
  if (name == "green") return Channel::green;
  if (name == "blue") return Channel::blue;
  throw std::invalid_argument("unknown channel '" + name +
                              "' (expected luminance, red, green or blue)");
}

const char* channel_name(Channel c) {
  switch (c) {
    case Channel::luminance: return "luminance";
    case Channel::red: return "red";
    case Channel::green: return "green";
    case Channel::blue: return "blue";
  }
  return "?";
}

namespace detail {

cv::Mat to_single_channel(const cv::Mat& m, Channel channel, const std::string& name) {
  if (m.empty()) throw io::InputError::at(name, "empty image");
  const int depth = m.depth();
  if (depth != CV_8U && depth != CV_16U)
    throw io::InputError::at(name, "unsupported pixel depth (only 8- and 16-bit unsigned)");
  const int cn = m.channels();
  if (cn == 1) return m;
  if (cn != 3 && cn != 4)
    throw io::InputError::at(name, "unsupported channel count " + std::to_string(cn));
  cv::Mat out;
  switch (channel) {
    case Channel::luminance:
      cv::cvtColor(m, out, cn == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
      return out;
    case Channel::blue: cv::extractChannel(m, out, 0); return out;
    case Channel::green: cv::extractChannel(m, out, 1); return out;
    case Channel::red: cv::extractChannel(m, out, 2); return out;
  }
  return out;
}

GreyImage to_grey_image(const cv::Mat& grey) {
  GreyImage g;
  g.width = grey.cols;
  g.height = grey.rows;
  const std::size_t n = static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height);
  if (grey.depth() == CV_8U) {
    g.bits = 8;
    g.u8.resize(n);
    for (int y = 0; y < grey.rows; ++y)
      std::memcpy(g.u8.data() + static_cast<std::size_t>(y) * grey.cols, grey.ptr<std::uint8_t>(y),
                  static_cast<std::size_t>(grey.cols));
  } else {
    g.bits = 16;
    g.u16.resize(n);
    for (int y = 0; y < grey.rows; ++y)
      std::memcpy(g.u16.data() + static_cast<std::size_t>(y) * grey.cols,
                  grey.ptr<std::uint16_t>(y), static_cast<std::size_t>(grey.cols) * 2);
  }
  return g;
}

cv::Mat view_of(const GreyImage& img) {
  const int w = static_cast<int>(img.width), h = static_cast<int>(img.height);
  if (img.bits == 16)
    return cv::Mat(h, w, CV_16UC1, const_cast<std::uint16_t*>(img.u16.data()));
  return cv::Mat(h, w, CV_8UC1, const_cast<std::uint8_t*>(img.u8.data()));
}

}  // namespace detail

GreyImage read_grey_image(const std::string& path, Channel channel) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw io::InputError::at(path, "no such file");
  if (std::filesystem::is_directory(path, ec))
    throw io::InputError::at(path, "is a directory, not an image");
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw io::InputError::at(path, std::string("cannot decode image: ") + e.what());
  }
  if (m.empty()) throw io::InputError::at(path, "not a readable image (or corrupt)");
  return detail::to_grey_image(detail::to_single_channel(m, channel, path));
}

GreyImage decode_grey_image(const std::vector<std::uint8_t>& bytes, const std::string& name,
                            Channel channel) {
  if (bytes.empty()) throw io::InputError::at(name, "empty file");
  cv::Mat m;
  try {
    m = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1,
                             const_cast<std::uint8_t*>(bytes.data())),
                     cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw io::InputError::at(name, std::string("cannot decode image: ") + e.what());
  }
  if (m.empty()) throw io::InputError::at(name, "not a readable image (or corrupt)");
  return detail::to_grey_image(detail::to_single_channel(m, channel, name));
}

void write_png(const std::string& path, const GreyImage& img) {
  if (img.bits != 8 && img.bits != 16) throw std::runtime_error(path + ": bits must be 8 or 16");
  const std::size_t n = static_cast<std::size_t>(img.width * img.height);
  if ((img.bits == 8 ? img.u8.size() : img.u16.size()) != n)
    throw std::runtime_error(path + ": image buffer does not match its size");
  bool ok = false;
  try {
    ok = cv::imwrite(path, detail::view_of(img));
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path + ": cannot write PNG: " + e.what());
  }
  if (!ok) throw std::runtime_error(path + ": cannot write PNG");
}

}  // namespace forcescape::imaging
