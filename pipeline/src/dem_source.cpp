#include "dem_source.hpp"

#include <stdexcept>

#include "forcescape/common/cancel.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/source_options.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "forcescape/topology/measures.hpp"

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

dem::MeasureOptions dem_measure_options(const DemInput& d) {
  dem::MeasureOptions o;
  o.mu = d.mu;
  o.density = d.density;
  if (d.gravity) o.gravity = dem::Vec3{(*d.gravity)[0], (*d.gravity)[1], d.gravity->size() > 2 ? (*d.gravity)[2] : 0.0};
  o.kn = d.kn_given ? d.kn : 0;
  o.hertz = d.elastic_model == "hertz" || (d.detect_contacts && d.force_model == "hertz");
  o.rattler_contacts = d.rattler_contacts;
  return o;
}

ClassicalMeasures::ClassicalMeasures(const RunDescription& d)
    : static_(d.classical), dynamic_(d.dynamic), slab_tp_(d.slab_tp), slabs_(d.slabs), axis_(d.slab_axis) {
  if (d.dem) options_ = dem_measure_options(*d.dem);
  const auto slab_names = slab_series(d);
  const auto names = classical_series(d);
  for (std::size_t i = 0; i + slab_names.size() < names.size(); ++i) columns_.push_back(&dem::measure_column(names[i]));
}

void ClassicalMeasures::compute(const dem::ContactNetwork& net, const dem::ContactNetwork* previous,
                                std::vector<double>& out) const {
  out.clear();
  if (!columns_.empty()) {
    dem::DynamicMeasures dyn;
    if (dynamic_ && previous) dyn = dem::dynamic_measures(*previous, net);
    const auto m = static_ ? dem::static_measures(net, options_) : dem::StaticMeasures{};
    for (const dem::MeasureColumn* c : columns_) out.push_back(c->value(m, dyn));
  }
  if (slabs_ == 0) return;
  const dem::SlabMeasures s = dem::slab_measures(net, axis_, slabs_);
  topology::WeightedGraph g;
  for (std::size_t k = 0; k < static_cast<std::size_t>(slabs_); ++k) {
    out.push_back(static_cast<double>(s.n_particles[k]));
    out.push_back(static_cast<double>(s.n_contacts[k]));
    out.push_back(s.mean_fn[k]);
    out.push_back(s.coordination[k]);
    if (slab_tp_) {
      common::poll_cancel();  // one slab's flag complex between polls
      double tp0 = dem::kNaN, tp1 = dem::kNaN;
      if (s.n_particles[k] > 0) {
        dem::graph_view(net, {}, s.contacts[k], g);
        const topology::Diagram dg = topology::flag_persistence(g);
        const double np = static_cast<double>(s.n_particles[k]);
        tp0 = topology::total_persistence(dg, 0) / np;
        tp1 = topology::total_persistence(dg, 1) / np;
      }
      out.push_back(tp0);
      out.push_back(tp1);
    }
  }
}

}  // namespace forcescape::pipeline
