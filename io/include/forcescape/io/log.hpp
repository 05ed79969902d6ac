// The one small logger: messages and a throttled progress line go to stderr, never
// to stdout (stdout carries results). Progress is drawn only when stderr is a terminal.
#pragma once
#include <chrono>
#include <cstdint>
#include <string>

namespace forcescape::io {

enum class LogLevel { quiet = 0, warn = 1, info = 2, debug = 3 };
void set_log_level(LogLevel level);
LogLevel log_level();
void log_warn(const std::string& msg);
void log_info(const std::string& msg);
void log_debug(const std::string& msg);

// Progress line "label: done/total frames, X frames/s, ETA Ys", redrawn at most every
// 0.2 s on a terminal; finish() ends the line. Thread-safe tick().
class Progress {
 public:
  // unit: what is counted ("frames"; "pairs", "correlations" for a run's analysis).
  Progress(std::string label, std::int64_t total, std::string unit = "frames");
  ~Progress();
  void tick(std::int64_t n = 1);
  void finish();

 private:
  void draw(bool final_line);
  std::string label_, unit_;
  std::int64_t total_, done_ = 0;
  std::chrono::steady_clock::time_point start_, last_;
  bool tty_, finished_ = false;
};

}  // namespace forcescape::io
