// Significance of a lag-correlation peak when both series are strongly autocorrelated
// (slider signals are): the white-noise band assumes independent samples and is far
// too narrow then. Surrogates of y keep its autocorrelation but destroy any relation
// to x, so the distribution of the surrogate peak is the right null:
//  - phase randomised (Theiler et al. 1992): same amplitude spectrum (hence the same
//    periodogram / circular autocorrelation), uniformly random phases;
//  - block shuffled: y cut into blocks of length L whose order is permuted, which
//    keeps the autocorrelation up to lag ~L.
// The random stream is std::mt19937_64 with its own integer-to-uniform mapping, so a
// seed gives the same surrogates on every platform and compiler.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "forcescape/correlate/lag_correlation.hpp"

namespace forcescape::correlate {

std::vector<double> phase_randomised_surrogate(std::span<const double> y, std::uint64_t seed);
std::vector<double> block_shuffled_surrogate(std::span<const double> y, std::size_t block,
                                             std::uint64_t seed);

enum class SurrogateKind { phase, block };

struct SurrogateOptions {
  SurrogateKind kind = SurrogateKind::phase;
  std::size_t count = 199;
  std::size_t block = 0;  // block length; 0: about sqrt(n)
  std::uint64_t seed = 1;
  double level = 0.95;    // for the reported band
};

struct SurrogateTest {
  double observed = 0;      // max over lags of |r| for the real pair
  double p_value = 1;       // (1 + #surrogates with max|r| >= observed) / (count + 1)
  double band = 0;          // the level-quantile of the surrogates' max|r|
  std::size_t count = 0;
};

// Surrogate i uses seed options.seed + i. Throws like lag_correlation; y must have no NaN.
SurrogateTest surrogate_test(std::span<const double> x, std::span<const double> y,
                             const LagCorrelationOptions& lags, const SurrogateOptions& options);

}  // namespace forcescape::correlate
