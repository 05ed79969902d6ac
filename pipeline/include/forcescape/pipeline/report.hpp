// The run report: one self-contained HTML file (inline CSS, inline SVG plots, images as
// base64 PNG; no JavaScript, nothing fetched) made from the store alone: a raw and a
// processed frame, persistence diagrams at chosen frames, the per-frame series (TP, W2)
// against the macroscopic signals with slip starts marked, the W2 heat map, the
// cross-correlations against lag with their significance bands, the event-aligned
// averages, the slip statistics (/events/stats, `[events] stats`) and the averages per
// slip-size group (/events/aligned/NAME/groupK, `size_groups` / `size_edges`), the
// predictive power, and the run description, plan and provenance.
#pragma once
#include <string>

#include "forcescape/pipeline/store.hpp"

namespace forcescape::pipeline {

std::string render_report(const Store& store);
// Writes render_report(store) to html_path (parent folders created).
void write_report(const Store& store, const std::string& html_path);

}  // namespace forcescape::pipeline
