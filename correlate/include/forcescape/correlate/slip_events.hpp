// Slip events from a wall or slider velocity series, by the thesis' two-stage threshold
// (Ch. 4):
//  1. a coarse threshold v_c splits stick (v <= v_c) from slip (v > v_c); by default
//     v_c is the mean velocity, which for a driven system in steady state is the drive
//     speed, so the stick samples are those moving slower than the drive;
//  2. the slip start threshold is v_s = mean + std (sample std, n - 1) of v over the
//     stick samples.
// An event is a maximal run of samples with v > v_s that reaches v > v_c somewhere
// (runs that never pass the coarse threshold are stick noise). It starts at the first
// sample of the run and ends at the first sample after it with v <= v_s (end is
// exclusive); a run cut by either end of the record is flagged truncated.
#pragma once
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace forcescape::correlate {

struct SlipEventOptions {
  std::optional<double> coarse_threshold;  // default: mean of the velocity
  std::size_t min_samples = 1;             // drop events shorter than this (samples)
};

struct SlipEvent {
  std::size_t start = 0, end = 0;  // samples [start, end); end = first sample back below v_s
  std::size_t peak = 0;            // sample of the largest velocity
  double peak_velocity = 0;
  double duration = 0;             // time(end) - time(start), or (end - start) / rate
  double size = 0;                 // position(end) - position(start), or the velocity integral
  bool truncated = false;  // the record starts or ends inside the slip (end = n - 1 then)
};

struct SlipDetection {
  double coarse_threshold = 0, start_threshold = 0;
  double stick_mean = 0, stick_std = 0;
  std::size_t stick_samples = 0;
  std::vector<SlipEvent> events;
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
