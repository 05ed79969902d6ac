// A run's [dem] table as a dem::FrameSource specification: the planner counts the frames
// through it and the run reads them through it, as the `measures`/`series dem` commands do.
#pragma once
#include "forcescape/dem/frame_source.hpp"
#include "forcescape/pipeline/run_description.hpp"

namespace forcescape::pipeline {

dem::SourceSpec dem_source_spec(const DemInput& d);

}  // namespace forcescape::pipeline
