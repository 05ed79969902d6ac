#include "forcescape/io/error.hpp"

namespace forcescape::io {

// Built with append rather than operator+ chains: GCC 12 warns (-Wrestrict, a known false
// positive) on "literal" + std::string temporaries.
InputError InputError::at(const std::string& file, const std::string& what) {
  std::string msg = file;
  msg.append(": ").append(what);
  return InputError(msg);
}

InputError InputError::at(const std::string& file, std::int64_t line, const std::string& what) {
  std::string msg = file;
  msg.append(":").append(std::to_string(line)).append(": ").append(what);
  return InputError(msg);
}

}  // namespace forcescape::io
