// Run descriptions as a small document model (docs/run-description.md): read as TOML 1.0
// with toml++ (toml_subset.cpp), then tables by dotted name ("signals.force") holding
// values that are strings, integers, floats, booleans or arrays of them. Dates and times,
// arrays of tables and tables inside arrays are refused with their place (valid TOML that
// no run description uses). Duplicate tables or keys are errors, as TOML says.
//
// Every value remembers its line so the layer above can report "<file>:<line>: ...";
// syntax errors are "<file>:<line>:<column>: ...".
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

// Throws io::InputError "<file>:<line>:<column>: <what>" on the first syntax error.
TomlDocument parse_toml_subset(std::string_view text, const std::string& file);

}  // namespace forcescape::pipeline
