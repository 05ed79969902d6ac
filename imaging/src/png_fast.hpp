// Private: the libdeflate PNG fast path (png_fast.cpp). Returns false when the file is
// not a PNG it handles (the caller then uses OpenCV); throws io::InputError on corrupt data.
#pragma once
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace forcescape::imaging::detail {
bool decode_png_fast(const std::vector<std::uint8_t>& bytes, const std::string& name, cv::Mat& out);
}
