// Options shared by the DEM subcommands (diagram dem, series dem, measures dem).
#pragma once
#include "args.hpp"
#include "forcescape/dem/contact_detection.hpp"

namespace forcescape::cli {

// --force-model linear|hertz, --kn, --gamma-n, --density: contacts detected from geometry.
dem::DetectOptions parse_detect_options(const Args& a);

}  // namespace forcescape::cli
