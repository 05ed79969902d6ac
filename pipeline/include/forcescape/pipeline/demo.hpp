// The demo experiment: a synthetic photoelastic slider stick-slip record with known
// ground truth (datasets_synthetic/slider.hpp), written as an ordinary run's inputs --
// numbered PNG frames, a CSV of the spring force and slider velocity, and a run
// description -- so `forcescape demo` runs exactly what `forcescape run` would.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace forcescape::pipeline {

struct DemoOptions {
  std::int64_t frames = 360;     // camera frames (= slider samples), 30 per second
  std::int64_t size = 192;       // frame width and height, pixels
  std::int64_t particles = 220;  // disks in the photoelastic layer
  std::int64_t lead = 8;         // frames by which network activity leads slips (planted)
  std::uint64_t seed = 7;
  int threads = 0;
};

struct DemoInputs {
  std::string dir, frames_dir, signals_csv, description;  // paths written
  std::vector<std::int64_t> slip_starts;                   // ground truth (frames)
  std::int64_t lead = 0;
};

// Writes DIR/frames/frame_NNNN.png, DIR/slider.csv (time,force,velocity,position,
// activity) and DIR/demo.toml. Same bytes for the same options.
DemoInputs write_demo_inputs(const std::string& dir, const DemoOptions& opt = {});

}  // namespace forcescape::pipeline
