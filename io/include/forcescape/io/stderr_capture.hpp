// Library chatter captured (issue 14.5): libpng, libtiff, libjpeg and ffmpeg write their
// warnings straight to file descriptor 2 ("libpng warning: iCCP: too short", "[mjpeg @
// 0x...] error ..."), so a bad frame gave 2-4 lines on stderr besides ours, and a good
// one a line that is not ours. While a StderrCapture lives (on any thread), fd 2 goes to
// an anonymous temporary file; text() is what was written there since this capture
// began (with several decodes at once, it may hold the others' lines too: it is only
// ever quoted, never parsed). forcescape's own log lines and progress bar keep going to
// the real stderr (log_fd()). Captures nest and overlap across threads: fd 2 is
// redirected by the first and restored by the last.
#pragma once
#include <cstdint>
#include <string>

namespace forcescape::io {

class StderrCapture {
 public:
  StderrCapture();
  ~StderrCapture();
  StderrCapture(const StderrCapture&) = delete;
  StderrCapture& operator=(const StderrCapture&) = delete;
  // What went to fd 2 since this capture began, folded onto one line (lines joined by
  // "; ", blanks trimmed) and cut at 200 bytes; "" when nothing was written.
  std::string text() const;

 private:
  std::int64_t start_ = 0;
  bool active_ = false;
};

// The descriptor of the real stderr (fd 2 outside captures, its saved copy inside).
int log_fd();

}  // namespace forcescape::io
