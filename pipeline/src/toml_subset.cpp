// The strict TOML-subset parser (see toml_subset.hpp for what is accepted).
#include "forcescape/pipeline/toml_subset.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>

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

class LineParser {
 public:
  LineParser(std::string_view s, const std::string& file, int line)
      : s_(s), file_(file), line_(line) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw io::InputError::at(file_, line_, what);
  }
  void skip_ws() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t')) ++pos_;
  }
  bool at_end_or_comment() {
    skip_ws();
    return pos_ >= s_.size() || s_[pos_] == '#';
  }
  char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  bool eat(char c) {
    skip_ws();
    if (peek() != c) return false;
    ++pos_;
    return true;
  }

  std::string key() {
    skip_ws();
    std::size_t start = pos_;
    while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) ||
                                s_[pos_] == '_' || s_[pos_] == '-'))
      ++pos_;
    if (pos_ == start) {
      if (peek() == '"' || peek() == '\'') fail("quoted keys are not supported; use bare keys");
      fail("expected a key (letters, digits, _ or -)");
    }
    return std::string(s_.substr(start, pos_ - start));
  }

  TomlValue value(int depth = 0) {
    skip_ws();
    TomlValue out;
    out.line = line_;
    char c = peek();
    if (c == '"') {
      out.v = basic_string();
    } else if (c == '\'') {
      out.v = literal_string();
    } else if (c == '[') {
      if (depth > 8) fail("arrays nested too deeply");
      ++pos_;
      TomlValue::Array arr;
      skip_ws();
      if (peek() == ']') {
        ++pos_;
      } else {
        while (true) {
          arr.push_back(value(depth + 1));
          skip_ws();
          if (peek() == ',') {
            ++pos_;
            skip_ws();
            if (peek() == ']') {  // trailing comma
              ++pos_;
              break;
            }
            continue;
          }
          if (peek() == ']') {
            ++pos_;
            break;
          }
          if (pos_ >= s_.size() || peek() == '#')
            fail("unterminated array (arrays must fit on one line)");
          fail(std::string("expected ',' or ']' in array, found '") + peek() + "'");
        }
      }
      out.v = std::move(arr);
    } else if (c == '{') {
      fail("inline tables are not supported; use a [table] header");
    } else {
      out.v = scalar(out);
    }
    return out;
  }

  std::size_t pos() const { return pos_; }

 private:
  std::string basic_string() {
    if (s_.substr(pos_, 3) == "\"\"\"") fail("multi-line strings are not supported");
    ++pos_;
    std::string out;
    while (true) {
      if (pos_ >= s_.size()) fail("unterminated string");
      char c = s_[pos_++];
      if (c == '"') break;
      if (c == '\\') {
        if (pos_ >= s_.size()) fail("unterminated string");
        char e = s_[pos_++];
        switch (e) {
          case '"': out += '"'; break;
          case '\\': out += '\\'; break;
          case 'n': out += '\n'; break;
          case 't': out += '\t'; break;
          default: fail(std::string("unsupported escape \\") + e + " in string");
        }
      } else if ((static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f) {
        fail("control character " + io::quote(std::string_view(&c, 1)) +
             " in a string (TOML allows none but tab; write \\n or \\t)");
      } else {
        out += c;
      }
    }
    return out;
  }
  std::string literal_string() {
    if (s_.substr(pos_, 3) == "'''") fail("multi-line strings are not supported");
    ++pos_;
    std::size_t end = s_.find('\'', pos_);
    if (end == std::string_view::npos) fail("unterminated string");
    std::string out(s_.substr(pos_, end - pos_));
    for (char c : out)
      if ((static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f)
        fail("control character " + io::quote(std::string_view(&c, 1)) + " in a string (TOML allows none but tab)");
    pos_ = end + 1;
    return out;
  }
  std::variant<std::string, std::int64_t, double, bool, TomlValue::Array> scalar(
      const TomlValue&) {
    std::size_t start = pos_;
    while (pos_ < s_.size() && s_[pos_] != ',' && s_[pos_] != ']' && s_[pos_] != '#' &&
           s_[pos_] != ' ' && s_[pos_] != '\t')
      ++pos_;
    std::string_view tok = s_.substr(start, pos_ - start);
    if (tok.empty()) fail("expected a value");
    if (tok == "true") return true;
    if (tok == "false") return false;
    std::string t;  // TOML allows '_' between digits, only there (1_000, not 1__0 or _1)
    for (std::size_t k = 0; k < tok.size(); ++k) {
      if (tok[k] != '_') {
        t += tok[k];
        continue;
      }
      const bool ok = k > 0 && k + 1 < tok.size() && std::isdigit(static_cast<unsigned char>(tok[k - 1])) &&
                      std::isdigit(static_cast<unsigned char>(tok[k + 1]));
      if (!ok)
        fail("number " + io::quote(tok) + ": an underscore must stand between two digits (e.g. 1_000)");
    }
    std::string_view body = t;
    bool neg = false;
    if (!body.empty() && (body[0] == '+' || body[0] == '-')) {
      neg = body[0] == '-';
      body.remove_prefix(1);
    }
    if (body == "inf") return neg ? -std::numeric_limits<double>::infinity()
                                  : std::numeric_limits<double>::infinity();
    if (body == "nan") return std::numeric_limits<double>::quiet_NaN();
    bool is_float = t.find_first_of(".eE") != std::string::npos;
    const char* b = t.data() + (t[0] == '+' ? 1 : 0);
    const char* e = t.data() + t.size();
    if (!is_float) {
      std::int64_t iv = 0;
      auto r = std::from_chars(b, e, iv);
      if (r.ec == std::errc() && r.ptr == e) return iv;
      if (r.ec == std::errc::result_out_of_range) fail("integer out of range: " + t);
    } else {
      double dv = 0;
      auto r = std::from_chars(b, e, dv);
      if (r.ec == std::errc() && r.ptr == e) return dv;
    }
    fail("not a value: '" + std::string(tok) +
         "' (strings need quotes; values are strings, numbers, true/false or [arrays])");
  }

  std::string_view s_;
  const std::string& file_;
  int line_;
  std::size_t pos_ = 0;
};

}  // namespace

TomlDocument parse_toml_subset(std::string_view text, const std::string& file) {
  TomlDocument doc;
  doc.file = file;
  doc.tables[""];
  TomlTable* current = &doc.tables[""];
  int line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++line_no;
    pos = end + 1;

    LineParser p(line, file, line_no);
    if (p.at_end_or_comment()) {
      if (end == text.size()) break;
      continue;
    }
    if (p.eat('[')) {
      if (p.peek() == '[') p.fail("arrays of tables ([[...]]) are not supported");
      std::string name = p.key();
      while (p.eat('.')) {
        name += '.';
        name += p.key();
      }
      if (!p.eat(']')) p.fail("expected ']' to close the table header");
      if (!p.at_end_or_comment()) p.fail("unexpected text after the table header");
      if (doc.tables.count(name)) {
        p.fail("table [" + name + "] defined twice (first at line " +
               std::to_string(doc.tables[name].line) + ")");
      }
      current = &doc.tables[name];
      current->line = line_no;
    } else {
      std::string k = p.key();
      if (p.eat('.')) p.fail("dotted keys are not supported; use a [table] header");
      if (!p.eat('=')) p.fail("expected '=' after key '" + k + "'");
      TomlValue v = p.value();
      if (!p.at_end_or_comment()) p.fail("unexpected text after the value of '" + k + "'");
      if (current->entries.count(k)) {
        p.fail("key '" + k + "' set twice (first at line " +
               std::to_string(current->entries[k].line) + ")");
      }
      current->entries.emplace(std::move(k), std::move(v));
    }
    if (end == text.size()) break;
  }
  return doc;
}

}  // namespace forcescape::pipeline
