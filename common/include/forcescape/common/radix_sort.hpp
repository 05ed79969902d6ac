// The tree's one LSD radix sort (issue 15): the cubical engines' value orders, the flag
// engine's weight and edge sorts and Diagram::canonicalize all run through it. The
// caller keeps its elements where they are (arrays of structs, or parallel arrays of
// keys and payloads) and says how to read a digit and how to move an element.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace forcescape::common {

// Stable LSD radix sort of the n elements at positions 0..n-1 of the caller's current
// array, by kPasses digits of kBits bits, least significant first:
//   digit(i, d)  digit d (< 2^kBits) of the element now at position i;
//   move(i, j)   put the element now at position i at position j of the other array;
//   flip()       the other array becomes the current one (after each pass that moved).
// The histograms of all passes are counted in one read, before anything moves, and a
// digit that is the same for every element is skipped (no move, no flip). hist: scratch
// of kPasses << kBits counters (pass one vector to reuse its storage). n < 2^32.
template <int kBits, int kPasses, class Digit, class Move, class Flip>
void lsd_radix_sort(std::size_t n, std::vector<std::uint32_t>& hist, Digit&& digit, Move&& move, Flip&& flip) {
  constexpr std::size_t kBuckets = std::size_t{1} << kBits;
  if (n == 0) return;
  hist.assign(kPasses * kBuckets, 0);
  std::uint32_t* const h0 = hist.data();
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < kPasses; ++d) ++h0[static_cast<std::size_t>(d) * kBuckets + digit(i, d)];
  for (int d = 0; d < kPasses; ++d) {
    std::uint32_t* h = h0 + static_cast<std::size_t>(d) * kBuckets;
    if (h[digit(0, d)] == n) continue;  // every element has this digit: nothing to do
    std::uint32_t sum = 0;
    for (std::size_t b = 0; b < kBuckets; ++b) {
      const std::uint32_t c = h[b];
      h[b] = sum;
      sum += c;
    }
    for (std::size_t i = 0; i < n; ++i) move(i, h[digit(i, d)]++);
    flip();
  }
}

// The common case: unsigned keys (32 or 64 bits) with a 32-bit payload each (an index),
// in two parallel arrays, sorted by 16-bit digits; both arrays hold the result.
template <class Key>
void sort_keys_with_index(std::vector<Key>& key, std::vector<std::uint32_t>& index) {
  static_assert(sizeof(Key) == 4 || sizeof(Key) == 8, "32- or 64-bit keys");
  const std::size_t n = key.size();
  std::vector<Key> key2(n);
  std::vector<std::uint32_t> index2(n), hist;
  lsd_radix_sort<16, sizeof(Key) / 2>(
      n, hist, [&](std::size_t i, int d) { return static_cast<std::size_t>((key[i] >> (16 * d)) & 0xFFFF); },
      [&](std::size_t i, std::size_t j) {
        key2[j] = key[i];
        index2[j] = index[i];
      },
      [&] {
        key.swap(key2);
        index.swap(index2);
      });
}

}  // namespace forcescape::common
