// Edge-list CSV reader (docs/architecture.md, "File formats"): u,v,weight with strict validation, errors by line.
//
// The first bad row in file order is reported; a duplicate edge is reported at its second
// occurrence. The duplicate check runs after the rows are parsed, by sorting: the edges
// read before the first bad row (all of them if there is none) are keyed (lo, hi, index)
// and radix-sorted, and the smallest index repeating an earlier pair is the first
// duplicate. If there is one it is reported (its line comes before any bad row's), else
// the bad row. This replaced a std::unordered_set of pairs filled row by row: on a
// 90,000-edge packing its nodes and cache misses, with read_file growing a std::string,
// were ~40% of `forcescape diagram graph`. The text, the edges and the sort keys are on
// 2 MB pages where the kernel allows (big_buffer.hpp): first-touch page faults on this
// VM were the other half of the cost.
#include "forcescape/io/edge_list_csv.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <optional>
#include <utility>

#include "big_buffer.hpp"
#include "file_text.hpp"
#include "forcescape/io/csv.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::io {

namespace {

std::size_t count_lines(std::string_view text) {
  std::size_t n = 1;
  const char* p = text.data();
  const char* end = p + text.size();
  while (p < end) {
    const void* nl = std::memchr(p, '\n', static_cast<std::size_t>(end - p));
    if (!nl) break;
    ++n;
    p = static_cast<const char*>(nl) + 1;
  }
  return n;
}

// Stable LSD radix sort of a[0..n) by bits [lo_bit, lo_bit + bits) of each key, 11 bits
// a pass, skipping passes where every key has the same digit. b is scratch of n keys;
// returns a or b, whichever holds the result.
std::uint64_t* radix_sort(std::uint64_t* a, std::uint64_t* b, std::size_t n, int lo_bit, int bits) {
  constexpr int kDigit = 11;
  constexpr std::uint64_t kMask = (std::uint64_t{1} << kDigit) - 1;
  std::vector<std::size_t> start(std::size_t{1} << kDigit);
  for (int shift = lo_bit; shift < lo_bit + bits; shift += kDigit) {
    std::fill(start.begin(), start.end(), 0);
    for (std::size_t i = 0; i < n; ++i) ++start[(a[i] >> shift) & kMask];
    if (start[(a[0] >> shift) & kMask] == n) continue;
    std::size_t sum = 0;
    for (auto& c : start) sum += std::exchange(c, sum);
    for (std::size_t i = 0; i < n; ++i) b[start[(a[i] >> shift) & kMask]++] = a[i];
    std::swap(a, b);
  }
  return a;
}

// Index of the first edge (in order) that repeats an earlier one as an undirected pair.
std::optional<std::size_t> first_duplicate(const std::vector<topology::WeightedEdge>& edges) {
  const std::size_t n = edges.size();
  if (n < 2) return std::nullopt;
  std::uint64_t max_id = 0;
  for (const auto& e : edges)
    max_id = std::max({max_id, static_cast<std::uint64_t>(e.u), static_cast<std::uint64_t>(e.v)});
  const int id_bits = static_cast<int>(std::bit_width(max_id));
  const int idx_bits = static_cast<int>(std::bit_width(static_cast<std::uint64_t>(n - 1)));
  std::size_t best = n;
  if (2 * id_bits + idx_bits <= 64) {
    // One word per edge: lo | hi | index. The keys start in index order and the sort is
    // stable and leaves the index bits out, so equal pairs stay in index order: in a run
    // of equal pairs the second is that pair's first repeat.
    detail::BigBuffer buf(2 * n * sizeof(std::uint64_t));
    auto* keys = reinterpret_cast<std::uint64_t*>(buf.data());
    for (std::size_t i = 0; i < n; ++i) {
      const auto lo = static_cast<std::uint64_t>(std::min(edges[i].u, edges[i].v));
      const auto hi = static_cast<std::uint64_t>(std::max(edges[i].u, edges[i].v));
      keys[i] = lo << (id_bits + idx_bits) | hi << idx_bits | i;
    }
    const std::uint64_t* s = radix_sort(keys, keys + n, n, idx_bits, 2 * id_bits);
    const std::uint64_t idx_mask = (std::uint64_t{1} << idx_bits) - 1;
    for (std::size_t i = 1; i < n; ++i)
      if (((s[i] ^ s[i - 1]) >> idx_bits) == 0) best = std::min(best, static_cast<std::size_t>(s[i] & idx_mask));
  } else {
    // Ids too large to pack (beyond ~2^(64 - log2 n)/2): a comparison sort.
    struct Key {
      std::int64_t lo, hi;
      std::size_t idx;
    };
    std::vector<Key> keys(n);
    for (std::size_t i = 0; i < n; ++i)
      keys[i] = {std::min(edges[i].u, edges[i].v), std::max(edges[i].u, edges[i].v), i};
    std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
      return a.lo != b.lo ? a.lo < b.lo : a.hi != b.hi ? a.hi < b.hi : a.idx < b.idx;
    });
    for (std::size_t i = 1; i < n; ++i)
      if (keys[i].lo == keys[i - 1].lo && keys[i].hi == keys[i - 1].hi) best = std::min(best, keys[i].idx);
  }
  if (best == n) return std::nullopt;
  return best;
}

// The line number of edge `row` (0-based): rows are the non-blank lines after the header,
// one edge each up to the first bad one.
std::int64_t line_of_row(std::string_view text, std::size_t row) {
  std::size_t seen = 0;
  std::int64_t found = 0;
  for_each_line(text, [&](std::int64_t line_no, std::string_view) {
    if (seen++ == row + 1) found = line_no;  // seen 0 is the header
  });
  return found;
}

}  // namespace

topology::WeightedGraph read_edge_list_csv(const std::string& path) {
  const detail::FileText file = detail::read_file_text(path);
  const std::string_view text = file.view();
  topology::WeightedGraph g;
  // An upper bound on the edges: the lines, and at most one row per 6 bytes ("0,1,0\n"),
  // capped at 4M so that a huge hostile file does not reserve gigabytes before its first
  // line is read (past that the vector grows as usual). Only reserved (address space):
  // pages are touched as rows come.
  constexpr std::size_t kMaxReserve = std::size_t{1} << 22;
  detail::reserve_huge(g.edges, std::min({count_lines(text), text.size() / 6 + 2, kMaxReserve}));
  std::vector<std::string_view> f;
  int cu = -1, cv = -1, cw = -1;
  std::size_t n_cols = 0;
  bool have_header = false;
  std::optional<InputError> bad_row;
  try {
    for_each_line(text, [&](std::int64_t line_no, std::string_view line) {
      if (std::memchr(line.data(), '\0', line.size()) != nullptr)
        throw InputError::at(path, line_no, "binary data (not a CSV text file)");
      split_csv_line(line, f);
      if (!have_header) {
        cu = unique_column(f, "u", path, line_no);
        cv = unique_column(f, "v", path, line_no);
        cw = unique_column(f, "weight", path, line_no);
        if (cu < 0 || cv < 0 || cw < 0)
          throw InputError::at(path, line_no, "header must name the columns u,v,weight (found " +
                                                  quote(line) + ")");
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
        throw InputError::at(path, line_no, "u " + quote(f[cu]) + " is not a non-negative integer id");
      if (!v || *v < 0)
        throw InputError::at(path, line_no, "v " + quote(f[cv]) + " is not a non-negative integer id");
      auto w = parse_double(f[cw]);
      if (!w || !std::isfinite(*w))
        throw InputError::at(path, line_no, "weight " + quote(f[cw]) + " " + number_problem(f[cw]));
      if (*w < 0) throw InputError::at(path, line_no, "negative weight " + quote(f[cw]));
      if (*u == *v)
        throw InputError::at(path, line_no, "self-loop on vertex " + std::to_string(*u));
      g.edges.push_back({*u, *v, *w});
    });
  } catch (const InputError& e) {
    bad_row = e;
  }
  if (const auto dup = first_duplicate(g.edges)) {
    const auto& e = g.edges[*dup];
    throw InputError::at(path, line_of_row(text, *dup),
                         "duplicate edge " + std::to_string(std::min(e.u, e.v)) + "-" +
                             std::to_string(std::max(e.u, e.v)));
  }
  if (bad_row) throw *bad_row;
  if (!have_header) throw InputError::at(path, "empty file (expected a header u,v,weight)");
  return g;
}

}  // namespace forcescape::io
