// Fuzzes imaging::decode_grey_image (PNG, TIFF, JPEG, BMP, PNM, ... through OpenCV), the
// multi-page TIFF reader, and on small decoded images the preprocessing chain and the
// cubical engine. Decoding must either give a consistent GreyImage or throw InputError.
#include <cstdint>
#include <string>
#include <vector>

#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/imaging/image_io.hpp"
#include "forcescape/imaging/preprocess.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "fuzz_util.hpp"

using namespace forcescape;

namespace {

void check_image(const imaging::GreyImage& img) {
  if (img.width < 0 || img.height < 0) fuzz::finding("negative image extent");
  const auto n = static_cast<std::size_t>(img.size());
  if (img.bits == 8) {
    if (img.u8.size() != n || !img.u16.empty()) fuzz::finding("8-bit image: buffer size != w*h");
  } else if (img.bits == 16) {
    if (img.u16.size() != n || !img.u8.empty()) fuzz::finding("16-bit image: buffer size != w*h");
  } else {
    fuzz::finding("image depth is neither 8 nor 16");
  }
}

void analyse(const imaging::GreyImage& img) {
  if (img.empty() || img.size() > (1 << 16)) return;  // keep executions fast
  imaging::PreprocessOptions pre;  // the thesis' defaults: threshold 90, rescale, R = 2
  imaging::GreyImage p = imaging::preprocess(img, pre);
  check_image(p);
  topology::CubicalOptions opt;
  opt.dims = {0, 1};
  topology::Diagram d = p.bits == 8
      ? topology::cubical_persistence(topology::GridView<std::uint8_t>{p.u8.data(), p.width, p.height, 1}, opt)
      : topology::cubical_persistence(topology::GridView<std::uint16_t>{p.u16.data(), p.width, p.height, 1}, opt);
  for (const auto& pt : d.points)
    if (!(pt.birth >= pt.death)) fuzz::finding("cubical point with birth < death");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> bytes(data, data + size);
  const std::string name = "fuzz-image";
  try {
    imaging::GreyImage img = imaging::decode_grey_image(bytes, name, imaging::Channel::luminance);
    check_image(img);
    analyse(img);
    imaging::GreyImage g = imaging::decode_grey_image(bytes, name, imaging::Channel::green);
    check_image(g);
  } catch (const io::InputError& e) {
    fuzz::check_message(e.what(), {name});
  }
  // TIFF containers also go through the multi-page reader (a file path, like the CLI).
  if (size >= 4 && ((data[0] == 'I' && data[1] == 'I') || (data[0] == 'M' && data[1] == 'M'))) {
    const std::string path = fuzz::write_temp("stack", {reinterpret_cast<const char*>(data), size}, ".tif");
    try {
      auto src = imaging::open_tiff_stack(path, imaging::ChannelMix::of(imaging::Channel::luminance));
      for (std::int64_t i = 0; i < 64; ++i) {
        auto f = src->read(i);
        if (!f) break;
        check_image(*f);
      }
    } catch (const io::InputError& e) {
      fuzz::check_message(e.what(), {path});
    }
  }
  return 0;
}
