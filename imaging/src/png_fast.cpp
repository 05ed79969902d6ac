// A fast path for the common PNG frames (8/16-bit grey, RGB or RGBA, not interlaced, no
// palette or transparency chunk; palette PNGs only have their indices checked here): libdeflate for the inflate (about 2.5x zlib) and a
// plain row unfilter. At 1024^2 it decodes in ~3.4 ms where cv::imdecode takes ~8.7 ms,
// and decode is the largest stage of a series. Output equals cv::imdecode(IMREAD_UNCHANGED)
// (BGR order, host-endian 16-bit); tests/imaging/readers_test.cpp checks that on many
// encodings. Anything else returns false and goes to OpenCV.
#include "png_fast.hpp"

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "forcescape/io/error.hpp"
#include "mat_convert.hpp"

#ifdef FORCESCAPE_HAVE_LIBDEFLATE
#include <libdeflate.h>
#endif

namespace forcescape::imaging::detail {

#ifdef FORCESCAPE_HAVE_LIBDEFLATE

namespace {

std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) |
         std::uint32_t(p[3]);
}

struct Decompressor {
  libdeflate_decompressor* d = libdeflate_alloc_decompressor();
  ~Decompressor() { libdeflate_free_decompressor(d); }
};

void unfilter_row(int filter, const std::uint8_t* src, const std::uint8_t* prev, std::uint8_t* cur,
                  std::size_t n, std::size_t bpp, const std::string& name) {
  switch (filter) {
    case 0: std::memcpy(cur, src, n); return;
    case 1:
      for (std::size_t i = 0; i < n; ++i)
        cur[i] = static_cast<std::uint8_t>(src[i] + (i >= bpp ? cur[i - bpp] : 0));
      return;
    case 2:
      for (std::size_t i = 0; i < n; ++i) cur[i] = static_cast<std::uint8_t>(src[i] + prev[i]);
      return;
    case 3:
      for (std::size_t i = 0; i < n; ++i)
        cur[i] = static_cast<std::uint8_t>(src[i] + (((i >= bpp ? cur[i - bpp] : 0) + prev[i]) >> 1));
      return;
    case 4:
      for (std::size_t i = 0; i < n; ++i) {
        const int a = i >= bpp ? cur[i - bpp] : 0, b = prev[i], c = i >= bpp ? prev[i - bpp] : 0;
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        const int pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
        cur[i] = static_cast<std::uint8_t>(src[i] + pred);
      }
      return;
    default: throw io::InputError::at(name, "corrupt PNG (unknown row filter)");
  }
}

// Adam7: the origin and step of each pass (x0, y0, dx, dy).
constexpr int kAdam7[7][4] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                              {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};

// A palette PNG whose pixels use an index past its PLTE entries: libpng pads the palette
// with black and decodes them as black pixels without a word (issue 14.2), so a frame
// would silently gain dark regions. Inflated and unfiltered here (interlaced or not),
// every index checked; the first bad one is named. OpenCV then decodes the file.
void check_palette_indices(const std::vector<std::uint8_t>& z, std::uint32_t w, std::uint32_t h,
                           int depth, bool interlaced, std::size_t entries, const std::string& name) {
  if (depth != 1 && depth != 2 && depth != 4 && depth != 8) return;  // OpenCV refuses those
  struct Pass {
    std::uint32_t x0, y0, dx, dy, w, h;
  };
  std::vector<Pass> passes;
  if (!interlaced) {
    passes.push_back({0, 0, 1, 1, w, h});
  } else {
    for (const auto& a : kAdam7) {
      const std::uint32_t pw = w > std::uint32_t(a[0]) ? (w - a[0] + a[2] - 1) / a[2] : 0;
      const std::uint32_t ph = h > std::uint32_t(a[1]) ? (h - a[1] + a[3] - 1) / a[3] : 0;
      if (pw && ph) passes.push_back({std::uint32_t(a[0]), std::uint32_t(a[1]), std::uint32_t(a[2]),
                                      std::uint32_t(a[3]), pw, ph});
    }
  }
  std::uint64_t total = 0;
  for (const Pass& p : passes) total += std::uint64_t(p.h) * ((std::uint64_t(p.w) * depth + 7) / 8 + 1);
  if (total > 1032 * std::uint64_t(z.size()) + 1024) return;  // OpenCV reports the damage
  std::vector<std::uint8_t> raw(static_cast<std::size_t>(total));
  Decompressor dec;
  std::size_t got = 0;
  if (libdeflate_zlib_decompress(dec.d, z.data(), z.size(), raw.data(), raw.size(), &got) !=
          LIBDEFLATE_SUCCESS ||
      got != raw.size())
    throw io::InputError::at(name, "corrupt PNG (bad compressed image data)");
  std::size_t off = 0;
  for (const Pass& p : passes) {
    const std::size_t rowbytes = (std::size_t(p.w) * depth + 7) / 8;
    std::vector<std::uint8_t> prev(rowbytes, 0), cur(rowbytes);
    for (std::uint32_t y = 0; y < p.h; ++y) {
      unfilter_row(raw[off], &raw[off + 1], prev.data(), cur.data(), rowbytes, 1, name);
      off += rowbytes + 1;
      for (std::uint32_t x = 0; x < p.w; ++x) {
        const std::size_t bit = std::size_t(x) * depth;
        const unsigned idx = (cur[bit / 8] >> (8 - depth - bit % 8)) & ((1u << depth) - 1);
        if (idx >= entries)
          throw io::InputError::at(
              name, "corrupt PNG (palette index " + std::to_string(idx) + " at pixel (" +
                        std::to_string(p.x0 + x * p.dx) + "," + std::to_string(p.y0 + y * p.dy) +
                        ") is past the palette's " + std::to_string(entries) + " entries)");
      }
      std::swap(prev, cur);
    }
  }
}

// What the chunks say: the IHDR fields, PLTE/tRNS seen, the IDAT data joined.
struct PngChunks {
  std::uint32_t w = 0, h = 0;
  int depth = 0, colour = -1;
  bool interlaced = false, palette = false, trns = false;
  std::size_t entries = 0;  // PLTE entries
  std::vector<std::uint8_t> z;
};

// The chunks after the signature, up to IEND; false for anything OpenCV should decode or
// report (a chunk past the end, an IHDR of another size or unknown methods, no IEND, a
// zero or > 2^20 side). A bad IDAT CRC throws.
bool read_chunks(const std::vector<std::uint8_t>& b, const std::string& name, PngChunks& c) {
  std::size_t pos = 8;
  bool end = false;
  while (pos + 12 <= b.size() && !end) {
    const std::uint32_t len = be32(&b[pos]);
    if (len > 0x7fffffffu || pos + 12 + std::size_t(len) > b.size()) return false;  // OpenCV reports
    const std::uint8_t* type = &b[pos + 4];
    const std::uint8_t* data = &b[pos + 8];
    const std::uint32_t crc = be32(data + len);
    if (std::memcmp(type, "IHDR", 4) == 0) {
      if (len != 13) return false;
      c.w = be32(data);
      c.h = be32(data + 4);
      c.depth = data[8];
      c.colour = data[9];
      if (data[10] != 0 || data[11] != 0 || data[12] > 1) return false;  // unknown methods
      c.interlaced = data[12] == 1;
    } else if (std::memcmp(type, "IDAT", 4) == 0) {
      if (libdeflate_crc32(libdeflate_crc32(0, type, 4), data, len) != crc)
        throw io::InputError::at(name, "corrupt PNG (bad CRC in an IDAT chunk)");
      c.z.insert(c.z.end(), data, data + len);
    } else if (std::memcmp(type, "IEND", 4) == 0) {
      end = true;
    } else if (std::memcmp(type, "PLTE", 4) == 0) {
      c.palette = true;
      c.entries = len / 3;
    } else if (std::memcmp(type, "tRNS", 4) == 0) {
      c.trns = true;
    }
    pos += 12 + std::size_t(len);
  }
  return end && c.w != 0 && c.h != 0 && c.w <= 1u << 20 && c.h <= 1u << 20;
}

// The IHDR alone must not size the buffer (fuzz finding F9: a 69-byte PNG declaring
// 65536 x 65536 RGBA16 allocated 32 GiB here): the same cap as OpenCV decoding, and
// no more than deflate can expand the compressed data to (at most ~1032:1).
void check_declared_size(const PngChunks& c, std::size_t bpp, std::size_t rowbytes, const std::string& name) {
  const std::string dims = std::to_string(c.w) + " x " + std::to_string(c.h) + " pixels";
  if (std::uint64_t(c.w) * c.h > kMaxDecodedPixels || std::uint64_t(c.w) * c.h * bpp > kMaxDecodedBytes)
    throw io::InputError::at(name, "image too large: declares " + dims +
                                       "; the limit is 2^26 pixels and 512 MiB per image");
  if (std::uint64_t(c.h) * (rowbytes + 1) > 1032 * std::uint64_t(c.z.size()) + 1024)
    throw io::InputError::at(name, "corrupt PNG (declares " + dims + ", more than its " +
                                       std::to_string(c.z.size()) + " bytes of image data can hold)");
}

// The filtered rows (a filter byte, then rowbytes) inflated, exactly h of them.
std::vector<std::uint8_t> inflate_rows(const PngChunks& c, std::size_t rowbytes, const std::string& name) {
  std::vector<std::uint8_t> raw(std::size_t(c.h) * (rowbytes + 1));
  static thread_local Decompressor dec;
  std::size_t got = 0;
  if (libdeflate_zlib_decompress(dec.d, c.z.data(), c.z.size(), raw.data(), raw.size(), &got) !=
          LIBDEFLATE_SUCCESS ||
      got != raw.size())
    throw io::InputError::at(name, "corrupt PNG (bad compressed image data)");
  return raw;
}

// The rows unfiltered into out (h x w, depth and channels as declared), each against the
// row above it in out; 16-bit samples to host order (PNG is big-endian), RGB(A) to
// OpenCV's BGR(A).
void unfilter_image(const std::vector<std::uint8_t>& raw, const PngChunks& c, int channels, std::size_t bpp,
                    const std::string& name, cv::Mat& out) {
  const std::size_t rowbytes = std::size_t(c.w) * bpp;
  out.create(static_cast<int>(c.h), static_cast<int>(c.w), CV_MAKETYPE(c.depth == 8 ? CV_8U : CV_16U, channels));
  std::vector<std::uint8_t> zero(rowbytes, 0);
  for (std::uint32_t y = 0; y < c.h; ++y) {
    const std::uint8_t* src = &raw[std::size_t(y) * (rowbytes + 1)];
    std::uint8_t* cur = out.ptr<std::uint8_t>(static_cast<int>(y));
    const std::uint8_t* prev = y ? out.ptr<std::uint8_t>(static_cast<int>(y) - 1) : zero.data();
    unfilter_row(src[0], src + 1, prev, cur, rowbytes, bpp, name);
  }
  if (c.depth == 16) {  // PNG is big-endian
    for (int y = 0; y < out.rows; ++y) {
      std::uint16_t* p = out.ptr<std::uint16_t>(y);
      for (std::size_t i = 0; i < std::size_t(c.w) * std::size_t(channels); ++i)
        p[i] = static_cast<std::uint16_t>((p[i] >> 8) | (p[i] << 8));
    }
  }
  if (channels == 3) cv::cvtColor(out, out, cv::COLOR_RGB2BGR);
  if (channels == 4) cv::cvtColor(out, out, cv::COLOR_RGBA2BGRA);
}

}  // namespace

// The signature, the chunks, the kinds this path takes (others: false, to OpenCV; a
// palette's indices are checked first), the declared size against the data, inflate,
// unfilter.
bool decode_png_fast(const std::vector<std::uint8_t>& b, const std::string& name, cv::Mat& out) {
  static const std::uint8_t kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (b.size() < 8 || std::memcmp(b.data(), kSig, 8) != 0) return false;
  PngChunks c;
  if (!read_chunks(b, name, c)) return false;
  if (c.colour == 3) {
    if (c.palette && std::uint64_t(c.w) * c.h <= kMaxDecodedPixels)
      check_palette_indices(c.z, c.w, c.h, c.depth, c.interlaced, c.entries, name);
    return false;  // OpenCV expands the palette
  }
  if (c.interlaced || c.palette || c.trns) return false;
  if (c.depth != 8 && c.depth != 16) return false;
  const int channels = c.colour == 0 ? 1 : c.colour == 2 ? 3 : c.colour == 6 ? 4 : 0;
  if (channels == 0) return false;  // palette or grey+alpha: OpenCV
  const std::size_t bpp = static_cast<std::size_t>(channels) * (c.depth / 8);
  check_declared_size(c, bpp, std::size_t(c.w) * bpp, name);
  const std::vector<std::uint8_t> raw = inflate_rows(c, std::size_t(c.w) * bpp, name);
  unfilter_image(raw, c, channels, bpp, name, out);
  return true;
}

#else

bool decode_png_fast(const std::vector<std::uint8_t>&, const std::string&, cv::Mat&) {
  return false;
}

#endif

}  // namespace forcescape::imaging::detail
