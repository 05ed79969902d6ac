// The analysis stage of a run, computed from what the store holds once every frame is
// in: the W_q heat map over its window, lag correlations with their significance, slip
// events and event-aligned averages (correlate/ does the statistics).
#pragma once
#include "forcescape/correlate/correlation_table.hpp"
#include "forcescape/pipeline/plan.hpp"
#include "forcescape/pipeline/run_description.hpp"
#include "forcescape/pipeline/store.hpp"

namespace forcescape::pipeline {

// progress: a progress line on stderr for the heat map and the correlations.
void run_analysis(Store& s, const RunDescription& d, const Plan& p, int threads, bool progress = false);

// "/correlation/<x>__<y>"
std::string correlation_group(const std::string& x, const std::string& y);

// A correlation's summary as the store keeps it: attributes of its group named as
// correlate::correlation_summary_fields() (the surrogate test's only with one), read
// back alike by export and the report.
void write_correlation_summary(Store& s, const std::string& g, const correlate::CorrelationSummary& c);
correlate::CorrelationSummary read_correlation_summary(const Store& s, const std::string& g);

}  // namespace forcescape::pipeline
