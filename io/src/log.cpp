#include "forcescape/io/log.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <mutex>
#include <string>

#include "forcescape/io/stderr_capture.hpp"

namespace forcescape::io {
namespace {
std::atomic<int> g_level{static_cast<int>(LogLevel::info)};
std::mutex g_mutex;

// Our lines go to the real stderr also while a StderrCapture redirects fd 2.
void put(const std::string& text) {
  std::fflush(stderr);
  const int fd = log_fd();
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
}

void emit(const char* tag, const std::string& msg) {
  std::lock_guard<std::mutex> lock(g_mutex);
  put(std::string("forcescape: ") + tag + msg + "\n");
}
}  // namespace

void set_log_level(LogLevel level) { g_level = static_cast<int>(level); }
LogLevel log_level() { return static_cast<LogLevel>(g_level.load()); }
void log_warn(const std::string& msg) {
  if (g_level >= static_cast<int>(LogLevel::warn)) emit("warning: ", msg);
}
void log_info(const std::string& msg) {
  if (g_level >= static_cast<int>(LogLevel::info)) emit("", msg);
}
void log_debug(const std::string& msg) {
  if (g_level >= static_cast<int>(LogLevel::debug)) emit("debug: ", msg);
}

Progress::Progress(std::string label, std::int64_t total, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      start_(std::chrono::steady_clock::now()),
      last_(start_),
      tty_(isatty(STDERR_FILENO) != 0 && log_level() >= LogLevel::info) {}

Progress::~Progress() { finish(); }

void Progress::tick(std::int64_t n) {
  std::lock_guard<std::mutex> lock(g_mutex);
  done_ += n;
  if (!tty_) return;
  auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(200) && done_ != total_) return;
  last_ = now;
  draw(false);
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (finished_) return;
  finished_ = true;
  if (tty_) draw(true);
}

void Progress::draw(bool final_line) {
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double rate = secs > 0 ? static_cast<double>(done_) / secs : 0.0;
  char eta[64] = "";
  if (total_ > 0 && rate > 0 && done_ < total_)
    std::snprintf(eta, sizeof eta, ", ETA %.0f s", static_cast<double>(total_ - done_) / rate);
  char line[512];
  if (total_ > 0)
    std::snprintf(line, sizeof line, "\r%s: %lld/%lld %s, %.1f %s/s%s\033[K%s", label_.c_str(),
                  static_cast<long long>(done_), static_cast<long long>(total_), unit_.c_str(), rate,
                  unit_.c_str(), eta, final_line ? "\n" : "");
  else
    std::snprintf(line, sizeof line, "\r%s: %lld %s, %.1f %s/s\033[K%s", label_.c_str(),
                  static_cast<long long>(done_), unit_.c_str(), rate, unit_.c_str(), final_line ? "\n" : "");
  put(line);
}

}  // namespace forcescape::io
