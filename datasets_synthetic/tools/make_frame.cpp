// make_frame: renders a synthetic photoelastic-like frame of a seeded bidisperse disk
// packing and writes it as an 8-bit grey PNG.
//
//   forcescape_make_frame OUT.png [--size 256] [--height H] [--particles N] [--seed S]
//
// The bundled datasets_synthetic/frames/frame_256.png is
//   forcescape_make_frame frame_256.png --size 256 --particles 120 --seed 7
// The PNG is written here with zlib alone (no OpenCV), so the tool builds anywhere.
#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "forcescape/synthetic/packing.hpp"
#include "forcescape/synthetic/photoelastic.hpp"

namespace {

void put_be32(std::vector<unsigned char>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<unsigned char>(v >> s));
}

void put_chunk(std::vector<unsigned char>& out, const char* type,
               const std::vector<unsigned char>& data) {
  put_be32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  const uLong crc = crc32(0L, out.data() + start, static_cast<uInt>(out.size() - start));
  put_be32(out, static_cast<std::uint32_t>(crc));
}

// Minimal 8-bit greyscale PNG: IHDR, one IDAT (filter type 0 on every row), IEND.
void write_grey_png(const std::string& path, const forcescape::synthetic::Frame& f) {
  std::vector<unsigned char> raw;
  raw.reserve(static_cast<std::size_t>((f.width + 1) * f.height));
  for (std::int64_t y = 0; y < f.height; ++y) {
    raw.push_back(0);
    const auto* row = f.pixels.data() + y * f.width;
    raw.insert(raw.end(), row, row + f.width);
  }
  uLongf zlen = compressBound(static_cast<uLong>(raw.size()));
  std::vector<unsigned char> z(zlen);
  if (compress2(z.data(), &zlen, raw.data(), static_cast<uLong>(raw.size()), 9) != Z_OK)
    throw std::runtime_error("zlib compression failed");
  z.resize(zlen);
  std::vector<unsigned char> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<unsigned char> ihdr;
  put_be32(ihdr, static_cast<std::uint32_t>(f.width));
  put_be32(ihdr, static_cast<std::uint32_t>(f.height));
  ihdr.insert(ihdr.end(), {8, 0, 0, 0, 0});  // 8-bit, greyscale, deflate, no filter, no interlace
  put_chunk(png, "IHDR", ihdr);
  put_chunk(png, "IDAT", z);
  put_chunk(png, "IEND", {});
  std::FILE* fp = std::fopen(path.c_str(), "wb");
  if (!fp) throw std::runtime_error(path + ": cannot open for writing");
  const bool ok = std::fwrite(png.data(), 1, png.size(), fp) == png.size();
  if (std::fclose(fp) != 0 || !ok) throw std::runtime_error(path + ": write failed");
}

[[noreturn]] void usage() {
  std::fputs("usage: forcescape_make_frame OUT.png [--size 256] [--height H] [--particles N] [--seed S]\n",
             stderr);
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace forcescape;
  if (argc < 2) usage();
  std::string out = argv[1];
  std::int64_t size = 256, height = -1, particles = -1;
  std::uint64_t seed = 7;
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    if (i + 1 >= argc) usage();
    const char* v = argv[++i];
    if (a == "--size") size = std::atoll(v);
    else if (a == "--height") height = std::atoll(v);
    else if (a == "--particles") particles = std::atoll(v);
    else if (a == "--seed") seed = std::strtoull(v, nullptr, 10);
    else usage();
  }
  if (height < 0) height = size;
  // About one disk per 500 pixels by default (a 1024^2 frame shows ~2,000 disks).
  if (particles < 0) particles = std::max<std::int64_t>(16, size * height / 500);
  try {
    synthetic::PackingOptions po;
    po.n_particles = particles;
    po.seed = seed;
    const synthetic::Packing p = synthetic::disk_packing_2d(po);
    synthetic::PhotoelasticOptions ro;
    ro.width = size;
    ro.height = height;
    ro.seed = seed;
    const synthetic::Frame f = synthetic::render_photoelastic(p, ro);
    write_grey_png(out, f);
    std::fprintf(stderr, "%s: %lldx%lld, %zu disks, %zu contacts\n", out.c_str(),
                 static_cast<long long>(f.width), static_cast<long long>(f.height),
                 p.particles.size(), p.contacts.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "forcescape_make_frame: %s\n", e.what());
    return 1;
  }
  return 0;
}
