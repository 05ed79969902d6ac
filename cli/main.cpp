// forcescape: the command-line front end. Dispatches to one short function per
// subcommand; every error becomes one line on stderr and exit code 1 (usage: 2).
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/version.hpp"

namespace {

constexpr const char* kUsage = R"(forcescape - topology of granular force networks

usage: forcescape <command> [options]      (forcescape <command> --help for details)

commands:
  demo          synthesise a slider experiment and run the whole pipeline on it
  run           run an analysis described in a file (frames or dumps to store + report)
  export        write the contents of a run's HDF5 store as CSV files
  diagram       persistence diagram of one image, edge list or DEM frame
  distance      Wasserstein / bottleneck distance between two diagrams
  preprocess    the photoelastic pipeline (threshold, rescale, closing) on one image
  series        per-frame total persistence (and W2) of an image sequence or DEM run
  measures      classical DEM measures per frame
  xcorr         lag cross-correlation of two series (R's ccf convention)
  movcorr       moving-window correlation of two series
  events        slip events from a velocity series
  epoch         event-aligned (superposed-epoch) averages of a series

  --version     print the version
)";

struct Command {
  const char* name;
  int (*run)(const forcescape::cli::Argv&);
};

constexpr Command kCommands[] = {
    {"demo", forcescape::cli::cmd_demo},         {"diagram", forcescape::cli::cmd_diagram},
    {"distance", forcescape::cli::cmd_distance}, {"preprocess", forcescape::cli::cmd_preprocess},
    {"series", forcescape::cli::cmd_series},     {"measures", forcescape::cli::cmd_measures},
    {"xcorr", forcescape::cli::cmd_xcorr},       {"movcorr", forcescape::cli::cmd_movcorr},
    {"events", forcescape::cli::cmd_events},     {"epoch", forcescape::cli::cmd_epoch},
    {"run", forcescape::cli::cmd_run},           {"export", forcescape::cli::cmd_export},
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  std::string name = argv[1];
  if (name == "--version") {
    std::printf("forcescape %s\n", forcescape::version);
    return 0;
  }
  forcescape::cli::Argv rest(argv + 2, argv + argc);
  for (const Command& c : kCommands) {
    if (name != c.name) continue;
    try {
      return c.run(rest);
    } catch (const forcescape::cli::UsageError& e) {
      std::fprintf(stderr, "forcescape %s: %s\n", c.name, e.what());
      return 2;
    } catch (const forcescape::io::InputError& e) {
      std::fprintf(stderr, "forcescape %s: %s\n", c.name, e.what());
      return 1;
    } catch (const std::bad_alloc&) {
      std::fprintf(stderr, "forcescape %s: out of memory\n", c.name);
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "forcescape %s: %s\n", c.name, e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "forcescape: unknown command '%s' (forcescape --help lists them)\n",
               name.c_str());
  return 2;
}
