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
#include <charconv>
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
  if (max_id < 4 * static_cast<std::uint64_t>(n) + 1024 && n < (std::uint64_t{1} << 30)) {
    // Small ids (particle ids: the usual case): the larger ends (with their index)
    // grouped by the smaller end, one counting sort, stable, so each group is in index
    // order; a vertex stamp per group finds the repeats, the smallest index among them
    // is the first duplicate. About half the time of the radix sort below, in a third
    // of its memory (zero-filled, so no stamp needs clearing: stamps are v + 1).
    const std::size_t nv = static_cast<std::size_t>(max_id) + 1;
    detail::BigBuffer buf(((nv + 1) + nv + 2 * n) * sizeof(std::uint32_t));
    auto* count = reinterpret_cast<std::uint32_t*>(buf.data());
    std::uint32_t* stamp = count + nv + 1;
    std::uint32_t* hi_of = stamp + nv;
    std::uint32_t* idx_of = hi_of + n;
    for (const auto& e : edges) ++count[static_cast<std::size_t>(std::min(e.u, e.v)) + 1];
    for (std::size_t v = 0; v < nv; ++v) count[v + 1] += count[v];
    for (std::size_t i = 0; i < n; ++i) {
      const auto lo = static_cast<std::size_t>(std::min(edges[i].u, edges[i].v));
      const std::uint32_t slot = count[lo]++;
      hi_of[slot] = static_cast<std::uint32_t>(std::max(edges[i].u, edges[i].v));
      idx_of[slot] = static_cast<std::uint32_t>(i);
    }
    for (std::size_t v = 0, k = 0; v < nv; ++v)  // group v ends at count[v] now
      for (const std::size_t end = count[v]; k < end; ++k) {
        if (stamp[hi_of[k]] == v + 1) best = std::min<std::size_t>(best, idx_of[k]);
        stamp[hi_of[k]] = static_cast<std::uint32_t>(v + 1);
      }
  } else if (2 * id_bits + idx_bits <= 64) {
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

// One data row at p (text ends at end) in the common form: n_cols fields, the id columns
// plain digits (at most 18), the weight anything std::from_chars reads as a finite
// double >= 0, fields separated by ',' with spaces or tabs around them (and '\r' before
// a separator or the line's end), u != v. Returns the start of the next line, or
// nullptr for anything else, without judging it: that line goes through the general
// code (split_csv_line, parse_int64, parse_double), which accepts it with the same
// values ("+3", "-0", 19-digit ids, ...) or throws the message it always has, and skips
// it if blank. So this path only decides faster, on a subset of what the general code
// accepts, with the same edge; it finds the line's end as it goes (no memchr a line, no
// per-row std::string or field vector, no locale).
const char* fast_row(const char* p, const char* end, int n_cols, int cu, int cv, int cw, topology::WeightedEdge& e) {
  for (int k = 0; k < n_cols; ++k) {
    while (p < end && (*p == ' ' || *p == '\t')) ++p;
    if (k == cu || k == cv) {
      const char* s = p;
      std::uint64_t x = 0;
      while (p < end && static_cast<unsigned char>(*p - '0') < 10) x = 10 * x + static_cast<unsigned>(*p++ - '0');
      if (p == s || p - s > 18) return nullptr;
      (k == cu ? e.u : e.v) = static_cast<std::int64_t>(x);
    } else if (k == cw) {
      double w = 0;
      const auto [q, ec] = std::from_chars(p, end, w);
      if (ec != std::errc() || q == p || !std::isfinite(w) || w < 0) return nullptr;
      e.weight = w;
      p = q;
    } else {
      // A column the graph does not use: only the count of fields matters.
      while (p < end && *p != ',' && *p != '\n') ++p;
    }
    // After a value: trailing blanks, then ',' (or the line's end after the last field).
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
    if (k + 1 < n_cols) {
      if (p == end || *p != ',') return nullptr;
      ++p;
    } else if (p != end) {
      if (*p != '\n') return nullptr;
      ++p;
    }
  }
  return e.u != e.v ? p : nullptr;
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

// The general code for one line: the header (the columns u, v, weight), or a row that
// fast_row leaves to it (split_csv_line, parse_int64, parse_double, every message).
struct GeneralRows {
  const std::string& path;
  topology::WeightedGraph& g;
  std::vector<std::string_view> f;
  int cu = -1, cv = -1, cw = -1;
  std::size_t n_cols = 0;
  bool have_header = false;

  void line(std::int64_t line_no, std::string_view text) {
    if (std::memchr(text.data(), '\0', text.size()) != nullptr)
      throw InputError::at(path, line_no, "binary data (not a CSV text file)");
    split_csv_line(text, f);
    if (!have_header) header(line_no, text);
    else row(line_no);
  }

  void header(std::int64_t line_no, std::string_view text) {
    cu = unique_column(f, "u", path, line_no);
    cv = unique_column(f, "v", path, line_no);
    cw = unique_column(f, "weight", path, line_no);
    if (cu < 0 || cv < 0 || cw < 0)
      throw InputError::at(path, line_no, "header must name the columns u,v,weight (found " +
                                              quote(text) + ")");
    n_cols = f.size();
    have_header = true;
  }

  void row(std::int64_t line_no) {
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
  }
};

// Every line of the text into rows.g: fast_row first when `fast` and past the header,
// the general code otherwise. for_each_line (csv.hpp) by hand: the same lines, numbers
// and blank lines skipped.
void read_lines(std::string_view text, bool fast, GeneralRows& rows) {
  std::size_t pos = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
  std::int64_t line_no = 0;
  const char* const base = text.data();
  const char* const text_end = base + text.size();
  while (pos < text.size()) {
    if (fast && rows.have_header) {
      topology::WeightedEdge edge;
      if (const char* next = fast_row(base + pos, text_end, static_cast<int>(rows.n_cols), rows.cu, rows.cv,
                                      rows.cw, edge)) {
        rows.g.edges.push_back(edge);
        ++line_no;
        pos = static_cast<std::size_t>(next - base);
        continue;
      }
    }
    const void* nlp = std::memchr(base + pos, '\n', text.size() - pos);
    const std::size_t nl = nlp ? static_cast<std::size_t>(static_cast<const char*>(nlp) - base) : text.size();
    const char* b = base + pos;
    const char* e = base + nl;
    pos = nl + 1;
    ++line_no;
    if (b == e || (e - b == 1 && *b == '\r')) continue;
    rows.line(line_no, std::string_view(b, static_cast<std::size_t>(e - b)));
  }
}

}  // namespace

// The rows up to the first bad one; then, in this order: the first duplicate edge among
// them, the bad row, an empty file.
topology::WeightedGraph read_edge_list_csv(const std::string& path) {
  const detail::FileText file = detail::read_file_text(path);
  const std::string_view text = file.view();
  topology::WeightedGraph g;
  // An upper bound on the edges: at most one row per 6 bytes ("0,1,0\n"), capped at 4M
  // so that a huge hostile file does not reserve gigabytes before its first line is read
  // (past that the vector grows as usual). Only reserved (address space): pages are
  // touched as rows come. (Counting the lines for a tighter bound, a memchr a line, was
  // 0.5 ms of the 7 ms this reader takes on a 90,000-edge packing.)
  constexpr std::size_t kMaxReserve = std::size_t{1} << 22;
  detail::reserve_huge(g.edges, std::min(text.size() / 6 + 2, kMaxReserve));
  GeneralRows rows{path, g, {}};
  std::optional<InputError> bad_row;
  // A file with a NUL byte anywhere goes through the general code, which names the line.
  const bool fast = text.empty() || std::memchr(text.data(), '\0', text.size()) == nullptr;
  try {
    read_lines(text, fast, rows);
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
  if (!rows.have_header) throw InputError::at(path, "empty file (expected a header u,v,weight)");
  return g;
}

}  // namespace forcescape::io
