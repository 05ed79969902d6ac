// Outputs written aside and renamed, every write checked (output_file.hpp).
#include "forcescape/io/output_file.hpp"

#include "forcescape/io/inputs.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace forcescape::io {

OutputError OutputError::at(const std::string& file, const std::string& what, int err) {
  std::string msg = file;
  msg.append(": ").append(what).append(": ").append(std::strerror(err != 0 ? err : EIO));
  return OutputError(msg);
}

namespace {

// The process's umask, for the mode of a new file (mkostemp creates 0600). Read from
// /proc: umask() can only be read by setting it, which races with other threads.
mode_t process_umask() {
  static const mode_t mask = [] {
    std::ifstream in("/proc/self/status");
    for (std::string line; std::getline(in, line);)
      if (line.rfind("Umask:", 0) == 0) return static_cast<mode_t>(std::strtoul(line.c_str() + 6, nullptr, 8));
    return static_cast<mode_t>(022);
  }();
  return mask;
}

}  // namespace

// A 64 KB buffer in front of write(2). A failed write throws OutputError from here: the
// stream rethrows it (badbit is in its exceptions()), so a writer on std::ostream stops
// at the first failed write with the file and the reason, whatever it checks itself.
class OutputFile::Buf : public std::streambuf {
 public:
  std::string name;         // for messages: the path as given, or "standard output"
  std::string target;       // where the bytes end up (a symlink resolved)
  std::string temp;         // the temporary beside it; empty: written in place
  int fd = -1;              // -1 after commit: a later write fails (EBADF)
  bool own_fd = true;       // false for stdout

  explicit Buf(const std::string& n) : name(n) { setp(buf_, buf_ + kSize); }

  void drain() {
    const auto n = static_cast<std::size_t>(pptr() - pbase());
    setp(buf_, buf_ + kSize);
    write_all(buf_, n);
  }

 protected:
  int_type overflow(int_type c) override {
    drain();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (n > epptr() - pptr()) {
      drain();
      if (n >= static_cast<std::streamsize>(kSize)) {  // big pieces go straight through
        write_all(s, static_cast<std::size_t>(n));
        return n;
      }
    }
    std::memcpy(pptr(), s, static_cast<std::size_t>(n));
    pbump(static_cast<int>(n));
    return n;
  }
  int sync() override {
    drain();
    return 0;
  }

 private:
  static constexpr std::size_t kSize = 1 << 16;
  void write_all(const char* p, std::size_t n) {
    while (n > 0) {
      const ssize_t k = ::write(fd, p, n);
      if (k < 0 && errno == EINTR) continue;
      if (k <= 0) throw OutputError::at(name, "write failed", k < 0 ? errno : EIO);
      p += k;
      n -= static_cast<std::size_t>(k);
    }
  }
  char buf_[kSize];
};

OutputFile::OutputFile(std::string path) : path_(std::move(path)), buf_(std::make_unique<Buf>(path_ == "-" ? "standard output" : path_)) {
  Buf& b = *buf_;
  if (path_ == "-") {
    std::fflush(stdout);  // what was printf'd before comes first
    b.fd = STDOUT_FILENO;
    b.own_fd = false;
  } else {
    b.target = path_;
    struct stat st {};
    if (::lstat(b.target.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
      std::error_code ec;
      const auto real = std::filesystem::weakly_canonical(b.target, ec);
      if (!ec) b.target = real.string();
    }
    const bool exists = ::stat(b.target.c_str(), &st) == 0;
    if (exists)
      if (auto in = noted_input(b.target))
        throw OutputError(path_ + ": is an input of this command (" + *in + "); choose another output path");
    if (exists && !S_ISREG(st.st_mode)) {  // a device, a FIFO (a folder: EISDIR)
      b.fd = ::open(b.target.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
      if (b.fd < 0) throw OutputError::at(path_, "cannot open for writing", errno);
    } else {
      const auto slash = b.target.rfind('/');
      const std::size_t base = slash == std::string::npos ? 0 : slash + 1;
      b.temp = b.target.substr(0, base) + "." + b.target.substr(base) + ".XXXXXX";
      b.fd = ::mkostemp(b.temp.data(), O_CLOEXEC);
      if (b.fd < 0) {
        const int e = errno;
        b.temp.clear();
        throw OutputError::at(path_, "cannot open for writing", e);
      }
      // The mode the file would have had if opened in place (mkostemp gives 0600).
      (void)::fchmod(b.fd, exists ? (st.st_mode & 07777) : (0666 & ~process_umask()));
    }
  }
  stream_ = std::make_unique<std::ostream>(buf_.get());
  stream_->exceptions(std::ios::badbit);
}

OutputFile::~OutputFile() {
  Buf& b = *buf_;
  if (b.fd >= 0 && b.own_fd) ::close(b.fd);
  if (!b.temp.empty()) ::unlink(b.temp.c_str());
}

std::ostream& OutputFile::stream() { return *stream_; }

void OutputFile::write(std::string_view bytes) { stream_->write(bytes.data(), static_cast<std::streamsize>(bytes.size())); }

void OutputFile::commit() {
  Buf& b = *buf_;
  if (b.fd < 0) return;  // committed already
  // Checked here, not only when opened: a streamed command reads its inputs while it writes.
  if (!b.temp.empty())
    if (auto in = noted_input(b.target))
      throw OutputError(path_ + ": is an input of this command (" + *in + "); choose another output path");
  b.drain();
  // fsync before the rename: after a power cut the name holds either the old or the
  // whole new content, never a file whose blocks were not written yet.
  if (!b.temp.empty() && ::fsync(b.fd) != 0) throw OutputError::at(b.name, "cannot sync to disk", errno);
  const int fd = b.fd;
  b.fd = -1;  // nothing more can be written
  if (b.own_fd && ::close(fd) != 0) throw OutputError::at(b.name, "cannot close", errno);
  if (!b.temp.empty()) {
    if (::rename(b.temp.c_str(), b.target.c_str()) != 0)
      throw OutputError::at(path_, "cannot replace it with the new file", errno);
    b.temp.clear();
  }
}

}  // namespace forcescape::io
