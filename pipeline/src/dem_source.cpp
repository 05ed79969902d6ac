#include "dem_source.hpp"

#include <stdexcept>

#include "forcescape/common/split.hpp"

namespace forcescape::pipeline {

dem::SourceSpec dem_source_spec(const DemInput& d) {
  dem::SourceSpec s;
  s.kind = d.format == "csv" ? dem::SourceKind::csv : d.format == "pegs2" ? dem::SourceKind::pegs2 : dem::SourceKind::dump;
  s.particles = d.atoms;
  s.contacts = d.contacts;
  if (s.kind != dem::SourceKind::pegs2) s.columns = dem::ColumnMap::parse(d.columns);
  s.import.walls.types = d.wall_types;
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
    if (!d.particle_columns.empty())
      for (const std::string_view item : common::split_fields(d.particle_columns, ',')) {
        const auto eq = item.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
          throw std::invalid_argument("dem.particle_columns: '" + std::string(item) + "' is not name=header");
        s.csv.particle_names.emplace_back(std::string(item.substr(0, eq)), std::string(item.substr(eq + 1)));
      }
  }
  return s;
}

}  // namespace forcescape::pipeline
