// A strict parser for the small TOML subset run descriptions use (docs/run-description.md).
//
// Supported: comments (#), blank lines, table headers [name] and [a.b], and
// `key = value` with value one of: a basic string "..." (escapes \" \\ \n \t),
// a literal string '...', an integer, a float (1.5, 1e-3, inf, nan), true/false,
// and a one-line array [v, v, ...] of those (arrays may nest: [[0, 10], [20, 30]]).
// Not supported (an error, never silently misread): inline tables, arrays of tables,
// multi-line strings and arrays, dotted keys, dates. Duplicate tables or keys are errors.
//
// Every value remembers its line so the layer above can report "<file>:<line>: ...".
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace forcescape::pipeline {

struct TomlValue {
  using Array = std::vector<TomlValue>;
  std::variant<std::string, std::int64_t, double, bool, Array> v;
  int line = 0;

  bool is_string() const { return std::holds_alternative<std::string>(v); }
  bool is_int() const { return std::holds_alternative<std::int64_t>(v); }
  bool is_number() const { return is_int() || std::holds_alternative<double>(v); }
  bool is_bool() const { return std::holds_alternative<bool>(v); }
  bool is_array() const { return std::holds_alternative<Array>(v); }
  const char* type_name() const;
};

struct TomlTable {
  int line = 0;                              // line of the [header]; 0 for the root
  std::map<std::string, TomlValue> entries;  // key -> value
};

struct TomlDocument {
  std::string file;                          // for error messages
  std::map<std::string, TomlTable> tables;   // "" is the root table
};

// Throws io::InputError "<file>:<line>: <what>" on the first syntax error.
TomlDocument parse_toml_subset(std::string_view text, const std::string& file);

}  // namespace forcescape::pipeline
