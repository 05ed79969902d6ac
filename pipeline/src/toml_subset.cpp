// Run descriptions are read with toml++ (Debian's libtomlplusplus-dev 3.3, TOML 1.0: the
// full syntax, errors with line and column), then mapped onto the small document model
// of toml_subset.hpp: tables by dotted name, values that are strings, integers, floats,
// booleans or arrays of them. What a run description never uses is refused with its
// line: dates and times, arrays of tables, tables inside arrays.
#include "forcescape/pipeline/toml_subset.hpp"

#include <string>

#include <toml++/toml.h>

#include "forcescape/io/error.hpp"

namespace forcescape::pipeline {

const char* TomlValue::type_name() const {
  switch (v.index()) {
    case 0: return "string";
    case 1: return "integer";
    case 2: return "float";
    case 3: return "boolean";
    default: return "array";
  }
}

namespace {

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

[[noreturn]] void refuse(const std::string& file, const toml::node& n, const std::string& what) {
  throw io::InputError(file + ":" + std::to_string(n.source().begin.line) + ":" +
                       std::to_string(n.source().begin.column) + ": " + what);
}

TomlValue value_of(const toml::node& n, const std::string& file, const std::string& key) {
  TomlValue out;
  out.line = line_of(n);
  if (auto s = n.as_string()) out.v = s->get();
  else if (auto i = n.as_integer()) out.v = i->get();
  else if (auto f = n.as_floating_point()) out.v = f->get();
  else if (auto b = n.as_boolean()) out.v = b->get();
  else if (auto a = n.as_array()) {
    TomlValue::Array items;
    items.reserve(a->size());
    for (const toml::node& e : *a) {
      if (e.is_table()) refuse(file, e, "'" + key + "': tables inside arrays are not used in run descriptions");
      items.push_back(value_of(e, file, key));
    }
    out.v = std::move(items);
  } else {
    refuse(file, n, "'" + key + "': dates and times are not used in run descriptions (write a string or a number)");
  }
  return out;
}

// Tables by dotted name; a table is listed when it holds a value or is empty (an
// explicit [header]); parents that only hold tables ([a] of [a.b]) are not.
void walk(const toml::table& t, const std::string& name, const std::string& file, TomlDocument& doc) {
  bool has_value = false;
  for (const auto& [k, node] : t) {
    const std::string key(k.str());
    if (const toml::table* sub = node.as_table()) {
      walk(*sub, name.empty() ? key : name + "." + key, file, doc);
      continue;
    }
    if (const toml::array* a = node.as_array(); a && a->is_array_of_tables() && !a->empty())
      refuse(file, node, "'" + key + "': arrays of tables ([[...]]) are not used in run descriptions");
    has_value = true;
    doc.tables[name].entries.emplace(key, value_of(node, file, key));
  }
  if (!name.empty() && (has_value || t.empty())) doc.tables[name].line = line_of(t);
}

}  // namespace

TomlDocument parse_toml_subset(std::string_view text, const std::string& file) {
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw io::InputError(file + ":" + std::to_string(e.source().begin.line) + ":" +
                         std::to_string(e.source().begin.column) + ": " + std::string(e.description()));
  }
  TomlDocument doc;
  doc.file = file;
  doc.tables[""];
  walk(root, "", file, doc);
  return doc;
}

}  // namespace forcescape::pipeline
