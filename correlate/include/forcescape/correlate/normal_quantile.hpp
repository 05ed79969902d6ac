// The standard normal distribution: CDF and quantile to full double precision, for
// confidence bands and intervals (R's pnorm/qnorm).
#pragma once

namespace forcescape::correlate {

double normal_cdf(double z);
// Inverse of normal_cdf for p in (0, 1); throws std::invalid_argument otherwise.
double normal_quantile(double p);

}  // namespace forcescape::correlate
