#include "forcescape/io/csv.hpp"
#include "forcescape/io/inputs.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <utility>

#include "file_text.hpp"
#include "forcescape/common/split.hpp"
#include "forcescape/io/budget.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::io {

namespace {
std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}
}  // namespace

void split_csv_line(std::string_view line, std::vector<std::string_view>& fields) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  common::split_fields(line, ',', fields);
  for (auto& f : fields) f = trim(f);
}

std::optional<double> parse_double(std::string_view s) {
  if (s.empty()) return std::nullopt;
  if (s.front() == '+') s.remove_prefix(1);
  double x = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return x;
}

std::optional<std::int64_t> parse_int64(std::string_view s) {
  if (s.empty()) return std::nullopt;
  if (s.front() == '+') s.remove_prefix(1);
  std::int64_t x = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return x;
}

std::string number_problem(std::string_view s) {
  std::string_view t = s;
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  double x = 0;
  auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
  if (ec == std::errc::result_out_of_range && p == t.data() + t.size()) {
    // from_chars leaves x alone out of range: the exponent's sign tells which way.
    const std::size_t e = t.find_first_of("eE");
    const bool tiny = e != std::string_view::npos && e + 1 < t.size() && t[e + 1] == '-';
    return tiny ? "underflows: its magnitude is below the smallest double (4.9e-324); write 0 if 0 is meant"
                : "overflows: its magnitude is above the largest double (1.8e308)";
  }
  if (ec == std::errc() && p == t.data() + t.size()) return "is not a finite number";
  return "is not a number";
}

int unique_column(const std::vector<std::string_view>& header, std::string_view name, const std::string& path,
                  std::int64_t line) {
  int found = -1;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] != name) continue;
    if (found >= 0)
      throw InputError::at(path, line, "column '" + std::string(name) + "' is named twice: columns " +
                                           std::to_string(found + 1) + " and " + std::to_string(i + 1) +
                                           " (which one is meant?)");
    found = static_cast<int>(i);
  }
  return found;
}

namespace {

// Closes a file descriptor when it goes out of scope (every return and throw).
struct FdCloser {
  int fd;
  ~FdCloser() { ::close(fd); }
};

// Reads all of `path` into buf (data()/size()/grow(bytes, keep) as BigBuffer; size()
// starts at 0), returns the length. One read of the size fstat gives for a regular file
// (no growing, no stdio buffer), then one more read to see the end (the file may have
// grown meanwhile); pipes, /proc files and the like (size 0 or not regular) are read in
// doubling chunks. The two messages are those of the former fopen/fread version: a
// directory opens and fails on read (EISDIR).
template <class Buf>
std::size_t read_all(const std::string& path, Buf& buf) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError::at(path, cannot_open_reason(path, "cannot open file"));
  note_input(path);
  const FdCloser closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
    check_memory_budget(path, "reading the whole file (" + format_bytes(static_cast<double>(st.st_size)) + ")",
                        static_cast<double>(st.st_size));
    buf.grow(static_cast<std::size_t>(st.st_size), 0);
  }
  const auto read_into = [&](char* p, std::size_t n) -> std::size_t {
    while (true) {
      const ssize_t r = ::read(fd, p, n);
      if (r >= 0) return static_cast<std::size_t>(r);
      if (errno != EINTR) throw InputError::at(path, "read error (is it a directory?)");
    }
  };
  std::size_t len = 0;
  while (true) {
    if (len == buf.size()) {
      // Full (or nothing known): probe for more before growing, so that a regular file
      // read in one go costs no copy.
      char probe[1 << 12];
      const std::size_t n = read_into(probe, sizeof probe);
      if (n == 0) break;
      const std::size_t want = std::max<std::size_t>(2 * buf.size(), len + (std::size_t{1} << 16));
      check_memory_budget(path, "reading the whole stream (more than " + format_bytes(static_cast<double>(len)) + ")",
                          static_cast<double>(want));
      buf.grow(want, len);
      std::memcpy(buf.data() + len, probe, n);
      len += n;
      continue;
    }
    const std::size_t n = read_into(buf.data() + len, buf.size() - len);
    if (n == 0) break;
    len += n;
  }
  return len;
}

struct StringBuf {
  std::string s;
  char* data() { return s.data(); }
  std::size_t size() const { return s.size(); }
  void grow(std::size_t bytes, std::size_t /*keep: resize keeps everything*/) { s.resize(bytes); }
};

}  // namespace

std::string read_file(const std::string& path) {
  StringBuf b;
  const std::size_t len = read_all(path, b);
  b.s.resize(len);
  return std::move(b.s);
}

namespace detail {

FileText::~FileText() {
  if (mapped) ::munmap(const_cast<char*>(mapped), map_len);
}

FileText read_file_text(const std::string& path) {
  FileText t;
#if defined(__linux__) && defined(MAP_POPULATE)
  // The same checks and messages as read_all, which any case but a plain regular file
  // is left to (it opens the file again and says what is wrong). A FIFO is never opened
  // here: opening and closing it would end its writer's stream (SIGPIPE) before read_all
  // opens it again.
  struct stat path_st {};
  const int fd = ::stat(path.c_str(), &path_st) == 0 && S_ISREG(path_st.st_mode) ? ::open(path.c_str(), O_RDONLY | O_CLOEXEC) : -1;
  if (fd >= 0) {
    const FdCloser closer{fd};
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
      const auto size = static_cast<std::size_t>(st.st_size);
      check_memory_budget(path, "reading the whole file (" + format_bytes(static_cast<double>(size)) + ")",
                          static_cast<double>(size));
      void* m = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (m != MAP_FAILED) {
        char probe = 0;
        if (::pread(fd, &probe, 1, st.st_size) == 0) {  // nothing past the size measured
          note_input(path);
          t.mapped = static_cast<const char*>(m);
          t.map_len = size;
          t.len = size;
          return t;
        }
        ::munmap(m, size);
      }
    }
  }
#endif
  t.len = read_all(path, t.buf);
  return t;
}

}  // namespace detail

}  // namespace forcescape::io
