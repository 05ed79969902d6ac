// The report's representative cycles ([compute] cycles, docs/representatives.md): the
// stored classes of the preview frame drawn over it (images), or listed (DEM). Internal
// to pipeline/ (report.cpp calls it).
#pragma once
#include <string>

namespace forcescape::pipeline {

class Store;
struct RunDescription;

// Empty when the store holds no cycles. `d` (may be null): the run's description, for
// the connectivity (edge coordinates at pixel corners or centres).
std::string cycles_section(const Store& s, const RunDescription* d);

}  // namespace forcescape::pipeline
