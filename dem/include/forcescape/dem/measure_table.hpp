// The classical measures' table, declared once (issue 15: one owner per output table).
// `forcescape measures` writes every column in this order (after `timestep`), a run
// stores a selection of them under /series/<name> (pipeline::classical_series), and a
// test checks that the two agree value for value on the same frames.
//
// A column reads its value from a frame's static measures and, for the dynamic ones,
// from the measures against the next frame (NaN when there is no next frame). Integer
// columns are counts, written as integers; NaN is an undefined value (empty CSV field).
#pragma once
#include <span>
#include <string>
#include <string_view>

#include "forcescape/dem/classical_measures.hpp"

namespace forcescape::dem {

struct MeasureColumn {
  const char* name;
  bool integer;  // a count
  bool dynamic;  // needs the next frame
  double (*value)(const StaticMeasures&, const DynamicMeasures&);
};

// Every column, in the order of `forcescape measures` (docs/dem.md).
std::span<const MeasureColumn> measure_columns() noexcept;

// The column called `name`; throws std::invalid_argument listing the names if none is.
const MeasureColumn& measure_column(std::string_view name);

// `value` as a CSV field: integers as integers, NaN/inf as an empty field.
void append_measure_field(std::string& out, const MeasureColumn& c, double value);

}  // namespace forcescape::dem
