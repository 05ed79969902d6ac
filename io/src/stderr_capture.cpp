// StderrCapture: fd 2 redirected to an anonymous file while any capture lives (see the
// header). One mutex orders the redirections; the saved copy of the real stderr is made
// once and never closed, so a log line written while a capture ends still reaches it.
#include "forcescape/io/stderr_capture.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <vector>

namespace forcescape::io {

namespace {

std::mutex g_mu;
int g_depth = 0;       // captures alive
int g_saved = -1;      // dup of the real stderr, made once
int g_file = -1;       // the capture file, made once

bool setup_locked() {
  if (g_saved < 0) g_saved = ::fcntl(STDERR_FILENO, F_DUPFD_CLOEXEC, 3);
  if (g_file < 0) {
#ifdef MFD_CLOEXEC
    g_file = ::memfd_create("forcescape-stderr", MFD_CLOEXEC);
#endif
    if (g_file < 0) {
      char name[] = "/tmp/forcescape-stderr-XXXXXX";
      g_file = ::mkostemp(name, O_CLOEXEC);
      if (g_file >= 0) ::unlink(name);
    }
  }
  return g_saved >= 0 && g_file >= 0;
}

std::int64_t end_of_file() { return static_cast<std::int64_t>(::lseek(g_file, 0, SEEK_END)); }

}  // namespace

StderrCapture::StderrCapture() {
  std::lock_guard<std::mutex> lk(g_mu);
  if (!setup_locked()) return;  // no capture: the chatter stays on stderr, as before
  if (g_depth == 0) {
    std::fflush(stderr);
    if (::ftruncate(g_file, 0) != 0 || ::dup2(g_file, STDERR_FILENO) < 0) return;
  }
  ++g_depth;
  active_ = true;
  start_ = end_of_file();
}

StderrCapture::~StderrCapture() {
  if (!active_) return;
  std::lock_guard<std::mutex> lk(g_mu);
  if (--g_depth == 0) {
    std::fflush(stderr);
    ::dup2(g_saved, STDERR_FILENO);
  }
}

std::string StderrCapture::text() const {
  if (!active_) return "";
  std::string raw;
  {
    std::lock_guard<std::mutex> lk(g_mu);
    std::fflush(stderr);
    const std::int64_t end = end_of_file();
    if (end <= start_) return "";
    // A few KB is all a message can use; libraries may write more.
    const std::int64_t n = std::min<std::int64_t>(end - start_, 4096);
    raw.resize(static_cast<std::size_t>(n));
    const ssize_t got = ::pread(g_file, raw.data(), raw.size(), static_cast<off_t>(start_));
    raw.resize(got > 0 ? static_cast<std::size_t>(got) : 0);
  }
  std::string out;
  std::size_t pos = 0;
  while (pos < raw.size()) {
    std::size_t e = raw.find_first_of("\r\n", pos);
    if (e == std::string::npos) e = raw.size();
    std::size_t b = pos;
    while (b < e && (raw[b] == ' ' || raw[b] == '\t')) ++b;
    std::size_t t = e;
    while (t > b && (raw[t - 1] == ' ' || raw[t - 1] == '\t')) --t;
    if (t > b) {
      std::string line = raw.substr(b, t - b);
      for (char& c : line)
        if (static_cast<unsigned char>(c) < 0x20) c = ' ';
      if (out.find(line) == std::string::npos) {  // libraries repeat themselves
        if (!out.empty()) out += "; ";
        out += line;
      }
    }
    pos = e + 1;
  }
  if (out.size() > 200) {
    out.resize(200);
    out += "...";
  }
  return out;
}

int log_fd() {
  std::lock_guard<std::mutex> lk(g_mu);
  return g_depth > 0 && g_saved >= 0 ? g_saved : STDERR_FILENO;
}

}  // namespace forcescape::io
