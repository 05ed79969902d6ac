// The report's "where and which" section (issue 17): change maps over the frame, the hot
// spots' positions over time, track lifetimes and the longest-lived loops on the frame.
// Internal to pipeline/ (report.cpp calls it).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace forcescape::pipeline {

class Store;

// Empty when the store holds neither change maps nor tracks. `frames`: the report's
// chosen frames (selected-frame indices), whose maps are drawn over the frame.
std::string where_section(const Store& s, const std::vector<std::int64_t>& frames);

}  // namespace forcescape::pipeline
