// ROC AUC with DeLong's interval and a block bootstrap (see predictive_power.hpp).
#include "forcescape/correlate/predictive_power.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include "forcescape/common/cancel.hpp"
#include "forcescape/correlate/normal_quantile.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::correlate {

namespace {

// 1-based midranks of v (ties share the average of their ranks).
std::vector<double> midranks(std::span<const double> v) {
  std::vector<std::size_t> idx(v.size());
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
    const double mid = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) r[idx[k]] = mid;
    i = j + 1;
  }
  return r;
}

double variance(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  double m = 0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return s / static_cast<double>(v.size() - 1);
}

double quantile7(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double h = static_cast<double>(v.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

RocAuc roc_auc(std::span<const double> s, std::span<const std::uint8_t> y, double level) {
  if (s.size() != y.size()) throw io::InputError("scores and labels have different lengths");
  std::vector<double> pos, neg;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (std::isnan(s[i])) throw io::InputError("missing score at sample " + std::to_string(i));
    (y[i] ? pos : neg).push_back(s[i]);
  }
  RocAuc out;
  out.positives = pos.size();
  out.negatives = neg.size();
  if (pos.empty() || neg.empty())
    throw io::InputError("ROC AUC undefined: need samples both before and not before a slip");
  std::vector<double> all(pos);
  all.insert(all.end(), neg.begin(), neg.end());
  const std::vector<double> rz = midranks(all), rx = midranks(pos), ry = midranks(neg);
  const auto m = static_cast<double>(pos.size()), k = static_cast<double>(neg.size());
  double rank_sum = 0;
  std::vector<double> v10(pos.size()), v01(neg.size());
  for (std::size_t i = 0; i < pos.size(); ++i) {
    rank_sum += rz[i];
    v10[i] = (rz[i] - rx[i]) / k;
  }
  for (std::size_t j = 0; j < neg.size(); ++j) v01[j] = 1.0 - (rz[pos.size() + j] - ry[j]) / m;
  out.auc = (rank_sum - m * (m + 1) / 2) / (m * k);
  out.std_error = std::sqrt(variance(v10) / m + variance(v01) / k);
  const double z = normal_quantile((1 + level) / 2);
  out.ci_low = std::max(0.0, out.auc - z * out.std_error);
  out.ci_high = std::min(1.0, out.auc + z * out.std_error);
  return out;
}

SlipPrediction slip_predictive_power(std::span<const double> measure,
                                     std::span<const EventSpan> events,
                                     const PredictionOptions& o) {
  const std::size_t n = measure.size();
  if (o.horizon == 0) throw io::InputError("horizon must be at least 1 sample");
  std::vector<std::uint8_t> slipping(n, 0);
  std::vector<std::size_t> starts;
  for (const EventSpan& e : events) {
    if (e.start >= n) throw io::InputError("event start beyond the measure series");
    for (std::size_t t = e.start; t < std::min(e.end, n); ++t) slipping[t] = 1;
    starts.push_back(e.start);
  }
  std::sort(starts.begin(), starts.end());
  std::vector<double> score;
  std::vector<std::uint8_t> label;
  for (std::size_t t = 0; t + o.horizon < n; ++t) {
    if (slipping[t] || std::isnan(measure[t])) continue;
    // a start s with t < s <= t + h
    auto it = std::upper_bound(starts.begin(), starts.end(), t);
    label.push_back(it != starts.end() && *it <= t + o.horizon ? 1 : 0);
    score.push_back(measure[t]);
  }
  SlipPrediction out;
  out.samples = score.size();
  out.roc = roc_auc(score, label, o.level);
  out.boot_low = out.boot_high = std::nan("");
  if (o.bootstrap == 0) return out;
  const std::size_t block = std::max<std::size_t>(1, o.block > 0 ? o.block : 10 * o.horizon);
  const std::size_t len = score.size(), nblocks = (len + block - 1) / block;
  std::mt19937_64 g(o.seed);
  std::vector<double> aucs, bs;
  std::vector<std::uint8_t> bl;
  for (std::size_t r = 0; r < o.bootstrap; ++r) {
    common::poll_cancel();  // one bootstrap replicate between polls
    bs.clear();
    bl.clear();
    for (std::size_t b = 0; b < nblocks; ++b) {
      const std::size_t start = static_cast<std::size_t>(g() % len);  // circular blocks
      for (std::size_t j = 0; j < block && bs.size() < len; ++j) {
        bs.push_back(score[(start + j) % len]);
        bl.push_back(label[(start + j) % len]);
      }
    }
    const bool both = std::find(bl.begin(), bl.end(), 1) != bl.end() &&
                      std::find(bl.begin(), bl.end(), 0) != bl.end();
    if (both) aucs.push_back(roc_auc(bs, bl, o.level).auc);
  }
  if (!aucs.empty()) {
    out.boot_low = quantile7(aucs, (1 - o.level) / 2);
    out.boot_high = quantile7(aucs, (1 + o.level) / 2);
  }
  return out;
}

}  // namespace forcescape::correlate
