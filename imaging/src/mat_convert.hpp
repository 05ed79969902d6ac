// Private bridge between cv::Mat and GreyImage (never installed, never in public headers).
#pragma once
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/imaging/image_io.hpp"

namespace forcescape::imaging::detail {

// 1-channel 8/16-bit Mat from a decoded image: colour -> channel or BGR2GRAY luminance.
cv::Mat to_single_channel(const cv::Mat& m, Channel channel, const std::string& name);
// Copies a 1-channel 8/16-bit Mat into a GreyImage.
GreyImage to_grey_image(const cv::Mat& grey);
// A linear channel mix (or a single channel) of a decoded 8/16-bit image.
cv::Mat mix_channels(const cv::Mat& m, const ChannelMix& mix, const std::string& name);
// The whole file, or io::InputError naming it.
std::vector<std::uint8_t> read_bytes(const std::string& path);
// Decodes file bytes (IMREAD_UNCHANGED) after a structural PNG check; io::InputError.
cv::Mat decode_mat(const std::vector<std::uint8_t>& bytes, const std::string& name);
// A non-owning Mat header over a GreyImage's pixels.
cv::Mat view_of(const GreyImage& img);

}  // namespace forcescape::imaging::detail
