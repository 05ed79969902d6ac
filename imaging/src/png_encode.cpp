#include "forcescape/imaging/png_encode.hpp"

#include <zlib.h>

#include <algorithm>
#include <new>
#include <stdexcept>
#include <vector>

#ifdef FORCESCAPE_HAVE_LIBDEFLATE
#include <libdeflate.h>
#endif

namespace forcescape::imaging {
namespace {

void put32(std::string& o, std::uint32_t v) {
  for (int k = 3; k >= 0; --k) o.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
}

void chunk(std::string& png, const char* type, const std::uint8_t* data, std::size_t n) {
  put32(png, static_cast<std::uint32_t>(n));
  const std::size_t at = png.size();
  png.append(type, 4);
  if (n) png.append(reinterpret_cast<const char*>(data), n);
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32(crc, reinterpret_cast<const Bytef*>(png.data() + at), static_cast<uInt>(n + 4));
  put32(png, static_cast<std::uint32_t>(crc));
}

std::vector<std::uint8_t> deflate_level1(const std::vector<std::uint8_t>& raw) {
#ifdef FORCESCAPE_HAVE_LIBDEFLATE
  libdeflate_compressor* c = libdeflate_alloc_compressor(1);
  if (!c) throw std::bad_alloc();
  std::vector<std::uint8_t> z(libdeflate_zlib_compress_bound(c, raw.size()));
  const std::size_t zn = libdeflate_zlib_compress(c, raw.data(), raw.size(), z.data(), z.size());
  libdeflate_free_compressor(c);
  if (zn == 0) throw std::runtime_error("encode_png: deflate failed");
  z.resize(zn);
#else
  uLongf zn = compressBound(static_cast<uLong>(raw.size()));
  std::vector<std::uint8_t> z(zn);
  if (compress2(z.data(), &zn, raw.data(), static_cast<uLong>(raw.size()), 1) != Z_OK)
    throw std::runtime_error("encode_png: deflate failed");
  z.resize(zn);
#endif
  return z;
}

// raw: height rows of 1 + stride bytes, the filter byte first (set here).
std::string finish(std::vector<std::uint8_t>& raw, std::size_t stride, std::int64_t width, std::int64_t height,
                   int bits, int colour_type) {
  const std::size_t h = static_cast<std::size_t>(height);
  // Up: each byte minus the byte above it (mod 256), bottom row first so that the row
  // above is still unfiltered; row 0's "above" is zeros (its bytes as they are).
  for (std::size_t y = 0; y < h; ++y) raw[y * (stride + 1)] = 2;
  for (std::size_t y = h; y-- > 1;) {
    std::uint8_t* row = raw.data() + y * (stride + 1) + 1;
    const std::uint8_t* above = row - (stride + 1);
    for (std::size_t k = 0; k < stride; ++k) row[k] = static_cast<std::uint8_t>(row[k] - above[k]);
  }
  const std::vector<std::uint8_t> z = deflate_level1(raw);
  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::uint8_t ihdr[13] = {0};
  for (int k = 0; k < 4; ++k) {
    ihdr[k] = static_cast<std::uint8_t>((static_cast<std::uint32_t>(width) >> (8 * (3 - k))) & 0xff);
    ihdr[4 + k] = static_cast<std::uint8_t>((static_cast<std::uint32_t>(height) >> (8 * (3 - k))) & 0xff);
  }
  ihdr[8] = static_cast<std::uint8_t>(bits);
  ihdr[9] = static_cast<std::uint8_t>(colour_type);  // compression, filter, interlace: 0
  chunk(png, "IHDR", ihdr, sizeof ihdr);
  constexpr std::size_t kChunk = std::size_t{1} << 30;  // PNG chunks hold < 2^31 bytes
  for (std::size_t at = 0; at < z.size(); at += kChunk) chunk(png, "IDAT", z.data() + at, std::min(kChunk, z.size() - at));
  chunk(png, "IEND", nullptr, 0);
  return png;
}

void check_size(std::int64_t width, std::int64_t height, std::size_t have, std::size_t per_pixel) {
  if (width < 1 || height < 1 || width > 0x7fffffff || height > 0x7fffffff)
    throw std::invalid_argument("encode_png: bad size");
  if (have != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * per_pixel)
    throw std::invalid_argument("encode_png: pixel count does not match the size");
}

}  // namespace

std::string encode_png(std::span<const std::uint8_t> pixels, std::int64_t width, std::int64_t height, int channels) {
  if (channels != 1 && channels != 3) throw std::invalid_argument("encode_png: 1 or 3 channels");
  check_size(width, height, pixels.size(), static_cast<std::size_t>(channels));
  const std::size_t stride = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels);
  std::vector<std::uint8_t> raw((stride + 1) * static_cast<std::size_t>(height));
  for (std::size_t y = 0; y < static_cast<std::size_t>(height); ++y)
    std::copy_n(pixels.data() + y * stride, stride, raw.data() + y * (stride + 1) + 1);
  return finish(raw, stride, width, height, 8, channels == 1 ? 0 : 2);
}

std::string encode_png16(std::span<const std::uint16_t> pixels, std::int64_t width, std::int64_t height) {
  check_size(width, height, pixels.size(), 1);
  const std::size_t w = static_cast<std::size_t>(width), stride = 2 * w;
  std::vector<std::uint8_t> raw((stride + 1) * static_cast<std::size_t>(height));
  for (std::size_t y = 0; y < static_cast<std::size_t>(height); ++y) {
    std::uint8_t* row = raw.data() + y * (stride + 1) + 1;
    for (std::size_t x = 0; x < w; ++x) {  // PNG samples are big-endian
      const std::uint16_t v = pixels[y * w + x];
      row[2 * x] = static_cast<std::uint8_t>(v >> 8);
      row[2 * x + 1] = static_cast<std::uint8_t>(v & 0xff);
    }
  }
  return finish(raw, stride, width, height, 16, 0);
}

}  // namespace forcescape::imaging
