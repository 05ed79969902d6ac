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
// read(offset, n, out) -> false past the end of the file.
template <class Read>
bool read_ifd(Read& read, std::uint64_t size, bool le, std::uint64_t at, Ifd& d) {
  unsigned char head[2];
  if (at < 8 || at + 2 > size || !read(at, 2, head)) return false;
  const std::uint32_t n = tiff_u16(head, le);
  if (at + 2 + 12 * std::uint64_t(n) + 4 > size) return false;
  std::vector<unsigned char> e(12 * std::size_t(n) + 4);
  if (!read(at + 2, e.size(), e.data())) return false;
  for (std::uint32_t k = 0; k < n; ++k) {
    const unsigned char* p = e.data() + 12 * std::size_t(k);
    const std::uint32_t tag = tiff_u16(p, le), type = tiff_u16(p + 2, le), count = tiff_u32(p + 4, le);
    if (count != 1 || (type != 3 && type != 4)) continue;  // SHORT or LONG, one value
    const std::uint64_t v = type == 3 ? tiff_u16(p + 8, le) : tiff_u32(p + 8, le);
    switch (tag) {
      case 256: d.width = v; break;
      case 257: d.height = v; break;
      case 278: d.rows_per_strip = v; break;
      case 322: d.tile_width = v, d.tiled = true; break;
      case 323: d.tile_length = v, d.tiled = true; break;
      default: break;
    }
  }
  d.next = tiff_u32(e.data() + 12 * std::size_t(n), le);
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

// The problems of the first `pages` directories (fewer when the chain ends or breaks).
template <class Read>
std::vector<std::optional<std::string>> walk(Read&& read, std::uint64_t size, std::size_t pages) {
  std::vector<std::optional<std::string>> out;
  unsigned char h[8];
  if (size < 8 || !read(0, 8, h)) return out;
  bool le = true;
  if (h[0] == 'I' && h[1] == 'I' && h[2] == 42 && h[3] == 0) le = true;
  else if (h[0] == 'M' && h[1] == 'M' && h[2] == 0 && h[3] == 42) le = false;
  else return out;  // not classic TIFF (BigTIFF: 43)
  for (std::uint64_t at = tiff_u32(h + 4, le); out.size() < pages;) {
    Ifd d;
    if (!read_ifd(read, size, le, at, d)) break;
    out.push_back(problem_of(d));
    if ((at = d.next) == 0) break;
  }
  return out;
}

}  // namespace

std::optional<std::string> tiff_buffer_problem(const std::vector<std::uint8_t>& bytes) {
  auto read = [&bytes](std::uint64_t off, std::size_t n, unsigned char* out) {
    if (off > bytes.size() || n > bytes.size() - off) return false;
    std::memcpy(out, bytes.data() + off, n);
    return true;
  };
  auto problems = walk(read, bytes.size(), 1);
  return problems.empty() ? std::nullopt : problems.front();
}

std::vector<std::optional<std::string>> tiff_file_buffer_problems(const std::string& path, std::int64_t pages) {
  const auto n = static_cast<std::size_t>(std::max<std::int64_t>(pages, 0));
  std::ifstream f(path, std::ios::binary);
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  std::vector<std::optional<std::string>> out;
  if (f && !ec)
    out = walk([&f](std::uint64_t off, std::size_t k, unsigned char* buf) { return read_at(f, off, buf, k); }, size, n);
  out.resize(n);
  return out;
}

std::optional<std::string> dicom_problem(const std::uint8_t* data, std::size_t size) {
  if (size < 132 || std::memcmp(data + 128, "DICM", 4) != 0) return std::nullopt;
  return std::string("a DICOM file: not read (OpenCV's DICOM decoder aborts the process on a damaged one); "
                     "convert it to PNG or TIFF");
}

}  // namespace forcescape::imaging::detail
