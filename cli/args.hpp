// A small, strict command-line parser for the subcommands: positionals, "--key value",
// "--key=value" and boolean "--flag". Unknown options are errors (a typo must not be
// silently ignored in a long run). Kept by hand (issue 15), not CLI11 (libcli11-dev): its
// help and error texts are its own, and every command's help text and usage error lines
// are fixed by the command contract (docs/cli.md); this parser is ~90 lines.
#pragma once
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace forcescape::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  // valued: options that take a value; flags: options that do not.
  Args(const std::vector<std::string>& argv, const std::set<std::string>& valued,
       const std::set<std::string>& flags);

  const std::vector<std::string>& positional() const { return positional_; }
  bool flag(const std::string& name) const { return flags_.count(name) > 0; }
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::optional<std::string> get(const std::string& name) const;
  std::string get_or(const std::string& name, const std::string& fallback) const;
  double get_double(const std::string& name, double fallback) const;
  long long get_int(const std::string& name, long long fallback) const;
  bool help() const { return help_; }

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
  bool help_ = false;
};

// A command group's first word (`diagram`, `series`, `measures`): none prints the group's
// help on stderr (exit 2), --help or -h on stdout (exit 0); a kind gives nullopt.
std::optional<int> group_help(const std::vector<std::string>& argv, const char* help);

// "0,1" -> {0,1}; throws UsageError on anything else.
std::vector<int> parse_int_list(const std::string& s, const std::string& option);

}  // namespace forcescape::cli
