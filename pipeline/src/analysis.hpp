// The analysis stage of a run, computed from what the store holds once every frame is
// in: the W_q heat map over its window, lag correlations with their significance, slip
// events and event-aligned averages (correlate/ does the statistics).
#pragma once
#include "forcescape/pipeline/plan.hpp"
#include "forcescape/pipeline/run_description.hpp"
#include "forcescape/pipeline/store.hpp"

namespace forcescape::pipeline {

// progress: a progress line on stderr for the heat map and the correlations.
void run_analysis(Store& s, const RunDescription& d, const Plan& p, int threads, bool progress = false);

// "/correlation/<x>__<y>"
std::string correlation_group(const std::string& x, const std::string& y);

}  // namespace forcescape::pipeline
