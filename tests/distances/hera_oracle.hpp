// Hera (libhera-dev) wrappers. Hera's bottleneck and wasserstein headers cannot share a
// translation unit, so each lives in its own .cpp. Points are (birth, death) in
// forcescape's superlevel convention; they are handed to Hera as (death, birth).
#pragma once
#include <utility>
#include <vector>

namespace fstest {
using HeraPoints = std::vector<std::pair<double, double>>;
double hera_bottleneck_exact(const HeraPoints& a, const HeraPoints& b);
double hera_bottleneck_approx(const HeraPoints& a, const HeraPoints& b, double delta);
// Hera's auction: a matching's cost with relative error <= delta (its guarantee).
double hera_wasserstein(const HeraPoints& a, const HeraPoints& b, double q, double delta);
}  // namespace fstest
