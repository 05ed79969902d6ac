// PNG (through imaging::encode_png, the one encoder) and base64, so the
// report can embed images without any image library.
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace forcescape::pipeline {

// pixels: row-major, x fastest, `channels` (1 = grey, 3 = RGB) bytes per pixel.
std::vector<std::uint8_t> encode_png(std::span<const std::uint8_t> pixels, std::int64_t width,
                                     std::int64_t height, int channels);
std::string base64(std::span<const std::uint8_t> bytes);

}  // namespace forcescape::pipeline
