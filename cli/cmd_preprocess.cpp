// forcescape preprocess IN OUT: the thesis' photoelastic pipeline on one image, written
// as an 8-bit PNG (docs/cli.md, "The command contract"). Library: imaging/preprocess.hpp.
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "args.hpp"
#include "commands.hpp"
#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/imaging/preprocess.hpp"

namespace forcescape::cli {

namespace {

constexpr const char* kHelp = R"(usage: forcescape preprocess IN OUT [options]

The thesis' photoelastic preprocessing on one grey image (8/16-bit PNG/TIFF/...; colour
frames are reduced with --channel), written to OUT as an 8-bit PNG:
  1. pixels below the threshold are set to 0
  2. linear min-max rescale of the frame to 0..255 (exact round to nearest, halves up)
  3. grey dilation then erosion (closing) with OpenCV's elliptical structuring element
     of size (2R+1)x(2R+1); R = 0: no closing

options:
  --threshold T        90 (default, in the input's grey levels), pNN or NN% (percentile
                       of the frame: p95 keeps the brightest 5%), or none
  --rescale MODE       frame (default) | none | global (needs --rescale-range)
  --rescale-range L,H  the grey range mapped to 0..255 (with --rescale global)
  --close-radius R     closing radius in pixels (default 2)
  --channel C          luminance (default) | red | green | blue | a mix like green-red/2
  --roi X,Y,W,H        crop to this rectangle first (threshold and rescale see only it)
  --mask FILE          grey image, non-zero = keep (frame or ROI size); masked pixels
                       are 0 and ignored by the percentile and the min-max (a mask that is
                       not two-valued, e.g. a JPEG, is cut at half its range, said once)
  --mask-circle X,Y,R  keep the pixels whose centre (x, y), column and row from 0 in the
                       frame, is within R of (X, Y), the circle included
  --mask-polygon X1,Y1,X2,Y2,...  keep the pixels whose centre is inside the polygon or
                       on its edges (even-odd rule); with --mask and a circle: all of them
  --downscale K        average K x K blocks at the end (edge blocks: their pixels)
  --gradient           write the squared-gradient field G^2 of the result instead
                       (scaled min..max to 0..255 for viewing)
16-bit input with --rescale none is written as round(v * 255 / 65535).
)";

}  // namespace

imaging::PreprocessOptions parse_preprocess_options(const Args& a);

imaging::PreprocessOptions parse_preprocess_options(const Args& a) {
  imaging::PreprocessOptions p;
  try {
    p.threshold = imaging::Threshold::parse(a.get_or("threshold", "90"));
    p.rescale = imaging::parse_rescale(a.get_or("rescale", "frame"));
    if (auto r = a.get("rescale-range")) {
      auto v = parse_int_list(*r, "--rescale-range");
      if (v.size() != 2 || v[0] < 0 || v[1] <= v[0])
        throw UsageError("--rescale-range: expected LO,HI with 0 <= LO < HI");
      p.global_range = imaging::Range{v[0], v[1], true};
      if (p.rescale != imaging::Rescale::global)
        throw UsageError("--rescale-range needs --rescale global (frame and none ignore it)");
    }
    if (auto roi = a.get("roi")) p.roi = imaging::Roi::parse(*roi);
    if (auto c = a.get("mask-circle")) p.mask_circle = imaging::MaskCircle::parse(*c);
    if (auto q = a.get("mask-polygon")) p.mask_polygon = imaging::MaskPolygon::parse(*q);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  const long long r = a.get_int("close-radius", 2);
  if (r < 0 || r > 1000) throw UsageError("--close-radius must be in 0..1000");
  p.close_radius = static_cast<int>(r);
  const long long k = a.get_int("downscale", 1);
  if (k < 1 || k > 1000) throw UsageError("--downscale must be an integer >= 1");
  p.downscale = static_cast<int>(k);
  if (auto m = a.get("mask"))
    p.mask = imaging::read_mask(*m);
  return p;
}

imaging::ChannelMix parse_channel_option(const Args& a);
imaging::ChannelMix parse_channel_option(const Args& a) {
  try {
    return imaging::ChannelMix::parse(a.get_or("channel", "luminance"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--channel: ") + e.what());
  }
}

int cmd_preprocess(const Argv& argv) {
  Args a(argv, {"threshold", "rescale", "rescale-range", "close-radius", "channel", "roi", "mask",
                "mask-circle", "mask-polygon", "downscale"},
         {"gradient"});
  if (a.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (a.positional().size() != 2) throw UsageError("expected IN and OUT (see --help)");
  imaging::PreprocessOptions p = parse_preprocess_options(a);
  if (p.rescale == imaging::Rescale::global && !p.global_range)
    throw UsageError("--rescale global on one image needs --rescale-range LO,HI");
  const imaging::ChannelMix mix = parse_channel_option(a);
  const std::string& in = a.positional()[0];
  const std::string& out = a.positional()[1];
  imaging::GreyImage img = imaging::read_grey_image(in, mix);
  imaging::GreyImage res;
  try {
    res = imaging::preprocess(img, p);
  } catch (const std::invalid_argument& e) {
    throw UsageError(in + ": " + e.what());
  }
  imaging::report_preprocess_warnings(in);  // an emptied or constant frame (issue 14.3)
  if (a.flag("gradient"))
    res = imaging::to_8bit_preview(imaging::gradient_squared(res));
  imaging::write_png(out, imaging::to_8bit(res));
  return 0;
}

}  // namespace forcescape::cli
