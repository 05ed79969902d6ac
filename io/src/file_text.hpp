// A whole file as text, for the readers that parse big files (edge lists, diagrams):
// the same reading and messages as read_file (csv.hpp), into a BigBuffer instead of a
// std::string (no per-page faults on a large file, see big_buffer.hpp).
#pragma once
#include <string>
#include <string_view>

#include "big_buffer.hpp"

namespace forcescape::io::detail {

struct FileText {
  BigBuffer buf;
  std::size_t len = 0;
  std::string_view view() const { return {buf.data(), len}; }
};

// Throws InputError "<path>: cannot open file" / "<path>: read error (is it a directory?)".
FileText read_file_text(const std::string& path);

}  // namespace forcescape::io::detail
