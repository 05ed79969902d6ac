// Reading TIFF directories for the strip and tile sizes, and spotting DICOM files, before
// OpenCV sees a file (see tiff_ifd.hpp).
#include "tiff_ifd.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "mat_convert.hpp"

namespace forcescape::imaging::detail {
namespace {

struct Ifd {
  std::uint64_t width = 0, height = 0, rows_per_strip = 0, tile_width = 0, tile_length = 0;
  bool tiled = false;
  std::uint64_t next = 0;  // offset of the next directory, 0 at the last
};

// One directory at `at` (byte order `le`); false when it cannot be read.
bool read_ifd(const TiffRead& read, std::uint64_t size, bool le, std::uint64_t at, Ifd& d) {
  auto u16 = [le](const std::uint8_t* p) {
    return static_cast<std::uint32_t>(le ? p[0] | p[1] << 8 : p[0] << 8 | p[1]);
  };
  auto u32 = [le](const std::uint8_t* p) {
    return le ? std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24
              : std::uint32_t(p[3]) | std::uint32_t(p[2]) << 8 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[0]) << 24;
  };
  std::uint8_t head[2];
  if (at < 8 || at + 2 > size || !read(at, 2, head)) return false;
  const std::uint32_t n = u16(head);
  if (at + 2 + 12 * std::uint64_t(n) + 4 > size) return false;
  std::vector<std::uint8_t> e(12 * std::size_t(n) + 4);
  if (!read(at + 2, e.size(), e.data())) return false;
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::uint8_t* p = e.data() + 12 * std::size_t(k);
    const std::uint32_t tag = u16(p), type = u16(p + 2), count = u32(p + 4);
    if (count != 1 || (type != 3 && type != 4)) continue;  // SHORT or LONG, one value
    const std::uint64_t v = type == 3 ? u16(p + 8) : u32(p + 8);
    switch (tag) {
      case 256: d.width = v; break;
      case 257: d.height = v; break;
      case 278: d.rows_per_strip = v; break;
      case 322: d.tile_width = v, d.tiled = true; break;
      case 323: d.tile_length = v, d.tiled = true; break;
      default: break;
    }
  }
  d.next = u32(e.data() + 12 * std::size_t(n));
  return true;
}

// The decoder's buffer for the directory, as OpenCV sizes it (8-bit path: 4 bytes a pixel).
std::optional<std::string> problem_of(const Ifd& d) {
  if (d.width == 0 || d.height == 0) return std::nullopt;  // the decoder's own error
  std::uint64_t w = d.width, h = d.rows_per_strip;
  if (d.tiled) {
    w = d.tile_width ? d.tile_width : d.width;
    h = d.tile_length;
  }
  if (h == 0 || (!d.tiled && h == 0xFFFFFFFFu)) h = d.height;  // one strip
  if (h <= kMaxDecodedBytes / 4 / w) return std::nullopt;  // w * h * 4 <= 512 MiB (no product: it can overflow)
  return "damaged TIFF: declares " + std::to_string(d.width) + " x " + std::to_string(d.height) + " pixels in " +
         (d.tiled ? "tiles of " + std::to_string(w) + " x " + std::to_string(h) + " pixels"
                  : "strips of " + std::to_string(h) + " rows") +
         " (OpenCV would allocate " + std::to_string(w) + " x " + std::to_string(h) +
         " x 4 bytes to decode them; the limit is 512 MiB)";
}

bool header(const TiffRead& read, std::uint64_t size, bool& le, std::uint64_t& first) {
  std::uint8_t h[8];
  if (size < 8 || !read(0, 8, h)) return false;
  if (h[0] == 'I' && h[1] == 'I' && h[2] == 42 && h[3] == 0) le = true;
  else if (h[0] == 'M' && h[1] == 'M' && h[2] == 0 && h[3] == 42) le = false;
  else return false;  // not classic TIFF (BigTIFF: 43)
  first = le ? std::uint64_t(h[4]) | std::uint64_t(h[5]) << 8 | std::uint64_t(h[6]) << 16 | std::uint64_t(h[7]) << 24
             : std::uint64_t(h[7]) | std::uint64_t(h[6]) << 8 | std::uint64_t(h[5]) << 16 | std::uint64_t(h[4]) << 24;
  return true;
}

}  // namespace

std::optional<std::string> tiff_page_buffer_problem(const TiffRead& read, std::uint64_t file_size, int page) {
  bool le = true;
  std::uint64_t at = 0;
  if (!header(read, file_size, le, at)) return std::nullopt;
  for (int k = 0; k <= page; ++k) {
    Ifd d;
    if (!read_ifd(read, file_size, le, at, d)) return std::nullopt;
    if (k == page) return problem_of(d);
    at = d.next;
  }
  return std::nullopt;
}

std::optional<std::string> tiff_buffer_problem(const std::vector<std::uint8_t>& bytes) {
  const TiffRead read = [&bytes](std::uint64_t off, std::size_t n, std::uint8_t* out) {
    if (off > bytes.size() || n > bytes.size() - off) return false;
    std::memcpy(out, bytes.data() + off, n);
    return true;
  };
  return tiff_page_buffer_problem(read, bytes.size(), 0);
}

std::vector<std::optional<std::string>> tiff_file_buffer_problems(const std::string& path, std::int64_t pages) {
  std::vector<std::optional<std::string>> out(static_cast<std::size_t>(std::max<std::int64_t>(pages, 0)));
  std::ifstream f(path, std::ios::binary);
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!f || ec) return out;
  const TiffRead read = [&f](std::uint64_t off, std::size_t n, std::uint8_t* buf) {
    f.clear();
    f.seekg(static_cast<std::streamoff>(off));
    f.read(reinterpret_cast<char*>(buf), static_cast<std::streamsize>(n));
    return static_cast<std::size_t>(f.gcount()) == n;
  };
  bool le = true;
  std::uint64_t at = 0;
  if (!header(read, size, le, at)) return out;
  for (std::size_t k = 0; k < out.size(); ++k) {
    Ifd d;
    if (!read_ifd(read, size, le, at, d)) break;
    out[k] = problem_of(d);
    at = d.next;
    if (at == 0) break;
  }
  return out;
}

std::optional<std::string> dicom_problem(const std::uint8_t* data, std::size_t size) {
  if (size < 132 || std::memcmp(data + 128, "DICM", 4) != 0) return std::nullopt;
  return std::string("a DICOM file: not read (OpenCV's DICOM decoder aborts the process on a damaged one); "
                     "convert it to PNG or TIFF");
}

}  // namespace forcescape::imaging::detail
