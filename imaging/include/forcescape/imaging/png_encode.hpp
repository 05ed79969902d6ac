// The one PNG encoder of forcescape (issue 15: one owner per mechanism): the series'
// preview frames, the report's embedded images (pipeline::encode_png) and the journal-free
// paths that write a grey frame. 8-bit grey or RGB, 16-bit grey; every row filtered Up,
// deflate at level 1 (libdeflate when the build has it, else zlib): on 1 MP photoelastic
// frames 30% smaller and about twice as fast as no filter (docs/imaging.md). Written
// here rather than through OpenCV's imencode: that loads the codecs plugin (~180 shared
// libraries, 0.17-0.21 s and 54 MB for a series' three previews, measured) for a file
// format this short. Kept by hand, not libpng (issue 15): against libpng 1.6.39 set up
// alike it is 1.4x (8-bit) to 2.4x (16-bit) faster with 6% smaller files
// (bench/imaging/bench_png_encode, docs/imaging.md).
#pragma once
#include <cstdint>
#include <span>
#include <string>

namespace forcescape::imaging {

// pixels: row-major, x fastest, `channels` (1 = grey, 3 = RGB) bytes per pixel.
// Throws std::invalid_argument on a bad size or channel count.
std::string encode_png(std::span<const std::uint8_t> pixels, std::int64_t width, std::int64_t height,
                       int channels = 1);
// 16-bit grey.
std::string encode_png16(std::span<const std::uint16_t> pixels, std::int64_t width, std::int64_t height);

}  // namespace forcescape::imaging
