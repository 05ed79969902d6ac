// InputError: the one kind of error a reader raises on bad input. Its message is the
// single line the CLI prints: "<file>:<line>: <what is wrong>" (line omitted when
// unknown; "frame K" or "timestep T" in place of a line where that is what is known).
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>

namespace forcescape::io {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& msg) : std::runtime_error(msg) {}
  // "<file>: <what>"
  static InputError at(const std::string& file, const std::string& what);
  // "<file>:<line>: <what>"  (line is 1-based)
  static InputError at(const std::string& file, std::int64_t line, const std::string& what);
};

}  // namespace forcescape::io
