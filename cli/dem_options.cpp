#include "dem_options.hpp"

#include <cstdio>
#include <stdexcept>
#include <string>

#include "forcescape/dem/source_options.hpp"

namespace forcescape::cli {

dem::DetectOptions parse_detect_options(const Args& a) {
  dem::DetectOptions det;
  const std::string fm = a.get_or("force-model", "linear");
  if (fm == "linear") det.model = dem::ForceModel::linear;
  else if (fm == "hertz") det.model = dem::ForceModel::hertz;
  else throw UsageError("--force-model must be linear or hertz");
  det.kn = a.get_double("kn", 1);
  det.gamma_n = a.get_double("gamma-n", 0);
  det.density = a.get_double("density", 1);
  return det;
}

void refuse_without_detect(const Args& a, bool detect, std::initializer_list<const char*> names) {
  if (detect) return;
  for (const char* n : names)
    if (a.has(n))
      throw UsageError(std::string("--") + n +
                       " sets the force model of --detect-contacts, which is not given: the forces come from "
                       "the contact file; drop --" + n + " or add --detect-contacts (and drop --contacts)");
}

dem::SourceKind dump_or_h5md(const Args& a) {
  if (!a.has("h5md")) {
    for (const char* o : {"h5md-group", "h5md-contacts"})
      if (a.has(o)) throw UsageError(std::string("--") + o + " applies to an H5MD file (--h5md FILE)");
    return dem::SourceKind::dump;
  }
  for (const char* o : {"atoms", "contacts"})
    if (a.has(o))
      throw UsageError(std::string("--h5md FILE holds the particles and the contacts: drop --") + o);
  return dem::SourceKind::h5md;
}

std::optional<Args> dem_graph_args(const std::vector<std::string>& argv, OptionTable own, const char* help) {
  own.add(source_options(dem::SourceKind::dump)).add(source_options(dem::SourceKind::h5md)).add(graph_options());
  Args a(argv, own.valued, own.flags);
  if (a.help()) {
    std::fputs(help, stdout);
    return std::nullopt;
  }
  if (!a.positional().empty()) throw UsageError("unexpected argument '" + a.positional()[0] + "'");
  if (!a.has("atoms") && !a.has("h5md")) throw UsageError("--atoms is required (or --h5md FILE)");
  return a;
}

DemGraphInput dem_graph_input(const Args& a) {
  DemGraphInput in;
  in.spec = parse_source_spec(a, dump_or_h5md(a));
  refuse_without_detect(a, in.spec.detect.has_value(), {"force-model", "kn", "gamma-n", "density"});
  in.graph = parse_graph_options(a, in.spec);
  return in;
}

OptionTable source_options(dem::SourceKind kind) {
  // Walls, dimension and (with detection) the force model: every kind but PeGS2, whose
  // solutions name neither.
  const OptionTable particles{{"wall-types", "wall-ids", "dimension"}, {}};
  const OptionTable detection{{"force-model", "kn", "gamma-n", "density"}, {"detect-contacts"}};
  OptionTable t;
  switch (kind) {
    case dem::SourceKind::dump:
      t = {{"atoms", "contacts", "columns"}, {"skip-unmatched"}};
      return t.add(particles).add(detection);
    case dem::SourceKind::h5md:
      t = {{"h5md", "h5md-group", "h5md-contacts", "columns"}, {"skip-unmatched"}};
      return t.add(particles).add(detection);
    case dem::SourceKind::csv:
      t = {{"particles", "contacts", "columns", "particle-columns", "frame-column"}, {}};
      return t.add(particles);
    case dem::SourceKind::pegs2:
      return {{"positions", "adjacency"}, {}};
  }
  return t;
}

OptionTable graph_options() { return {{"weight", "dims", "cutoff", "floor"}, {"exclude-walls"}}; }

GraphOptions parse_graph_options(const Args& a, dem::SourceSpec& spec) {
  GraphOptions o;
  o.view = dem::weight_from_string(a.get_or("weight", "normal"));
  if (o.view.weight == dem::WeightKind::column) spec.import.keep_columns = {o.view.column};
  o.view.exclude_walls = a.flag("exclude-walls");
  if (o.view.exclude_walls && spec.import.walls.empty())
    throw UsageError("--exclude-walls needs --wall-types or --wall-ids (no particle is a wall)");
  // Marking walls only matters to --exclude-walls here (issue 14.9: alone it changed nothing).
  if (!o.view.exclude_walls && !spec.import.walls.empty())
    throw UsageError(std::string(a.has("wall-types") ? "--wall-types" : "--wall-ids") +
                     " changes nothing without --exclude-walls (it marks the walls that option leaves out)");
  o.view.cutoff = a.get_double("cutoff", 0);
  o.flag.floor = a.get_double("floor", 0);
  o.flag.dims = {};
  for (int d : parse_int_list(a.get_or("dims", "0,1"), "dims")) {
    if (d < 0 || d > 2) throw UsageError("--dims: dimension " + std::to_string(d) + " is not in 0..2");
    if (!o.flag.dims.has(d)) o.dims.push_back(d);
    o.flag.dims.add(d);
  }
  return o;
}

namespace {

void parse_common(const Args& a, dem::SourceSpec& s) {
  try {
    for (auto t : dem::parse_id_list(a.get_or("wall-types", ""), "wall-types"))
      s.import.walls.types.push_back(static_cast<int>(t));
    s.import.walls.ids = dem::parse_id_list(a.get_or("wall-ids", ""), "wall-ids");
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  s.import.dimension = static_cast<int>(a.get_int("dimension", 0));
  if (s.import.dimension != 0 && s.import.dimension != 2 && s.import.dimension != 3)
    throw UsageError("--dimension must be 2 or 3");
  s.import.skip_unmatched = a.flag("skip-unmatched");
}

// --h5md FILE [--h5md-group G] [--h5md-contacts NAME] [--columns MAP] | --detect-contacts
dem::SourceSpec parse_h5md_spec(const Args& a, dem::SourceSpec& s) {
  if (!a.has("h5md")) throw UsageError("--h5md FILE is required");
  s.particles = *a.get("h5md");
  const bool detect = a.flag("detect-contacts");
  if (detect) {
    if (a.has("h5md-contacts")) throw UsageError("--detect-contacts replaces the file's contacts; drop --h5md-contacts");
    if (a.has("columns")) throw UsageError("--detect-contacts replaces the file's contacts; drop --columns");
    s.detect = parse_detect_options(a);
  }
  s.h5md.group = a.get_or("h5md-group", "");
  s.h5md.contacts = a.get_or("h5md-contacts", "");
  try {
    if (a.has("columns")) s.columns = dem::ColumnMap::parse(*a.get("columns"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  parse_common(a, s);
  return s;
}

}  // namespace

dem::SourceSpec parse_source_spec(const Args& a, dem::SourceKind kind) {
  dem::SourceSpec s;
  s.kind = kind;
  if (kind == dem::SourceKind::h5md) return parse_h5md_spec(a, s);
  const bool dump = kind == dem::SourceKind::dump, csv = kind == dem::SourceKind::csv;
  const char* particles = dump ? "atoms" : csv ? "particles" : "positions";
  const char* contacts = kind == dem::SourceKind::pegs2 ? "adjacency" : "contacts";
  if (!a.has(particles)) throw UsageError(std::string("--") + particles + " is required");
  const bool detect = a.flag("detect-contacts");
  if (!detect && !a.has(contacts))
    throw UsageError(dump ? std::string("--contacts is required (or --detect-contacts)")
                          : std::string("--") + contacts + " is required");
  if (detect && a.has(contacts)) throw UsageError("--detect-contacts replaces --contacts; give one");
  if (!detect && kind != dem::SourceKind::pegs2 && !a.has("columns")) throw UsageError("--columns is required");
  s.particles = *a.get(particles);
  s.contacts = a.get_or(contacts, "");
  if (detect) s.detect = parse_detect_options(a);
  try {
    s.columns = dem::ColumnMap::parse(a.get_or("columns", "id1=1,id2=2,fn=3"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  parse_common(a, s);
  if (csv) {
    s.csv.frame_column = a.get_or("frame-column", "frame");
    try {
      s.csv.particle_names = dem::parse_column_names(a.get_or("particle-columns", ""), "--particle-columns");
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
  }
  return s;
}

}  // namespace forcescape::cli
