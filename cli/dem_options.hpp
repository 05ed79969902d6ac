// Options shared by the DEM subcommands (diagram dem, series dem, measures dem).
#pragma once
#include <initializer_list>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "args.hpp"
#include "forcescape/dem/contact_detection.hpp"
#include "forcescape/dem/frame_source.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/topology/flag_persistence.hpp"

namespace forcescape::cli {

// The names a command declares to Args: options that take a value, and flags.
struct OptionTable {
  std::set<std::string> valued, flags;
  OptionTable& add(const OptionTable& o) {
    valued.insert(o.valued.begin(), o.valued.end());
    flags.insert(o.flags.begin(), o.flags.end());
    return *this;
  }
};

// The one table of the DEM source options, per input kind (parse_source_spec reads
// them): a command that reads a dump pair or an H5MD file declares both kinds.
OptionTable source_options(dem::SourceKind kind);
// The contact graph and its flag complex (diagram dem, series dem):
// --weight, --dims, --cutoff, --floor, --exclude-walls.
OptionTable graph_options();

struct GraphOptions {
  dem::GraphViewOptions view;
  topology::FlagOptions flag;
  std::vector<int> dims;  // --dims in the order given, each once
};
// Parses graph_options(); a weight column is kept by the import (spec.import), and
// --wall-types/--wall-ids go with --exclude-walls (UsageError otherwise).
GraphOptions parse_graph_options(const Args& a, dem::SourceSpec& spec);

// --force-model linear|hertz, --kn, --gamma-n, --density: contacts detected from geometry.
dem::DetectOptions parse_detect_options(const Args& a);
// Without --detect-contacts the contact file gives the forces: an option of the force
// model among `names` would do nothing, so it is a UsageError naming it (issue 14).
void refuse_without_detect(const Args& a, bool detect, std::initializer_list<const char*> names);

// The frame source a DEM command's options describe (the one parser of them):
//   dump   --atoms A  --contacts C | --detect-contacts [model options]  --columns MAP
//   csv    --particles P  --contacts C  --columns MAP  [--particle-columns M] [--frame-column F]
//   pegs2  --positions P  --adjacency J
//   h5md   --h5md F  [--h5md-group G] [--h5md-contacts NAME] [--columns MAP] | --detect-contacts
// and for all: --wall-types, --wall-ids, --dimension 2|3, --skip-unmatched. Options the
// command does not declare are simply absent. UsageError on a missing or contradictory
// option, naming it.
dem::SourceSpec parse_source_spec(const Args& a, dem::SourceKind kind);
// series dem / diagram dem: an H5MD file (--h5md) or a dump pair (--atoms); UsageError on
// options of the other kind.
dem::SourceKind dump_or_h5md(const Args& a);

// The start `diagram dem` and `series dem` share: their own options `own` beside those of
// a dump pair or an H5MD file and of the force graph, parsed; --help prints `help` (then
// the result is empty); no positional argument; --atoms or --h5md given.
std::optional<Args> dem_graph_args(const std::vector<std::string>& argv, OptionTable own, const char* help);
struct DemGraphInput {
  dem::SourceSpec spec;
  GraphOptions graph;
};
// Then the source (dump_or_h5md, parse_source_spec; the force model's options only with
// --detect-contacts) and the graph options.
DemGraphInput dem_graph_input(const Args& a);

}  // namespace forcescape::cli
