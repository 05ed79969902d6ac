// forcescape diagram image: superlevel cubical persistence of one grey image. Reads the
// image through imaging/ (OpenCV), so this TU is in the full binary (forcescape-cv) only;
// the light forcescape hands `diagram image` over to it (main.cpp).
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>

#include "args.hpp"
#include "commands.hpp"
#include "diagram_common.hpp"
#include "forcescape/imaging/apparatus.hpp"
#include "forcescape/imaging/image_io.hpp"
#include "forcescape/imaging/preprocess.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/budget.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/topology/cubical_persistence.hpp"

namespace forcescape::cli {

int cmd_diagram_image(const Argv& argv) {
  Args a(argv, {"dims", "connectivity", "floor", "out", "channel", "cycles", "cycles-top", "cycles-dims", "mask",
                "mask-circle", "mask-polygon"},
         {"summary"});
  if (a.help()) {
    std::fputs(kDiagramHelp, stdout);
    return 0;
  }
  if (a.positional().size() != 1) throw UsageError("diagram image needs exactly one FILE");
  const std::string path = a.positional()[0];
  topology::CubicalOptions opt;
  opt.dims = parse_diagram_dims(a, 1);
  opt.floor = a.get_double("floor", 0);
  const std::string conn = a.get_or("connectivity", "8");
  if (conn == "8")
    opt.connectivity = topology::Connectivity::top_cells;
  else if (conn == "4")
    opt.connectivity = topology::Connectivity::vertices;
  else
    throw UsageError("--connectivity must be 8 or 4");
  const CyclesRequest cycles = parse_cycles_request(a, opt.dims);
  imaging::Channel ch = imaging::Channel::luminance;
  if (auto c = a.get("channel")) {
    try {
      ch = imaging::parse_channel(*c);
    } catch (const std::invalid_argument&) {
      throw UsageError("--channel must be luminance, red, green or blue");
    }
  }
  imaging::PreprocessOptions masks;  // the mask options alone: no other preprocessing here
  try {
    if (auto c = a.get("mask-circle")) masks.mask_circle = imaging::MaskCircle::parse(*c);
    if (auto q = a.get("mask-polygon")) masks.mask_polygon = imaging::MaskPolygon::parse(*q);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  if (auto m = a.get("mask")) masks.mask = imaging::read_mask(*m);
  const imaging::GreyImage img = imaging::read_grey_image(path, ch);
  io::check_memory_budget(path,
                          "the cubical complex of " + std::to_string(img.width) + " x " + std::to_string(img.height) +
                              " pixels" + (opt.dims.has(1) ? " with dim 1" : ""),
                          io::estimate_cubical_bytes(static_cast<std::uint64_t>(img.width) *
                                                         static_cast<std::uint64_t>(img.height),
                                                     opt.dims.has(1)));
  if (img.empty()) throw io::InputError::at(path, "image has no pixels");
  std::vector<std::uint8_t> kept;
  try {
    kept = imaging::mask_of(img, masks);
  } catch (const std::invalid_argument& e) {
    throw io::InputError::at(path, e.what());
  }
  // Masked pixels outside the complex (imaging/apparatus.hpp); without a mask the engine
  // reads the image in place.
  const imaging::MaskedFiltration filtration(img, kept, opt);
  const topology::Diagram& d = filtration.diagram();
  const io::LocationColumns loc = io::grid_location_columns(d);
  std::optional<io::OutputFile> cf;
  std::vector<topology::ImageRepresentative> reps;
  if (cycles.on()) {
    cf.emplace(cycles.path);
    reps = filtration.representatives(cycle_points(d, cycles));
  }
  write_diagram_out(a, d, &loc);
  if (cf) write_image_cycles(*cf, d, reps);
  if (a.flag("summary")) {
    std::fprintf(stderr, "%s: %lldx%lld, %d-bit\n", path.c_str(), static_cast<long long>(img.width),
                 static_cast<long long>(img.height), img.bits);
    print_diagram_summary(d, opt.dims);
  }
  return 0;
}

}  // namespace forcescape::cli
