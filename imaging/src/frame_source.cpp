// Readers for frame sequences (folder, glob, multi-page TIFF, video) over OpenCV (TIFF
// stacks and videos through the codecs plugin: codecs.hpp).
#include "forcescape/imaging/frame_source.hpp"

#include <glob.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>

#include "codecs.hpp"
#include "forcescape/common/cancel.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/io/inputs.hpp"
#include "forcescape/io/stderr_capture.hpp"
#include "mat_convert.hpp"
#include "tiff_ifd.hpp"

namespace forcescape::imaging {

namespace fs = std::filesystem;

// ---- channel mixes --------------------------------------------------------------------

ChannelMix ChannelMix::of(Channel c) {
  ChannelMix m;
  m.luminance = c == Channel::luminance;
  if (c == Channel::red) m.red = 1;
  if (c == Channel::green) m.green = 1;
  if (c == Channel::blue) m.blue = 1;
  return m;
}

std::optional<Channel> ChannelMix::single() const {
  if (luminance) return Channel::luminance;
  if (red == 1 && green == 0 && blue == 0) return Channel::red;
  if (red == 0 && green == 1 && blue == 0) return Channel::green;
  if (red == 0 && green == 0 && blue == 1) return Channel::blue;
  return std::nullopt;
}

ChannelMix ChannelMix::parse(const std::string& text) {
  std::string s;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c))) s += static_cast<char>(std::tolower(c));
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("channel '" + text + "': " + why +
                                 " (expected luminance, red, green, blue or a mix like green-red/2)");
  };
  if (s == "luminance" || s == "luma" || s == "grey" || s == "gray") return ChannelMix{};
  ChannelMix m;
  m.luminance = false;
  std::size_t i = 0;
  const auto number = [&](double& out) {
    const char* b = s.data() + i;
    auto [p, ec] = std::from_chars(b, s.data() + s.size(), out);
    if (ec != std::errc() || !std::isfinite(out)) return false;
    i += static_cast<std::size_t>(p - b);
    return true;
  };
  if (s.empty()) throw bad("empty");
  // A lone word that is no channel name ("grn") would otherwise be read as g, then
  // "expected + or - between terms".
  if (std::all_of(s.begin(), s.end(), [](char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0; }) &&
      s != "red" && s != "green" && s != "blue" && s != "r" && s != "g" && s != "b")
    throw bad("unknown channel name");
  while (i < s.size()) {
    double sign = 1;
    if (s[i] == '+' || s[i] == '-') sign = s[i++] == '-' ? -1 : 1;
    else if (i != 0) throw bad("expected + or - between terms");
    double coef = 1;
    if (i < s.size() && (std::isdigit(static_cast<unsigned char>(s[i])) || s[i] == '.')) {
      if (!number(coef)) throw bad("bad number");
      if (i < s.size() && s[i] == '*') ++i;
    }
    double* target = nullptr;
    for (auto [name, ptr] : {std::pair<const char*, double*>{"green", &m.green}, {"red", &m.red},
                             {"blue", &m.blue}, {"g", &m.green}, {"r", &m.red}, {"b", &m.blue}}) {
      const std::size_t n = std::char_traits<char>::length(name);
      if (s.compare(i, n, name) == 0) {
        target = ptr;
        i += n;
        break;
      }
    }
    if (!target) throw bad("unknown channel name");
    if (i < s.size() && s[i] == '/') {
      ++i;
      double div = 0;
      if (!number(div) || div == 0) throw bad("bad divisor");
      coef /= div;
    }
    *target += sign * coef;
  }
  return m;
}

GreyImage read_grey_image(const std::string& path, const ChannelMix& mix) {
  if (auto c = mix.single()) return read_grey_image(path, *c);
  return detail::to_grey_image(
      detail::mix_channels(detail::decode_mat(detail::read_bytes(path), path), mix, path));
}

namespace detail {

cv::Mat mix_channels(const cv::Mat& m, const ChannelMix& mix, const std::string& name) {
  if (auto c = mix.single()) return to_single_channel(m, *c, name);
  if (m.depth() != CV_8U && m.depth() != CV_16U)
    throw io::InputError::at(name, "unsupported pixel depth (only 8- and 16-bit unsigned)");
  if (m.channels() == 1) return m;  // grey: every channel is the same grey
  cv::Mat bgr = m;
  if (m.channels() == 4) cv::cvtColor(m, bgr, cv::COLOR_BGRA2BGR);
  if (bgr.channels() != 3) throw io::InputError::at(name, "unsupported channel count");
  cv::Mat out;
  const cv::Matx13f w(static_cast<float>(mix.blue), static_cast<float>(mix.green),
                      static_cast<float>(mix.red));
  cv::transform(bgr, out, w);  // saturate_cast rounding, as cv2.transform
  return out;
}

}  // namespace detail

// ---- ordering and listing ---------------------------------------------------------------

bool natural_less(std::string_view a, std::string_view b) {
  std::size_t i = 0, j = 0;
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  while (i < a.size() && j < b.size()) {
    if (digit(a[i]) && digit(b[j])) {
      std::size_t i1 = i, j1 = j;
      while (i1 < a.size() && digit(a[i1])) ++i1;
      while (j1 < b.size() && digit(b[j1])) ++j1;
      std::size_t ia = i, jb = j;  // skip leading zeros, compare by length then digits
      while (ia + 1 < i1 && a[ia] == '0') ++ia;
      while (jb + 1 < j1 && b[jb] == '0') ++jb;
      const auto la = i1 - ia, lb = j1 - jb;
      if (la != lb) return la < lb;
      if (int c = a.substr(ia, la).compare(b.substr(jb, lb)); c != 0) return c < 0;
      i = i1;
      j = j1;
    } else {
      if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
      ++i;
      ++j;
    }
  }
  if (a.size() - i != b.size() - j) return a.size() - i < b.size() - j;
  return a < b;  // "f01" vs "f1": a total order all the same
}

namespace {

bool image_extension(const fs::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  static const char* const kExt[] = {".png", ".tif", ".tiff", ".jpg", ".jpeg", ".bmp", ".pgm",
                                     ".ppm", ".pnm", ".pbm", ".webp", ".jp2", ".sr", ".ras"};
  return std::any_of(std::begin(kExt), std::end(kExt), [&](const char* x) { return e == x; });
}

void sort_naturally(std::vector<std::string>& v) {
  std::sort(v.begin(), v.end(), [](const std::string& a, const std::string& b) {
    return natural_less(a, b);
  });
}

std::string base_name(const std::string& path) { return fs::path(path).filename().string(); }

std::string frame_error(const std::string& file, std::int64_t i, const std::string& what) {
  return file + ": frame " + std::to_string(i) + ": " + what;
}

// One bit depth per series (issue 14.1). An 8-bit and a 16-bit frame of one recording
// have no common scale we could know (x257, >>8 and a 12-bit sensor in 16-bit words are
// all in use): a threshold of 90 or a total persistence would mean different things on
// the two. So a frame whose depth differs from the series' is refused, naming both. The
// series' depth is that of its first readable frame, found once (frames are read in
// parallel and in any order: whichever thread comes first probes frames 0, 1, ... until
// one decodes), so the answer does not depend on the order of reads.
class DepthCheck {
 public:
  template <class Decode>
  void check(std::int64_t i, int bits, std::int64_t size, const Decode& decode,
             const std::string& file, const std::function<std::string(std::int64_t)>& name) {
    std::call_once(once_, [&] {
      for (std::int64_t j = 0; j < size && j <= i; ++j) {
        if (j == i) {
          ref_ = j, bits_ = bits;
          return;
        }
        try {
          bits_ = decode(j).bits;
          ref_ = j;
          return;
        } catch (const std::exception&) {
        }
      }
    });
    if (bits_ == 0 || bits == bits_ || i == ref_) return;
    const std::string ref_name = name(ref_);
    throw io::InputError(frame_error(
        file, i,
        std::to_string(bits) + "-bit, but the series is " + std::to_string(bits_) + "-bit (frame " +
            std::to_string(ref_) + (ref_name == base_name(file) ? "" : ", " + ref_name) +
            "): mixed bit depths in one series are refused; convert the frames to one depth first"));
  }

 private:
  std::once_flag once_;
  std::int64_t ref_ = -1;
  int bits_ = 0;
};

}  // namespace

bool is_glob(const std::string& spec) {
  return spec.find_first_of("*?[") != std::string::npos;
}

std::vector<std::string> list_frame_folder(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw io::InputError::at(dir, io::cannot_open_reason(dir, "no such folder"));
  if (!fs::is_directory(dir, ec)) throw io::InputError::at(dir, "not a folder");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    if (!image_extension(e.path())) continue;
    const std::string path = (fs::path(dir) / name).string();
    // A frame's link to a file that is gone is a missing frame, not a file to skip (and
    // its failed stat used to end the listing as "cannot list the folder").
    if (io::is_dangling_symlink(path))
      throw io::InputError::at(path, io::cannot_open_reason(path, "") + "; the folder's frames would be renumbered");
    std::error_code fe;
    if (!e.is_regular_file(fe)) continue;
    files.push_back(path);
  }
  if (ec) throw io::InputError::at(dir, "cannot list the folder: " + ec.message());
  if (files.empty()) throw io::InputError::at(dir, "folder holds no image files");
  std::sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
    return natural_less(base_name(a), base_name(b));
  });
  return files;
}

std::vector<std::string> expand_glob(const std::string& pattern) {
  glob_t g{};
  const int rc = ::glob(pattern.c_str(), 0, nullptr, &g);
  std::vector<std::string> files;
  if (rc == 0)
    for (std::size_t i = 0; i < g.gl_pathc; ++i) {
      std::error_code ec;
      if (io::is_dangling_symlink(g.gl_pathv[i])) {
        const std::string path = g.gl_pathv[i];
        ::globfree(&g);
        throw io::InputError::at(path, io::cannot_open_reason(path, "") + "; the frames would be renumbered");
      }
      if (fs::is_regular_file(g.gl_pathv[i], ec)) files.emplace_back(g.gl_pathv[i]);
    }
  ::globfree(&g);
  if (files.empty()) throw io::InputError::at(pattern, "no files match this pattern");
  sort_naturally(files);
  return files;
}

// ---- bit depth from the header -----------------------------------------------------------

namespace {

using detail::read_at;  // the TIFF byte readers: tiff_ifd.hpp
using detail::tiff_u16;
using detail::tiff_u32;

// First IFD's BitsPerSample (tag 258; 1 when absent, as TIFF 6.0 says) and SampleFormat
// (339): 8 for 1..8-bit unsigned, 16 for 16-bit unsigned, 0 otherwise (OpenCV's reader
// or ours refuses those when the frame is decoded). Classic TIFF only (BigTIFF: 0).
int tiff_bits(std::ifstream& in, bool le) {
  unsigned char b[12];
  if (!read_at(in, 4, b, 4)) return 0;
  const std::uint64_t ifd = tiff_u32(b, le);
  if (!read_at(in, ifd, b, 2)) return 0;
  const std::uint32_t n = tiff_u16(b, le);
  std::uint32_t bits = 1, format = 1;
  for (std::uint32_t e = 0; e < n; ++e) {
    if (!read_at(in, ifd + 2 + 12ull * e, b, 12)) return 0;
    const std::uint32_t tag = tiff_u16(b, le), type = tiff_u16(b + 2, le), count = tiff_u32(b + 4, le);
    if (tag != 258 && tag != 339) continue;
    if (type != 3 || count == 0) return 0;  // SHORT values, as the specification has them
    std::uint32_t v = tiff_u16(b + 8, le);  // the first sample's (inline when count <= 2)
    if (count > 2) {
      unsigned char o[2];
      if (!read_at(in, tiff_u32(b + 8, le), o, 2)) return 0;
      v = tiff_u16(o, le);
    }
    (tag == 258 ? bits : format) = v;
  }
  if (format != 1) return 0;
  return bits >= 1 && bits <= 8 ? 8 : bits == 16 ? 16 : 0;
}

// Netpbm P1..P6: P1/P4 are 1-bit (8 when decoded); the others 16-bit when maxval > 255.
int pnm_bits(const unsigned char* h, std::size_t n) {
  const char kind = static_cast<char>(h[1]);
  if (kind == '1' || kind == '4') return 8;
  std::size_t i = 2;
  std::uint64_t values[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    while (i < n && (std::isspace(h[i]) || h[i] == '#')) {
      if (h[i] == '#')
        while (i < n && h[i] != '\n') ++i;
      else
        ++i;
    }
    if (i >= n || !std::isdigit(h[i])) return 0;
    for (; i < n && std::isdigit(h[i]); ++i) values[k] = std::min<std::uint64_t>(values[k] * 10 + (h[i] - '0'), 1u << 30);
    if (i >= n) return 0;
  }
  return values[2] == 0 ? 0 : values[2] <= 255 ? 8 : values[2] <= 65535 ? 16 : 0;
}

}  // namespace

int header_bit_depth(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return 0;
  unsigned char h[512];
  in.read(reinterpret_cast<char*>(h), sizeof h);
  const auto n = static_cast<std::size_t>(in.gcount());
  if (n >= 26 && std::memcmp(h, "\x89PNG\r\n\x1a\n", 8) == 0 && std::memcmp(h + 12, "IHDR", 4) == 0)
    return h[24] == 16 ? 16 : (h[24] >= 1 && h[24] <= 8 ? 8 : 0);
  if (n >= 8 && (std::memcmp(h, "II*\0", 4) == 0 || std::memcmp(h, "MM\0*", 4) == 0))
    return tiff_bits(in, h[0] == 'I');
  if (n >= 3 && h[0] == 'P' && h[1] >= '1' && h[1] <= '6' && std::isspace(h[2])) return pnm_bits(h, n);
  if (n >= 3 && h[0] == 0xFF && h[1] == 0xD8 && h[2] == 0xFF) return 8;  // JPEG (8-bit libjpeg)
  if (n >= 2 && h[0] == 'B' && h[1] == 'M') return 8;
  if (n >= 12 && std::memcmp(h, "RIFF", 4) == 0 && std::memcmp(h + 8, "WEBP", 4) == 0) return 8;
  if (n >= 4 && std::memcmp(h, "\x59\xa6\x6a\x95", 4) == 0) return 8;  // Sun raster
  return 0;
}

void check_one_bit_depth(const std::vector<std::string>& files, const std::vector<std::int64_t>& selected) {
  std::int64_t ref = -1;
  int ref_bits = 0;
  for (std::size_t k = 0; k < selected.size(); ++k) {
    if (k % 64 == 0) common::poll_cancel();
    const std::int64_t i = selected[k];
    if (i < 0 || i >= static_cast<std::int64_t>(files.size())) continue;
    const std::string& f = files[static_cast<std::size_t>(i)];
    int bits = header_bit_depth(f);
    if (bits == 0) {
      try {  // a format whose header we do not read: decoded (a bad frame is the run's to refuse)
        bits = read_grey_image(f, Channel::luminance).bits;
      } catch (const io::InputError&) {
        continue;
      }
    }
    if (ref < 0) {
      ref = i, ref_bits = bits;
      continue;
    }
    if (bits != ref_bits)
      throw io::InputError(frame_error(
          f, i,
          std::to_string(bits) + "-bit, but the series is " + std::to_string(ref_bits) + "-bit (frame " +
              std::to_string(ref) + ", " + base_name(files[static_cast<std::size_t>(ref)]) +
              "): mixed bit depths in one series are refused; convert the frames to one depth first"));
  }
}

// ---- sources ----------------------------------------------------------------------------

namespace {

class FileListSource final : public FrameSource {
 public:
  FileListSource(std::vector<std::string> files, ChannelMix mix, std::string desc)
      : files_(std::move(files)), mix_(mix), desc_(std::move(desc)) {}
  std::int64_t size() const override { return static_cast<std::int64_t>(files_.size()); }
  bool random_access() const override { return true; }
  std::string name(std::int64_t i) const override { return base_name(files_.at(i)); }
  std::string path(std::int64_t i) const override { return files_.at(i); }
  std::optional<GreyImage> read(std::int64_t i) override {
    if (i < 0 || i >= size()) return std::nullopt;
    const std::string& f = files_[static_cast<std::size_t>(i)];
    GreyImage img = decode(i);
    depth_.check(i, img.bits, size(), [this](std::int64_t j) { return decode(j); }, f,
                 [this](std::int64_t j) { return name(j); });
    return img;
  }
  std::string description() const override { return desc_; }

 private:
  GreyImage decode(std::int64_t i) const {
    const std::string& f = files_[static_cast<std::size_t>(i)];
    try {
      return read_grey_image(f, mix_);
    } catch (const io::InputError& e) {
      // Re-label: "<file>: frame i: <what>".
      std::string what = e.what();
      const std::string prefix = f + ": ";
      if (what.rfind(prefix, 0) == 0) what = what.substr(prefix.size());
      throw io::InputError(frame_error(f, i, what));
    }
  }
  std::vector<std::string> files_;
  ChannelMix mix_;
  std::string desc_;
  DepthCheck depth_;
};

class TiffStackSource final : public FrameSource {
 public:
  TiffStackSource(std::string path, ChannelMix mix) : path_(std::move(path)), mix_(mix) {
    std::error_code ec;
    if (!fs::exists(path_, ec)) throw io::InputError::at(path_, io::cannot_open_reason(path_, "no such file"));
    {
      std::uint8_t head[132] = {};
      std::ifstream f(path_, std::ios::binary);
      f.read(reinterpret_cast<char*>(head), sizeof head);
      if (auto problem = detail::dicom_problem(head, static_cast<std::size_t>(f.gcount())))  // F12
        throw io::InputError::at(path_, *problem);
    }
    const detail::CodecsV1& codec = detail::codecs(path_);
    std::string chatter;
    try {
      io::StderrCapture capture;  // libtiff's warnings: folded into our line
      try {
        pages_ = static_cast<std::int64_t>(codec.imcount(path_, cv::IMREAD_UNCHANGED));
      } catch (...) {
        chatter = capture.text();
        throw;
      }
      chatter = capture.text();
    } catch (const cv::Exception& e) {
      throw io::InputError::at(path_, detail::with_chatter("not a readable TIFF: " + detail::opencv_reason(e), chatter));
    }
    if (pages_ <= 0) throw io::InputError::at(path_, detail::with_chatter("not a readable TIFF (no pages)", chatter));
    detail::warn_chatter(path_, chatter);
    page_problems_ = detail::tiff_file_buffer_problems(path_, pages_);  // F11, read once
  }
  std::int64_t size() const override { return pages_; }
  bool random_access() const override { return true; }
  std::string name(std::int64_t) const override { return base_name(path_); }
  std::string path(std::int64_t) const override { return path_; }
  std::optional<GreyImage> read(std::int64_t i) override {
    if (i < 0 || i >= pages_) return std::nullopt;
    GreyImage img = decode(i);
    depth_.check(i, img.bits, pages_, [this](std::int64_t j) { return decode(j); }, path_,
                 [this](std::int64_t j) { return name(j); });
    return img;
  }
  std::string description() const override { return "multi-page TIFF " + path_; }

 private:
  GreyImage decode(std::int64_t i) const {
    if (static_cast<std::size_t>(i) < page_problems_.size() && page_problems_[static_cast<std::size_t>(i)])
      throw io::InputError(frame_error(path_, i, *page_problems_[static_cast<std::size_t>(i)]));
    std::vector<cv::Mat> mats;
    bool ok = false;
    std::string chatter;
    try {
      io::StderrCapture capture;
      try {
        detail::DecodeCap cap;  // a page declaring a huge image must not allocate it (F1)
        ok = detail::codecs(path_).imreadmulti(path_, mats, static_cast<int>(i), 1, cv::IMREAD_UNCHANGED);
      } catch (...) {
        chatter = capture.text();
        throw;
      }
      chatter = capture.text();
    } catch (const detail::ImageTooLarge& e) {
      throw io::InputError(frame_error(path_, i, e.message()));
    } catch (const cv::Exception& e) {
      const std::string r = detail::opencv_reason(e);
      throw io::InputError(frame_error(
          path_, i, detail::with_chatter(r.rfind("image too large", 0) == 0 ? r : "cannot decode page: " + r, chatter)));
    }
    if (!ok || mats.empty() || mats[0].empty())
      throw io::InputError(frame_error(path_, i, detail::with_chatter("cannot decode page", chatter)));
    detail::warn_chatter(path_ + ": frame " + std::to_string(i), chatter);
    // A page of a depth or channel count we do not read names its frame (issue 14.5).
    const std::string page = path_ + ": frame " + std::to_string(i);
    return detail::to_grey_image(detail::mix_channels(mats[0], mix_, page));
  }
  std::string path_;
  ChannelMix mix_;
  std::int64_t pages_ = 0;
  std::vector<std::optional<std::string>> page_problems_;  // a page's strip buffer too large (F11)
  DepthCheck depth_;
};

// A video is read in order through OpenCV's videoio (FFmpeg first). A damaged video
// must not shrink silently (issue 14.3): FFmpeg skips a chunk it cannot parse and goes
// on with the next one, so a file with 2,000 zeroed bytes gave 28 rows for 30 frames,
// one frame decoded wrong and every later frame renumbered, exit 0. Two checks catch it:
//  - a frame during whose read the decoder wrote an error (OpenCV runs FFmpeg at
//    AV_LOG_ERROR, so anything it says is an error) is damaged: refused naming it, or
//    skipped with --skip-bad;
//  - the container declares its frame count (CAP_PROP_FRAME_COUNT: AVI and MP4/MOV
//    headers; duration x rate otherwise): a video that ends before it has lost frames,
//    refused at the first missing frame (or said, with --skip-bad).
// FFmpeg's timestamps do not help here: the AVI demuxer numbers the packets it finds,
// so the frames after a lost chunk come with the lost frames' times.
class VideoSource final : public FrameSource {
 public:
  VideoSource(std::string path, ChannelMix mix) : path_(std::move(path)), mix_(mix) { open(); }
  std::int64_t size() const override { return -1; }
  bool random_access() const override { return false; }
  std::string name(std::int64_t) const override { return base_name(path_); }
  std::string path(std::int64_t) const override { return path_; }
  std::optional<GreyImage> read(std::int64_t i) override {
    if (ended_ && i >= next_ - 1) return std::nullopt;  // past the end, as often as asked
    if (i != next_)
      throw std::logic_error("video frames must be read in order (" + path_ + ")");
    cv::Mat m;
    std::string chatter;
    bool got = false;
    {
      io::StderrCapture capture;  // ffmpeg's decoder errors: one line of ours
      got = cap_.codec->video_read(cap_.cap, m) && !m.empty();
      chatter = without_addresses(capture.text());
    }
    // The frame is consumed whatever happens next: after a bad frame the caller may go
    // on (--skip-bad) with frame i + 1.
    ++next_;
    if (!got) {
      ended_ = true;
      const std::string declared =
          declared_ > i ? "its container declares " + std::to_string(declared_) + " frames, " +
                              std::to_string(i) + " could be read"
                        : "";
      if (!chatter.empty())
        throw io::InputError(frame_error(path_, i, "cannot decode the frame (" + chatter + ")" +
                                                       (declared.empty() ? "" : "; " + declared) + threads_note_));
      if (!declared.empty())
        throw io::InputError(frame_error(
            path_, i,
            "missing: the video ends here, but " + declared + " (" + std::to_string(declared_ - i) +
                " damaged or cut off; frames after a lost one are numbered as read)"));
      return std::nullopt;
    }
    if (!chatter.empty())
      throw io::InputError(frame_error(path_, i, "damaged: the decoder reported: " + chatter + threads_note_));
    return detail::to_grey_image(detail::mix_channels(m, mix_, path_ + ": frame " + std::to_string(i)));
  }
  void rewind() override { open(); }
  std::string description() const override { return "video " + path_; }

 private:
  void open() {
    if (cap_.cap) cap_.codec->video_release(cap_.cap);
    next_ = 0;
    ended_ = false;
    std::error_code ec;
    if (!fs::exists(path_, ec)) throw io::InputError::at(path_, io::cannot_open_reason(path_, "no such file"));
    if (!cap_.cap) {
      cap_.codec = &detail::codecs(path_);
      cap_.cap = cap_.codec->video_new();
    }
    // OpenCV logs every backend it tries on failure; one clear error is ours to give.
    const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    // Only the file backends: CAP_ANY would also probe cameras (libusb) and image-sequence
    // patterns for a file that is not a video.
    bool ok = false;
    {
      io::StderrCapture capture;  // ffmpeg's probing lines: ours is the one error below
      for (int api : {cv::CAP_FFMPEG, cv::CAP_OPENCV_MJPEG})
        if (!ok) ok = cap_.codec->video_open(cap_.cap, path_, api);
    }
    cv::utils::logging::setLogLevel(level);
    if (!ok)
      throw io::InputError::at(path_, "not an image folder, glob, TIFF or readable video");
    const double n = cap_.codec->video_get(cap_.cap, cv::CAP_PROP_FRAME_COUNT);
    declared_ = std::isfinite(n) && n > 0 && n < 9e15 ? static_cast<std::int64_t>(n) : -1;
    threads_note_ = threads_note(cap_.codec->video_get(cap_.cap, cv::CAP_PROP_FOURCC));
  }
  // FFmpeg decodes most codecs on several threads (frame threading: MPEG-4 part 2, H.264,
  // HEVC, VP8/9, ...), so the decoder's line may come while a neighbouring frame is read;
  // OpenCV 4.6 sets the thread count itself, and OPENCV_FFMPEG_CAPTURE_OPTIONS goes to the
  // demuxer, not the decoder ("threads;1" measured: the frame named still varies, issue
  // 14, docs/imaging.md). MJPEG is decoded on one thread: its frame is exact. The line says
  // which it is.
  static std::string threads_note(double fourcc) {
    if (!std::isfinite(fourcc) || fourcc <= 0 || fourcc >= 4294967296.0) return "";
    const auto v = static_cast<std::uint32_t>(fourcc);
    std::string cc;
    for (int k = 0; k < 4; ++k) {
      const char c = static_cast<char>((v >> (8 * k)) & 0xff);
      cc += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
    }
    std::string up = cc;
    for (char& c : up) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (up == "MJPG") return "";
    return " (this frame or a neighbour: the decoder of '" + cc + "' runs on several threads)";
  }
  // "[mjpeg @ 0x5558616f3b80] overread 8" -> "[mjpeg] overread 8": the same message
  // for the same file at every run.
  static std::string without_addresses(std::string s) {
    for (std::size_t p = s.find(" @ 0x"); p != std::string::npos; p = s.find(" @ 0x", p)) {
      std::size_t e = p + 5;
      while (e < s.size() && std::isxdigit(static_cast<unsigned char>(s[e]))) ++e;
      s.erase(p, e - p);
    }
    return s;
  }
  // A cv::VideoCapture in the plugin, deleted with the source (also when open() throws
  // from the constructor).
  struct Capture {
    const detail::CodecsV1* codec = nullptr;
    void* cap = nullptr;
    Capture() = default;
    Capture(const Capture&) = delete;
    Capture& operator=(const Capture&) = delete;
    ~Capture() {
      if (cap) codec->video_delete(cap);
    }
  };
  std::string path_;
  ChannelMix mix_;
  Capture cap_;
  std::int64_t next_ = 0;
  bool ended_ = false;          // read() returned the end, or failed at it
  std::int64_t declared_ = -1;  // the container's frame count, -1 if it has none
  std::string threads_note_;    // said after a decoder's line when the frame may be a neighbour
};

}  // namespace

std::unique_ptr<FrameSource> open_file_list(std::vector<std::string> files, const ChannelMix& mix,
                                            std::string description) {
  return std::make_unique<FileListSource>(std::move(files), mix, std::move(description));
}

std::unique_ptr<FrameSource> open_tiff_stack(const std::string& path, const ChannelMix& mix) {
  return std::make_unique<TiffStackSource>(path, mix);
}

std::unique_ptr<FrameSource> open_video(const std::string& path, const ChannelMix& mix) {
  return std::make_unique<VideoSource>(path, mix);
}

std::unique_ptr<FrameSource> open_frames(const std::string& spec, const ChannelMix& mix) {
  std::error_code ec;
  if (fs::is_directory(spec, ec)) return open_file_list(list_frame_folder(spec), mix, "folder " + spec);
  if (fs::is_regular_file(spec, ec)) {
    std::string e = fs::path(spec).extension().string();
    for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (e == ".tif" || e == ".tiff") return open_tiff_stack(spec, mix);
    if (image_extension(spec)) return open_file_list({spec}, mix, "file " + spec);
    return open_video(spec, mix);
  }
  if (is_glob(spec) && !io::is_dangling_symlink(spec)) return open_file_list(expand_glob(spec), mix, "glob " + spec);
  throw io::InputError::at(spec, io::cannot_open_reason(spec, "no such folder or file"));
}

// ---- frame times ------------------------------------------------------------------------

FrameTimes FrameTimes::from_rate(double hz) {
  if (!(hz > 0) || !std::isfinite(hz)) throw std::invalid_argument("frame rate must be > 0");
  FrameTimes t;
  t.rate_ = hz;
  return t;
}

FrameTimes FrameTimes::from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw io::InputError::at(path, io::cannot_open_reason(path, "cannot open timestamps file"));
  FrameTimes t;
  t.file_ = path;
  std::string line;
  std::int64_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::size_t b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos || line[b] == '#') continue;
    std::size_t e = line.find_first_of(", \t\r", b);
    std::string tok = line.substr(b, e == std::string::npos ? std::string::npos : e - b);
    double v = 0;
    auto [p, err] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (err != std::errc() || p != tok.data() + tok.size() || !std::isfinite(v)) {
      if (t.times_.empty() && lineno == 1) continue;  // a header
      throw io::InputError::at(path, lineno, "'" + tok + "' is not a finite time");
    }
    t.times_.push_back(v);
  }
  if (t.times_.empty()) throw io::InputError::at(path, "no timestamps");
  return t;
}

double FrameTimes::at(std::int64_t i) const {
  if (rate_ > 0) return static_cast<double>(i) / rate_;
  if (i < 0 || i >= static_cast<std::int64_t>(times_.size()))
    throw io::InputError::at(file_, "has " + std::to_string(times_.size()) +
                                        " timestamps, frame " + std::to_string(i) + " needs more");
  return times_[static_cast<std::size_t>(i)];
}

std::int64_t FrameTimes::count() const {
  return rate_ > 0 ? -1 : static_cast<std::int64_t>(times_.size());
}

}  // namespace forcescape::imaging
