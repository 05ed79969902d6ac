// Single-image reading/writing through OpenCV (imgcodecs, in the codecs plugin: codecs.hpp;
// most PNGs take the libdeflate fast path instead): the only place where a decoded cv::Mat
// becomes a GreyImage.
#include "forcescape/imaging/image_io.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "codecs.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/io/inputs.hpp"
#include "forcescape/io/log.hpp"
#include "forcescape/io/output_file.hpp"
#include "forcescape/io/stderr_capture.hpp"
#include "mat_convert.hpp"
#include "tiff_ifd.hpp"
#include "png_fast.hpp"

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

namespace detail {

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw io::InputError::at(path, io::cannot_open_reason(path, "no such file"));
  if (std::filesystem::is_directory(path, ec))
    throw io::InputError::at(path, "is a directory, not an image");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f) io::note_input(path);
  if (!f) throw io::InputError::at(path, "cannot open: " + std::string(std::strerror(errno)));
  // Sized from the file's size and read in place (a 2.5 MB frame grown in 64 KB inserts
  // cost its reallocations' copies and page faults); one more small read sees the end.
  std::vector<std::uint8_t> bytes;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > 0 && size < (std::uintmax_t{1} << 40)) bytes.resize(static_cast<std::size_t>(size));
  std::size_t len = 0;
  while (true) {
    if (len == bytes.size()) {
      std::uint8_t probe[1 << 12];
      const std::size_t n = std::fread(probe, 1, sizeof probe, f);
      if (n == 0) break;
      bytes.insert(bytes.end(), probe, probe + n);
      len += n;
      continue;
    }
    const std::size_t n = std::fread(bytes.data() + len, 1, bytes.size() - len, f);
    if (n == 0) break;
    len += n;
  }
  bytes.resize(len);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) throw io::InputError::at(path, "read error");
  return bytes;
}

// Walks the chunk structure of a PNG (not the CRCs): a truncated or cut file is caught
// here with a clear message, instead of libpng printing its own line on stderr.
void check_png_structure(const std::vector<std::uint8_t>& b, const std::string& name) {
  static const std::uint8_t kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (b.size() < 8 || std::memcmp(b.data(), kSig, 8) != 0) return;  // not a PNG
  std::size_t pos = 8;
  bool idat = false;
  while (pos + 12 <= b.size()) {
    const std::uint32_t len = (std::uint32_t(b[pos]) << 24) | (std::uint32_t(b[pos + 1]) << 16) |
                              (std::uint32_t(b[pos + 2]) << 8) | std::uint32_t(b[pos + 3]);
    const std::string type(reinterpret_cast<const char*>(&b[pos + 4]), 4);
    if (len > 0x7fffffffu || pos + 12 + std::size_t(len) > b.size())
      throw io::InputError::at(name, "truncated PNG (chunk " + type + " runs past the end of the file)");
    if (type == "IDAT") idat = true;
    if (type == "IEND") {
      if (!idat) throw io::InputError::at(name, "corrupt PNG (no image data)");
      return;
    }
    pos += 12 + std::size_t(len);
  }
  throw io::InputError::at(name, "truncated PNG (no IEND chunk)");
}

// A JPEG cut short (no end-of-image marker near the end) decodes to a partly grey frame
// with only a libjpeg warning: for measurements that is a corrupt frame.
void check_jpeg_end(const std::vector<std::uint8_t>& b, const std::string& name) {
  if (b.size() < 4 || b[0] != 0xFF || b[1] != 0xD8) return;  // not a JPEG
  const std::size_t from = b.size() > 1024 ? b.size() - 1024 : 2;
  for (std::size_t i = b.size() - 1; i > from; --i)
    if (b[i - 1] == 0xFF && b[i] == 0xD9) return;
  throw io::InputError::at(name, "truncated JPEG (no end-of-image marker)");
}

}  // namespace detail

GreyImage read_grey_image(const std::string& path, Channel channel) {
  return decode_grey_image(detail::read_bytes(path), path, channel);
}

GreyImage decode_grey_image(const std::vector<std::uint8_t>& bytes, const std::string& name,
                            Channel channel) {
  return detail::to_grey_image(detail::to_single_channel(detail::decode_mat(bytes, name), channel, name));
}

namespace detail {

namespace {
thread_local int decode_cap_depth = 0;

// The process's default cv::Mat allocator, wrapped: outside a DecodeCap it only forwards
// to OpenCV's standard allocator. Memory it hands out is owned by the standard allocator
// (UMatData::currAllocator), so freeing never comes back here. A per-Mat allocator
// would not do: cv::Mat::create falls back to the default allocator when a Mat's own
// allocator throws.
class CappedDecodeAllocator final : public cv::MatAllocator {
 public:
  explicit CappedDecodeAllocator(cv::MatAllocator* base) : base_(base) {}
  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data, size_t* step,
                         cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
    if (decode_cap_depth > 0 && data == nullptr && dims >= 1) {
      std::uint64_t pixels = 1;
      for (int i = 0; i < dims && pixels <= kMaxDecodedPixels; ++i)
        pixels *= static_cast<std::uint64_t>(std::max(sizes[i], 0));
      const std::uint64_t bytes = pixels * static_cast<std::uint64_t>(CV_ELEM_SIZE(type));
      if (pixels > kMaxDecodedPixels || bytes > kMaxDecodedBytes) {
        ImageTooLarge e;
        e.rows = static_cast<std::uint64_t>(std::max(sizes[0], 0));
        e.cols = dims >= 2 ? static_cast<std::uint64_t>(std::max(sizes[1], 0)) : 1;
        e.bytes = pixels > kMaxDecodedPixels ? 0 : bytes;
        throw e;
      }
    }
    return base_->allocate(dims, sizes, type, data, step, flags, usage);
  }
  bool allocate(cv::UMatData* u, cv::AccessFlag access, cv::UMatUsageFlags usage) const override {
    return base_->allocate(u, access, usage);
  }
  void deallocate(cv::UMatData* u) const override { base_->deallocate(u); }

 private:
  cv::MatAllocator* base_;
};

// Installed once, while the process is still single-threaded (static initialisation of
// this library, after libopencv_core's), never removed: Mats may outlive any scope.
const bool decode_allocator_installed = [] {
  static CappedDecodeAllocator a(cv::Mat::getStdAllocator());
  cv::Mat::setDefaultAllocator(&a);
  return true;
}();
}  // namespace

DecodeCap::DecodeCap() {
  (void)decode_allocator_installed;
  ++decode_cap_depth;
}
DecodeCap::~DecodeCap() { --decode_cap_depth; }

std::string ImageTooLarge::message() const {
  std::string m = "image too large: declares " + std::to_string(cols) + " x " + std::to_string(rows) + " pixels";
  if (bytes) m += " (" + std::to_string(bytes >> 20) + " MiB decoded)";
  return m + "; the limit is 2^26 pixels and 512 MiB per image";
}

std::string opencv_reason(const cv::Exception& e) {
  if (e.func == "validateInputImageSize")
    return "image too large: its header declares more pixels than OpenCV decodes (2^30)";
  std::string r = "OpenCV: " + (e.err.empty() ? std::string("error ") + std::to_string(e.code) : e.err);
  if (!e.func.empty()) r += " in " + e.func;
  return r;
}

std::string with_chatter(const std::string& what, const std::string& chatter) {
  return chatter.empty() ? what : what + " (" + chatter + ")";
}

void warn_chatter(const std::string& name, const std::string& chatter) {
  if (!chatter.empty()) io::log_warn(name + ": decoded, but " + chatter);
}

cv::Mat decode_mat(const std::vector<std::uint8_t>& bytes, const std::string& name) {
  if (bytes.empty()) throw io::InputError::at(name, "empty file");
  check_png_structure(bytes, name);
  check_jpeg_end(bytes, name);
  if (auto problem = tiff_buffer_problem(bytes)) throw io::InputError::at(name, *problem);  // F11
  if (auto problem = dicom_problem(bytes.data(), bytes.size())) throw io::InputError::at(name, *problem);  // F12
  cv::Mat m;
  if (decode_png_fast(bytes, name, m)) return m;
  const CodecsV1& codec = codecs(name);
  std::string chatter;
  try {
    io::StderrCapture capture;  // libpng/libjpeg/libtiff warnings: folded into our line
    try {
      DecodeCap cap;  // a header declaring a huge image must not allocate it (finding F1)
      m = codec.imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1,
                                 const_cast<std::uint8_t*>(bytes.data())),
                         cv::IMREAD_UNCHANGED);
    } catch (...) {
      chatter = capture.text();
      throw;
    }
    chatter = capture.text();
  } catch (const ImageTooLarge& e) {
    throw io::InputError::at(name, e.message());
  } catch (const cv::Exception& e) {
    const std::string r = opencv_reason(e);
    throw io::InputError::at(name, with_chatter(r.rfind("image too large", 0) == 0 ? r : "cannot decode image: " + r, chatter));
  }
  if (m.empty()) throw io::InputError::at(name, with_chatter("not a readable image (or corrupt)", chatter));
  warn_chatter(name, chatter);
  return m;
}
}  // namespace detail

void write_png(const std::string& path, const GreyImage& img) {
  if (img.bits != 8 && img.bits != 16) throw std::runtime_error(path + ": bits must be 8 or 16");
  const std::size_t n = static_cast<std::size_t>(img.width * img.height);
  if ((img.bits == 8 ? img.u8.size() : img.u16.size()) != n)
    throw std::runtime_error(path + ": image buffer does not match its size");
  // The format follows the name, lossless only: a JPEG would change the pixels the
  // persistence is computed from.
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".png" && ext != ".tif" && ext != ".tiff")
    throw io::InputError::at(path, "cannot write '" + (ext.empty() ? std::string("(no extension)") : ext) +
                                       "' images: the output must be lossless, .png, .tif or .tiff");
  bool ok = false;
  std::vector<std::uint8_t> png;
  try {
    ok = detail::codecs(path, true).imencode(ext, detail::view_of(img), png);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path + ": cannot encode the image: " + e.what());
  }
  if (!ok) throw std::runtime_error(path + ": cannot encode the image");
  io::OutputFile f(path);
  f.write({reinterpret_cast<const char*>(png.data()), png.size()});
  f.commit();
}

}  // namespace forcescape::imaging
