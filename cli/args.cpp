#include "args.hpp"

#include <charconv>
#include <cstdio>
#include <cmath>

#include "forcescape/common/split.hpp"

namespace forcescape::cli {

Args::Args(const std::vector<std::string>& argv, const std::set<std::string>& valued,
           const std::set<std::string>& flags) {
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a == "-h" || a == "--help") {
      help_ = true;
      continue;
    }
    if (a.size() > 2 && a.rfind("--", 0) == 0) {
      std::string key = a.substr(2), value;
      bool inline_value = false;
      if (auto eq = key.find('='); eq != std::string::npos) {
        value = key.substr(eq + 1);
        key = key.substr(0, eq);
        inline_value = true;
      }
      if (flags.count(key)) {
        if (inline_value) throw UsageError("option --" + key + " takes no value");
        flags_.insert(key);
      } else if (valued.count(key)) {
        if (!inline_value) {
          if (i + 1 >= argv.size()) throw UsageError("option --" + key + " needs a value");
          value = argv[++i];
        }
        values_[key] = value;
      } else {
        throw UsageError("unknown option --" + key + " (see --help)");
      }
    } else {
      positional_.push_back(a);
    }
  }
}

std::optional<std::string> Args::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string Args::get_or(const std::string& name, const std::string& fallback) const {
  auto v = get(name);
  return v ? *v : fallback;
}

double Args::get_double(const std::string& name, double fallback) const {
  auto v = get(name);
  if (!v) return fallback;
  double x = 0;
  auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
  if (ec != std::errc() || p != v->data() + v->size() || !std::isfinite(x))
    throw UsageError("option --" + name + ": '" + *v + "' is not a finite number");
  return x;
}

long long Args::get_int(const std::string& name, long long fallback) const {
  auto v = get(name);
  if (!v) return fallback;
  long long x = 0;
  auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
  if (ec != std::errc() || p != v->data() + v->size())
    throw UsageError("option --" + name + ": '" + *v + "' is not an integer");
  return x;
}

std::vector<int> parse_int_list(const std::string& s, const std::string& option) {
  std::vector<int> out;
  for (const auto tok : common::split_fields(s, ',')) {
    int x = 0;
    auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), x);
    if (tok.empty() || ec != std::errc() || p != tok.data() + tok.size())
      throw UsageError("option --" + option + ": '" + s + "' is not a comma-separated list of integers");
    out.push_back(x);
  }
  return out;
}

std::optional<int> group_help(const std::vector<std::string>& argv, const char* help) {
  if (!argv.empty() && argv[0] != "--help" && argv[0] != "-h") return std::nullopt;
  std::fputs(help, argv.empty() ? stderr : stdout);
  return argv.empty() ? 2 : 0;
}

}  // namespace forcescape::cli
