#include "dem_source.hpp"

#include <stdexcept>

#include "forcescape/dem/source_options.hpp"

namespace forcescape::pipeline {

dem::SourceSpec dem_source_spec(const DemInput& d) {
  dem::SourceSpec s;
  s.kind = d.format == "csv"     ? dem::SourceKind::csv
           : d.format == "pegs2" ? dem::SourceKind::pegs2
           : d.format == "h5md"  ? dem::SourceKind::h5md
                                 : dem::SourceKind::dump;
  s.particles = d.atoms;
  s.contacts = d.contacts;
  // h5md without columns: an empty map, the file's quantities by their names
  if (s.kind != dem::SourceKind::pegs2 && !d.columns.empty()) s.columns = dem::ColumnMap::parse(d.columns);
  s.h5md.group = d.h5md_group;
  s.h5md.contacts = d.h5md_contacts;
  s.import.walls.types = d.wall_types;
  s.import.walls.ids = d.wall_ids;
  s.import.dimension = d.dimension;
  s.import.skip_unmatched = d.skip_unmatched;
  if (d.detect_contacts) {
    dem::DetectOptions o;
    o.model = d.force_model == "hertz" ? dem::ForceModel::hertz : dem::ForceModel::linear;
    o.kn = d.kn;
    o.gamma_n = d.gamma_n;
    o.density = d.density;
    s.detect = o;
  }
  if (s.kind == dem::SourceKind::csv) {
    s.csv.frame_column = d.frame_column;
    s.csv.particle_names = dem::parse_column_names(d.particle_columns, "dem.particle_columns");
  }
  return s;
}

}  // namespace forcescape::pipeline
