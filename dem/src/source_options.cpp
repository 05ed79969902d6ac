// Text forms of the shared import options (see source_options.hpp).
#include "forcescape/dem/source_options.hpp"

#include <charconv>
#include <stdexcept>

#include "forcescape/common/split.hpp"

namespace forcescape::dem {

namespace {
std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  for (auto f : common::split_fields(s, ',')) out.emplace_back(f);
  return out;
}
}  // namespace

std::vector<std::int64_t> parse_id_list(const std::string& s, const std::string& option) {
  std::vector<std::int64_t> out;
  if (s.empty()) return out;
  for (const auto& t : split_commas(s)) {
    std::int64_t v = 0;
    auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
      throw std::invalid_argument("--" + option + ": '" + t + "' is not an integer");
    out.push_back(v);
  }
  return out;
}

Vec3 parse_vec3(const std::string& s, const std::string& option) {
  const auto parts = split_commas(s);
  if (parts.size() < 2 || parts.size() > 3)
    throw std::invalid_argument("--" + option + ": expected x,y[,z]");
  Vec3 v;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    double x = 0;
    const auto& t = parts[k];
    auto r = std::from_chars(t.data(), t.data() + t.size(), x);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
      throw std::invalid_argument("--" + option + ": '" + t + "' is not a number");
    v[static_cast<int>(k)] = x;
  }
  return v;
}

std::vector<std::pair<std::string, std::string>> parse_column_names(const std::string& s, const std::string& label) {
  std::vector<std::pair<std::string, std::string>> out;
  if (s.empty()) return out;
  for (const auto& item : split_commas(s)) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw std::invalid_argument(label + ": '" + item + "' is not name=header");
    out.emplace_back(item.substr(0, eq), item.substr(eq + 1));
  }
  return out;
}

}  // namespace forcescape::dem
