// A tiny portable random stream (SplitMix64, Steele et al. 2014): the same numbers on
// every platform, unlike the implementation-defined <random> distributions, so a seed
// names one synthetic input everywhere.
#pragma once
#include <cmath>
#include <cstdint>

namespace forcescape::synthetic {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform integer in [0, n), n > 0 (modulo bias < n / 2^64: irrelevant here).
  std::uint64_t below(std::uint64_t n) { return next() % n; }
  // Standard normal (Box-Muller; the second value of the pair is discarded).
  double normal() {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

}  // namespace forcescape::synthetic
