// A whole file as text, for the readers that parse big files (edge lists, diagrams):
// the same reading and messages as read_file (csv.hpp), into a BigBuffer instead of a
// std::string (no per-page faults on a large file, see big_buffer.hpp).
#pragma once
#include <string>
#include <string_view>

#include "big_buffer.hpp"

namespace forcescape::io::detail {

// A regular file is mapped (read-only, populated: its pages are the page cache's, not
// a copy; reading 2.9 MB into a buffer cost ~1 ms of zeroing and copying, a fifth of
// the edge-list reader); anything else (pipes, /proc files, a file that grew since it
// was measured, a failed mapping) is read into `buf`. (A file truncated by another
// process while it is mapped would end the reader with SIGBUS; inputs are not
// rewritten under a running command.)
struct FileText {
  BigBuffer buf;
  std::size_t len = 0;
  const char* mapped = nullptr;  // the mapping, of map_len bytes, when there is one
  std::size_t map_len = 0;
  FileText() = default;
  FileText(FileText&& o) noexcept
      : buf(static_cast<BigBuffer&&>(o.buf)), len(o.len), mapped(o.mapped), map_len(o.map_len) {
    o.mapped = nullptr;
    o.map_len = 0;
  }
  FileText& operator=(FileText&&) = delete;
  ~FileText();
  std::string_view view() const { return {mapped ? mapped : buf.data(), len}; }
};

// Throws InputError "<path>: cannot open file" / "<path>: read error (is it a directory?)".
FileText read_file_text(const std::string& path);

}  // namespace forcescape::io::detail
