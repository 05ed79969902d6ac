// The layout of a run's store (docs/store.md) and the readers everything downstream of
// the run (analysis, report, export, tests) shares.
//
//   /                      attrs: format = "forcescape-store", format_version, forcescape_version,
//                                 complete (0/1)
//   /run/description       the run description text;  /run/plan  the printed plan
//   /frames                attrs: frames_done, frames_total;  datasets (one row per selected
//                          frame): index (sequence index), time (s), file, crc32, bytes
//   /diagrams/dimD         birth, death, essential, birth_cell, death_cell: the points of
//                          every frame, frame after frame; offsets: frames_done + 1 entries,
//                          frame k's points are rows offsets[k] .. offsets[k+1]-1
//   /series/NAME           one value per frame (tp0, n0, w2_0, ...; NaN where undefined)
//   /signals/NAME          macroscopic signals resampled onto the frame times
//   /distances/heatmap_dimD  pairwise W_q matrix over a window (attrs first, count, q)
//   /correlation/X__Y      lag, lag_seconds, r; attrs peak_lag, peak_r, white_noise_band, ... (correlate/correlation_table.hpp)
//   /events                start, end, peak, start_time, duration, size, truncated
//   /events/aligned/NAME   offset, mean, std, sem; attrs used, excluded
//   /previews              raw, processed (uint8 [height, width]); attrs frame, file
//   /inputs/signals/NAME   attrs file, crc32, bytes
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "forcescape/pipeline/store.hpp"
#include "forcescape/topology/diagram.hpp"

namespace forcescape::pipeline {

inline constexpr const char* kStoreFormat = "forcescape-store";
inline constexpr std::int64_t kStoreFormatVersion = 2;  // 2: strings fixed-length (1: variable-length)

std::string diagram_group(int dim);  // "/diagrams/dim<D>"

// Readers (export, report) refuse a file that is not a forcescape store, or one of a
// format_version this build does not know, with one io::InputError line naming it.
void check_store_format(const Store& s);

// Stored dims (those with a /diagrams/dimD group), ascending.
std::vector<int> stored_diagram_dims(const Store& s);
// Frames stored so far (the frames_done marker).
std::int64_t frames_done(const Store& s);
// The diagram of stored frame k (0-based selected-frame index) in the given dims
// (all stored dims when empty), canonical order. Throws std::out_of_range past the end.
topology::Diagram read_frame_diagram(const Store& s, std::int64_t frame,
                                     std::span<const int> dims = {});
// A per-frame series by name: /series/NAME, else /signals/NAME. Throws
// std::runtime_error when neither exists.
std::vector<double> read_series(const Store& s, const std::string& name);
// Names of all per-frame series then all signals, each sorted.
std::vector<std::string> series_names(const Store& s);
std::vector<std::string> signal_names(const Store& s);

}  // namespace forcescape::pipeline
