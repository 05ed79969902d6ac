// Slip events from a wall or slider velocity series, by the thesis' two-stage threshold
// (Ch. 4):
//  1. a coarse threshold v_c splits stick (v <= v_c) from slip (v > v_c); by default
//     v_c is the mean velocity, which for a driven system in steady state is the drive
//     speed, so the stick samples are those moving slower than the drive;
//  2. the slip start threshold is v_s = mean + std (sample std, n - 1) of v over the
//     stick samples.
// A candidate is a maximal run of samples with v > v_s that reaches v > v_c somewhere
// (runs that never pass the coarse threshold are stick noise). It starts at the first
// sample of the run and ends at the first sample after it with v <= v_s (end is
// exclusive); a run cut by either end of the record is flagged truncated.
//
// What a physicist calls a slip is a stress drop: the wall outruns the drive and the
// spring (or the load) unloads. The spring force changes as dF/dt = K (V - v), so over an
// event it drops by K times the event's excess travel  size - v_c * duration  (v_c: the
// drive speed, by default the mean velocity). By default (issue 16.4; docs/correlate.md,
// "Slip events": on a B_shear-like LAMMPS run 33 candidates, 13 slips, each with a
// spring-force drop > 25 where 17 of the others have none):
//  3. merge: two consecutive candidates are one slip when the drive regains less during
//     the gap between them (v_c * gap time - travel in the gap) than merge_fraction of
//     the smaller of their two excess travels (the wall paused inside one slip);
//  4. unloading: a slip's excess travel is > 0 (a bump at about the drive speed, the
//     creep before a slip or the ringing after one, unloads nothing);
//  5. size: a slip's excess travel is at least min_size_fraction of the largest one's
//     (micro-slips, stress drops of a few percent of the big ones, are not counted).
// raw = true keeps every candidate (steps 1-2 only, the detector before issue 16.4).
#pragma once
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace forcescape::correlate {

struct SlipEventOptions {
  std::optional<double> coarse_threshold;  // default: mean of the velocity
  std::size_t min_samples = 1;             // drop candidates shorter than this (samples)
  double merge_fraction = 0.5;             // 3. (0: never merge)
  double min_size_fraction = 0.1;          // 5. (0: every unloading event)
  bool raw = false;                        // every candidate: no 3., 4., 5.
};

struct SlipEvent {
  std::size_t start = 0, end = 0;  // samples [start, end); end = first sample back below v_s
  std::size_t peak = 0;            // sample of the largest velocity
  double peak_velocity = 0;
  double duration = 0;             // time(end) - time(start), or (end - start) / rate
  double size = 0;                 // position(end) - position(start), or the velocity integral
  double excess = 0;               // size - coarse threshold * duration: the drive's unloading / K
  bool truncated = false;  // the record starts or ends inside the slip (end = n - 1 then)
};

struct SlipDetection {
  double coarse_threshold = 0, start_threshold = 0;
  double stick_mean = 0, stick_std = 0;
  std::size_t stick_samples = 0;
  std::vector<SlipEvent> events;
  // How the candidates became events: runs passing v_c (and min_samples), merged into
  // their predecessor, dropped for unloading nothing, dropped as below min_size_fraction.
  std::size_t candidates = 0, merged = 0, not_unloading = 0, too_small = 0;
};

// time: sample times (empty: uniform at `rate` Hz); position: optional, for the slip
// size (otherwise the trapezoidal integral of v over [start, end]). Throws
// io::InputError on NaN, length mismatch, or fewer than 2 stick samples.
SlipDetection detect_slip_events(std::span<const double> velocity, const SlipEventOptions& options,
                                 std::span<const double> time = {}, double rate = 1.0,
                                 std::span<const double> position = {});

// The slip-event table, declared once (issue 15: one owner per output table): the CSV
// header (no newline) and one row per event, written alike by `forcescape events`, the
// run's store (/events/<column>, one dataset per column but `event`) and
// `forcescape export`'s events.csv. Times are those of the event's start and end
// samples; NaN gives an empty field.
const char* slip_event_header() noexcept;
void append_slip_event_row(std::string& out, std::size_t index, const SlipEvent& e, double start_time,
                           double end_time);

}  // namespace forcescape::correlate
