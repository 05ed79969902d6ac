// LineSource: buffered line reader over zlib (gzip or plain files, transparently),
// shared by the dump and CSV importers. Private to forcescape_dem (zlib stays out of
// the public headers).
#pragma once
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "forcescape/io/budget.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/io/inputs.hpp"

namespace forcescape::dem {

class LineSource {
 public:
  explicit LineSource(const std::string& path) : path_(path) {
    gz_ = gzopen(path.c_str(), "rb");
    if (gz_) io::note_input(path);
    if (!gz_) throw io::InputError::at(path, "cannot open file");
    gzbuffer(gz_, 1 << 18);
    buf_.resize(1 << 20);
    max_line_ = io::max_line_bytes();
  }
  ~LineSource() {
    if (gz_) gzclose(gz_);
  }
  LineSource(const LineSource&) = delete;
  LineSource& operator=(const LineSource&) = delete;

  // Next line without its terminator (and without a trailing \r); false at EOF.
  bool next(std::string_view& line) {
    for (;;) {
      const char* b = buf_.data() + pos_;
      const char* e = buf_.data() + end_;
      const void* nl = std::memchr(b, '\n', static_cast<std::size_t>(e - b));
      if (nl) {
        const char* p = static_cast<const char*>(nl);
        std::size_t len = static_cast<std::size_t>(p - b);
        if (len > 0 && b[len - 1] == '\r') --len;
        line = std::string_view(b, len);
        pos_ = static_cast<std::size_t>(p - buf_.data()) + 1;
        ++line_no_;
        return true;
      }
      if (eof_) {
        if (pos_ == end_) return false;
        std::size_t len = end_ - pos_;
        if (len > 0 && b[len - 1] == '\r') --len;
        line = std::string_view(b, len);
        pos_ = end_;
        ++line_no_;
        return true;
      }
      fill();
    }
  }
  std::int64_t line_no() const { return line_no_; }

 private:
  void fill() {
    // Keep the unfinished line, grow if one line fills the whole buffer.
    std::size_t rest = end_ - pos_;
    if (pos_ > 0) std::memmove(buf_.data(), buf_.data() + pos_, rest);
    pos_ = 0;
    end_ = rest;
    if (end_ == buf_.size()) {
      // One line fills the buffer: grow, up to the budget's line bound (a 2 MB .gz of
      // spaces is 2 GB on one line).
      if (end_ >= max_line_) throw io::line_too_long(path_, line_no_ + 1, max_line_);
      buf_.resize(std::min<std::size_t>(buf_.size() * 2, max_line_ + 1));
    }
    const auto want = static_cast<unsigned>(std::min<std::size_t>(buf_.size() - end_, 1u << 30));
    const int got = gzread(gz_, buf_.data() + end_, want);
    if (got < 0) {
      int err = 0;
      const char* msg = gzerror(gz_, &err);
      throw io::InputError::at(path_, std::string("read error: ") + (msg ? msg : "?"));
    }
    if (got == 0) {
      // gzread returns 0 at EOF; a truncated .gz also ends here (gzerror says so).
      int err = 0;
      gzerror(gz_, &err);
      // zlib reports a gzip file cut short as Z_BUF_ERROR ("unexpected end of file").
      if (err != Z_OK)
        throw io::InputError::at(path_, "corrupt or truncated gzip stream (after line " +
                                            std::to_string(line_no_) + ")");
      eof_ = true;
    }
    end_ += static_cast<std::size_t>(got);
  }

  std::string path_;
  gzFile gz_ = nullptr;
  std::vector<char> buf_;
  std::size_t pos_ = 0, end_ = 0;
  bool eof_ = false;
  std::int64_t line_no_ = 0;
  std::size_t max_line_ = 0;
};

}  // namespace forcescape::dem
