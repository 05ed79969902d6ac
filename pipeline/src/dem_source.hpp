// A run's [dem] table as a dem::FrameSource specification: the planner counts the frames
// through it and the run reads them through it, as the `measures`/`series dem` commands do;
// and the classical measures of a run's frame, as `measures` computes them.
#pragma once
#include <vector>

#include "forcescape/dem/classical_measures.hpp"
#include "forcescape/dem/frame_source.hpp"
#include "forcescape/dem/measure_table.hpp"
#include "forcescape/pipeline/run_description.hpp"

namespace forcescape::pipeline {

dem::SourceSpec dem_source_spec(const DemInput& d);

// The options of dem::static_measures (measures --mu, --density, --gravity, --kn,
// --hertz, --rattler-contacts): with detection the elastic energy takes the detection's
// stiffness and law, as the command does.
dem::MeasureOptions dem_measure_options(const DemInput& d);

// The classical measures of one frame of a DEM run, classical_series(d) in that order:
// the static columns (compute.classical), the dynamic ones against the previous selected
// frame (compute.dynamic), then the slab measures (compute.slabs, slab_tp: each slab's
// TP of its contact network, weight = normal force, over its particle count, as
// `measures --slab-tp`).
class ClassicalMeasures {
 public:
  explicit ClassicalMeasures(const RunDescription& d);
  bool empty() const { return columns_.empty() && slabs_ == 0; }
  // previous: the previous selected frame's network for the dynamic measures (nullptr:
  // they are NaN, as on the first frame). out is replaced.
  void compute(const dem::ContactNetwork& net, const dem::ContactNetwork* previous, std::vector<double>& out) const;

 private:
  dem::MeasureOptions options_;
  std::vector<const dem::MeasureColumn*> columns_;
  bool static_ = false, dynamic_ = false, slab_tp_ = false;
  int slabs_ = 0, axis_ = 1;
};

}  // namespace forcescape::pipeline
