// forcescape series: `series` alone, `series --help`, or a kind main.cpp does not know.
// The two kinds are in cmd_series_images.cpp (OpenCV: full binary only) and
// cmd_series_dem.cpp; main.cpp dispatches on the kind.
#include <cstdio>
#include <string>

#include "args.hpp"
#include "commands.hpp"

namespace forcescape::cli {
namespace {

constexpr const char* kSeriesHelp = R"(usage: forcescape series images FRAMES --out F [options]
       forcescape series dem --atoms A --contacts C --columns MAP --out F [options]

`series dem --help` describes the DEM form.
)";

}  // namespace

int cmd_series(const Argv& argv) {
  if (const auto rc = group_help(argv, kSeriesHelp)) return *rc;
  throw UsageError("unknown series kind '" + argv[0] + "' (expected images or dem)");
}

}  // namespace forcescape::cli
