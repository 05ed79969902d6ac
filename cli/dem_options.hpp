// Options shared by the DEM subcommands (diagram dem, series dem, measures dem).
#pragma once
#include <initializer_list>

#include "args.hpp"
#include "forcescape/dem/contact_detection.hpp"

namespace forcescape::cli {

// --force-model linear|hertz, --kn, --gamma-n, --density: contacts detected from geometry.
dem::DetectOptions parse_detect_options(const Args& a);
// Without --detect-contacts the contact file gives the forces: an option of the force
// model among `names` would do nothing, so it is a UsageError naming it (issue 14).
void refuse_without_detect(const Args& a, bool detect, std::initializer_list<const char*> names);

}  // namespace forcescape::cli
