// Edge-list CSV reader (CONTRACT.md): u,v,weight with strict validation, errors by line.
#include "forcescape/io/edge_list_csv.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "forcescape/io/csv.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::io {

namespace {
struct PairHash {
  std::size_t operator()(const std::pair<std::int64_t, std::int64_t>& p) const {
    std::uint64_t h = static_cast<std::uint64_t>(p.first) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(p.second) + 0x7F4A7C159E3779B9ull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};
}  // namespace

topology::WeightedGraph read_edge_list_csv(const std::string& path) {
  const std::string text = read_file(path);
  topology::WeightedGraph g;
  std::vector<std::string_view> f;
  std::unordered_set<std::pair<std::int64_t, std::int64_t>, PairHash> seen;
  std::vector<std::int64_t> first_line;
  int cu = -1, cv = -1, cw = -1;
  std::size_t n_cols = 0;
  bool have_header = false;
  for_each_line(text, [&](std::int64_t line_no, std::string_view line) {
    if (line.find('\0') != std::string_view::npos)
      throw InputError::at(path, line_no, "binary data (not a CSV text file)");
    split_csv_line(line, f);
    if (!have_header) {
      for (std::size_t i = 0; i < f.size(); ++i) {
        if (f[i] == "u") cu = static_cast<int>(i);
        if (f[i] == "v") cv = static_cast<int>(i);
        if (f[i] == "weight") cw = static_cast<int>(i);
      }
      if (cu < 0 || cv < 0 || cw < 0)
        throw InputError::at(path, line_no, "header must name the columns u,v,weight");
      n_cols = f.size();
      have_header = true;
      return;
    }
    if (f.size() != n_cols)
      throw InputError::at(path, line_no, "expected " + std::to_string(n_cols) +
                                              " fields, found " + std::to_string(f.size()));
    auto u = parse_int64(f[cu]);
    auto v = parse_int64(f[cv]);
    if (!u || *u < 0)
      throw InputError::at(path, line_no, "u '" + std::string(f[cu]) + "' is not a non-negative integer id");
    if (!v || *v < 0)
      throw InputError::at(path, line_no, "v '" + std::string(f[cv]) + "' is not a non-negative integer id");
    auto w = parse_double(f[cw]);
    if (!w || !std::isfinite(*w))
      throw InputError::at(path, line_no, "weight '" + std::string(f[cw]) + "' is not a finite number");
    if (*w < 0) throw InputError::at(path, line_no, "negative weight " + std::string(f[cw]));
    if (*u == *v)
      throw InputError::at(path, line_no, "self-loop on vertex " + std::to_string(*u));
    auto key = std::minmax(*u, *v);
    if (!seen.insert({key.first, key.second}).second)
      throw InputError::at(path, line_no, "duplicate edge " + std::to_string(key.first) + "-" +
                                              std::to_string(key.second));
    g.edges.push_back({*u, *v, *w});
  });
  if (!have_header) throw InputError::at(path, "empty file (expected a header u,v,weight)");
  return g;
}

}  // namespace forcescape::io
