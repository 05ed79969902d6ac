#include "forcescape/topology/diagram.hpp"

#include "desc_key.hpp"
#include "forcescape/common/radix_sort.hpp"
#include "huge_pages.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <vector>

namespace forcescape::topology {

using detail::desc_key;

namespace {
inline bool less_inline(const PersistencePoint& a, const PersistencePoint& b) {
  if (a.dim != b.dim) return a.dim < b.dim;
  if (a.birth != b.birth) return a.birth > b.birth;
  if (a.death != b.death) return a.death > b.death;
  if (a.essential != b.essential) return a.essential < b.essential;
  if (a.birth_cell != b.birth_cell) return a.birth_cell < b.birth_cell;
  return a.death_cell < b.death_cell;
}
}  // namespace

bool canonical_less(const PersistencePoint& a, const PersistencePoint& b) { return less_inline(a, b); }


// Canonical order without a comparison sort of the 40-byte points: an LSD radix sort of
// (dim, birth, death) keys that skips every byte on which all points agree (8/16-bit
// frames vary in two or three bytes of each value), one gather, then the short runs of
// equal (dim, birth, death) sorted by their cells. 4x faster than std::sort on the
// half-million-point diagrams of noisy megapixel frames, where the comparison sort was a
// third of the engine's time.
void Diagram::canonicalize() {
  const std::size_t n = points.size();
  auto cmp = [](const PersistencePoint& a, const PersistencePoint& b) { return less_inline(a, b); };
  if (n < 512 || n >= 0xFFFFFFFFu) {
    std::sort(points.begin(), points.end(), cmp);
    return;
  }
  struct Key {
    std::uint64_t birth, death;
    std::uint32_t dim, index;
  };
  std::vector<Key> a, tmp;
  detail::reserve_huge(a, n);
  detail::reserve_huge(tmp, n);
  a.resize(n);
  tmp.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const PersistencePoint& p = points[i];
    a[i] = {desc_key(p.birth), desc_key(p.death),
            static_cast<std::uint32_t>(p.dim) ^ 0x80000000u, static_cast<std::uint32_t>(i)};
  }
  // Byte j of the 20-byte key, least significant first: death, birth, dim.
  auto byte_of = [](const Key& k, int j) -> unsigned {
    if (j < 8) return static_cast<unsigned>(k.death >> (8 * j)) & 0xFFu;
    if (j < 16) return static_cast<unsigned>(k.birth >> (8 * (j - 8))) & 0xFFu;
    return (k.dim >> (8 * (j - 16))) & 0xFFu;
  };
  std::vector<std::uint32_t> hist;
  common::lsd_radix_sort<8, 20>(
      n, hist, [&](std::size_t i, int j) { return static_cast<std::size_t>(byte_of(a[i], j)); },
      [&](std::size_t i, std::size_t j) { tmp[j] = a[i]; }, [&] { a.swap(tmp); });
  std::vector<PersistencePoint> out;
  detail::reserve_huge(out, n);
  for (std::size_t i = 0; i < n; ++i) out.push_back(points[a[i].index]);
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && a[j].birth == a[i].birth && a[j].death == a[i].death && a[j].dim == a[i].dim) ++j;
    if (j - i > 1)
      std::sort(out.begin() + static_cast<std::ptrdiff_t>(i), out.begin() + static_cast<std::ptrdiff_t>(j), cmp);
    i = j;
  }
  points.swap(out);
}

std::size_t Diagram::count(int dim) const {
  return static_cast<std::size_t>(std::count_if(
      points.begin(), points.end(), [dim](const PersistencePoint& p) { return p.dim == dim; }));
}

std::vector<PersistencePoint> Diagram::of_dim(int dim) const {
  std::vector<PersistencePoint> out;
  for (const auto& p : points)
    if (p.dim == dim) out.push_back(p);
  std::sort(out.begin(), out.end(), canonical_less);
  return out;
}

}  // namespace forcescape::topology
