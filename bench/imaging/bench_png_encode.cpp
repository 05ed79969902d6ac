// The PNG encoder (imaging/png_encode.hpp, issue 15: a hand-written piece is kept only
// where a measurement shows it wins) against libpng 1.6 (Debian's libpng-dev), the
// well-kept library that would replace it, on the same frames in the same run: 8-bit
// grey synthetic photoelastic frames (datasets_synthetic's renderer, sensor noise 2.5)
// of 1 MP and 4 MP, plus the 16-bit form. libpng is run twice: with its defaults
// (adaptive filter choice, zlib level 6) and configured as ours (filter Up on every row,
// zlib level 1). Each encoding is decoded back with libpng and compared with the input
// pixel for pixel ("same"). CPU seconds of this thread, best of --reps; bytes written.
//
//   bench_png_encode [--reps 9] [--sizes 1024,2048]
#include <png.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "../common/measure.hpp"
#include "forcescape/imaging/png_encode.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "forcescape/synthetic/photoelastic.hpp"

using namespace forcescape;

namespace {

struct Sink {
  std::string out;
};

void write_cb(png_structp p, png_bytep data, png_size_t n) {
  static_cast<Sink*>(png_get_io_ptr(p))->out.append(reinterpret_cast<const char*>(data), n);
}
void flush_cb(png_structp) {}

// libpng, grey 8 or 16 bits; as_ours: filter Up, zlib level 1; else libpng's defaults.
std::string libpng_encode(const void* pixels, int w, int h, int bits, bool as_ours) {
  png_structp p = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(p);
  Sink sink;
  if (setjmp(png_jmpbuf(p))) {
    png_destroy_write_struct(&p, &info);
    throw std::runtime_error("libpng: encode failed");
  }
  png_set_write_fn(p, &sink, write_cb, flush_cb);
  png_set_IHDR(p, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), bits, PNG_COLOR_TYPE_GRAY,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (as_ours) {
    png_set_filter(p, 0, PNG_FILTER_UP);
    png_set_compression_level(p, 1);
  }
  png_write_info(p, info);
  if (bits == 16) png_set_swap(p);  // our pixels are host (little-endian) order
  const std::size_t stride = static_cast<std::size_t>(w) * (bits / 8);
  for (int y = 0; y < h; ++y)
    png_write_row(p, static_cast<png_const_bytep>(pixels) + static_cast<std::size_t>(y) * stride);
  png_write_end(p, nullptr);
  png_destroy_write_struct(&p, &info);
  return std::move(sink.out);
}

// Decoded back with libpng (simplified API): grey pixels, host order for 16 bits.
std::vector<std::uint8_t> libpng_decode(const std::string& png, int bits) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&img, png.data(), png.size())) throw std::runtime_error("decode failed");
  img.format = bits == 16 ? PNG_FORMAT_LINEAR_Y : PNG_FORMAT_GRAY;
  std::vector<std::uint8_t> out(PNG_IMAGE_SIZE(img));
  if (bits == 16) {
    // The simplified API's linear form converts gamma; read 16-bit rows exactly instead.
    png_image_free(&img);
    png_structp p = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(p);
    struct Src {
      const std::string* s;
      std::size_t at;
    } src{&png, 0};
    png_set_read_fn(p, &src, [](png_structp q, png_bytep d, png_size_t n) {
      auto* s = static_cast<Src*>(png_get_io_ptr(q));
      std::memcpy(d, s->s->data() + s->at, n);
      s->at += n;
    });
    png_read_info(p, info);
    png_set_swap(p);
    const auto w = png_get_image_width(p, info), h = png_get_image_height(p, info);
    out.assign(static_cast<std::size_t>(w) * h * 2, 0);
    for (png_uint_32 y = 0; y < h; ++y) png_read_row(p, out.data() + static_cast<std::size_t>(y) * w * 2, nullptr);
    png_destroy_read_struct(&p, &info, nullptr);
    return out;
  }
  if (!png_image_finish_read(&img, nullptr, out.data(), 0, nullptr)) throw std::runtime_error("decode failed");
  return out;
}

template <class F>
double best_cpu(int reps, F f) {
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    const double t = bench::thread_cpu_seconds();
    f();
    best = std::min(best, bench::thread_cpu_seconds() - t);
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 9;
  std::vector<int> sizes{1024, 2048};
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--reps" && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else if (s == "--sizes" && i + 1 < argc) {
      sizes.clear();
      for (const char* q = argv[++i]; *q;) {
        sizes.push_back(std::atoi(q));
        while (*q && *q != ',') ++q;
        if (*q) ++q;
      }
    } else {
      std::fprintf(stderr, "usage: bench_png_encode [--reps 9] [--sizes 1024,2048]\n");
      return 2;
    }
  }
  std::printf("load %.2f; CPU ms of this thread, best of %d; libpng %s\n\n", bench::load_average(), reps,
              PNG_LIBPNG_VER_STRING);
  std::printf("| frame | encoder | ms | bytes | ours / this (time) | same pixels |\n|---|---|---:|---:|---:|---|\n");
  for (int s : sizes) {
    synthetic::PackingOptions po;
    po.n_particles = 400 * (s / 1024) * (s / 1024) + 100;
    po.seed = 7;
    synthetic::PhotoelasticOptions o;
    o.width = o.height = s;
    const auto f = synthetic::render_photoelastic(synthetic::disk_packing_2d(po), o);
    std::vector<std::uint16_t> f16(f.pixels.size());
    for (std::size_t i = 0; i < f16.size(); ++i) f16[i] = static_cast<std::uint16_t>(f.pixels[i] * 257 + (i % 7));
    for (int bits : {8, 16}) {
      const void* px = bits == 8 ? static_cast<const void*>(f.pixels.data()) : static_cast<const void*>(f16.data());
      const std::size_t nbytes = f.pixels.size() * (bits / 8);
      std::string ours, lp_as, lp_def;
      const double t_ours = best_cpu(reps, [&] {
        ours = bits == 8 ? imaging::encode_png(f.pixels, s, s) : imaging::encode_png16(f16, s, s);
      });
      const double t_as = best_cpu(reps, [&] { lp_as = libpng_encode(px, s, s, bits, true); });
      const double t_def = best_cpu(reps, [&] { lp_def = libpng_encode(px, s, s, bits, false); });
      auto same = [&](const std::string& png) {
        const auto back = libpng_decode(png, bits);
        return back.size() == nbytes && std::memcmp(back.data(), px, nbytes) == 0 ? "yes" : "NO";
      };
      const std::string name = std::to_string(s) + "^2 " + std::to_string(bits) + "-bit";
      std::printf("| %s | forcescape | %.2f | %zu | 1.00 | %s |\n", name.c_str(), 1e3 * t_ours, ours.size(), same(ours));
      std::printf("| %s | libpng, filter Up, level 1 | %.2f | %zu | %.2f | %s |\n", name.c_str(), 1e3 * t_as,
                  lp_as.size(), t_as / t_ours, same(lp_as));
      std::printf("| %s | libpng defaults | %.2f | %zu | %.2f | %s |\n", name.c_str(), 1e3 * t_def, lp_def.size(),
                  t_def / t_ours, same(lp_def));
    }
  }
}
