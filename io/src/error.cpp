#include "forcescape/io/error.hpp"

namespace forcescape::io {

InputError InputError::at(const std::string& file, const std::string& what) {
  return InputError(file + ": " + what);
}

InputError InputError::at(const std::string& file, std::int64_t line, const std::string& what) {
  return InputError(file + ":" + std::to_string(line) + ": " + what);
}

}  // namespace forcescape::io
