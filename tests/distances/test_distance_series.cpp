// Distance series and matrices: they must equal pairwise calls, be symmetric with a zero
// diagonal, be identical at any thread count, and normalise by particle count.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "distance_test_util.hpp"
#include "forcescape/topology/distance_series.hpp"

namespace ft = forcescape::topology;

namespace {
std::vector<ft::Diagram> run(std::size_t frames, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<ft::Diagram> v{fstest::random_diagram(rng, n)};
  while (v.size() < frames) v.push_back(fstest::next_frame(rng, v.back(), 0.01, 0.05));
  return v;
}
}  // namespace

TEST(DistanceSeries, EqualsPairwiseCalls) {
  const auto frames = run(12, 300, 1);
  for (int stride : {1, 3}) {
    ft::SeriesOptions o;
    o.stride = stride;
    const auto s = ft::distance_series(frames, o);
    ASSERT_EQ(s.size(), frames.size() - stride);
    for (std::size_t t = 0; t < s.size(); ++t) {
      EXPECT_EQ(s[t].value, ft::wasserstein(frames[t], frames[t + stride], 0).value);
      EXPECT_GT(s[t].value, 0.0);
    }
  }
}

TEST(DistanceSeries, StreamingAndNormalisation) {
  const auto frames = run(5, 100, 2);
  ft::DistanceSeries series;
  EXPECT_FALSE(series.push(frames[0], 100).has_value());
  const auto r = series.push(frames[1], 300);
  ASSERT_TRUE(r.has_value());
  EXPECT_DOUBLE_EQ(r->value, ft::wasserstein(frames[0], frames[1], 0).value / 200.0);
  EXPECT_THROW(ft::DistanceSeries(ft::SeriesOptions{0, 0, {}}), std::invalid_argument);
}

TEST(DistanceMatrix, SymmetricOncePerPairThreadIndependent) {
  const auto frames = run(9, 200, 3);
  ft::WassersteinOptions o;
  const auto m1 = ft::distance_matrix(frames, 0, o, {}, 1);
  const auto m3 = ft::distance_matrix(frames, 0, o, {}, 3);
  ASSERT_EQ(m1.n, frames.size());
  for (std::size_t i = 0; i < m1.n; ++i) {
    EXPECT_EQ(m1.at(i, i).value, 0.0);
    for (std::size_t j = 0; j < m1.n; ++j) {
      EXPECT_EQ(m1.at(i, j).value, m1.at(j, i).value);
      EXPECT_EQ(m1.at(i, j).value, m3.at(i, j).value);
      if (i < j) {
        // Rows are warm-started from the previous pair: the same optimum, certified,
        // summed over another optimal flow (the last bits may differ from a cold solve).
        const double cold = ft::wasserstein(frames[i], frames[j], 0, o).value;
        EXPECT_NEAR(m1.at(i, j).value, cold, 1e-12 * cold) << i << "," << j;
        EXPECT_EQ(m1.at(i, j).lower, m1.at(i, j).value);
        EXPECT_EQ(m1.at(i, j).upper, m1.at(i, j).value);
      }
    }
  }
  std::vector<double> np(frames.size(), 50.0);
  const auto mn = ft::distance_matrix(frames, 0, o, np, 2);
  EXPECT_DOUBLE_EQ(mn.at(2, 5).value, m1.at(2, 5).value / 50.0);
}

// Warm starts must not make the matrix depend on the order of the points nor on the
// thread count, and the approximate matrix must bracket the exact one within its error.
TEST(DistanceMatrix, WarmStartsShuffleInvariantAndApproximateBrackets) {
  auto frames = run(10, 250, 4);
  // a global shift of the force scale half-way (the case the warm start is for)
  for (std::size_t t = 5; t < frames.size(); ++t)
    for (auto& p : frames[t].points) p.birth *= 1.3, p.death *= 1.3;
  ft::WassersteinOptions o;
  const auto m1 = ft::distance_matrix(frames, 0, o, {}, 1);
  std::mt19937_64 rng(9);
  auto shuffled = frames;
  for (auto& f : shuffled) std::shuffle(f.points.begin(), f.points.end(), rng);
  const auto ms = ft::distance_matrix(shuffled, 0, o, {}, 2);
  ft::WassersteinOptions ap;
  ap.rel_error = 0.01;
  const auto ma = ft::distance_matrix(frames, 0, ap, {}, 2);
  for (std::size_t i = 0; i < m1.n; ++i)
    for (std::size_t j = 0; j < m1.n; ++j) {
      EXPECT_EQ(m1.at(i, j).value, ms.at(i, j).value) << i << "," << j;
      const double e = m1.at(i, j).value;
      EXPECT_LE(ma.at(i, j).lower, e * (1 + 1e-12));
      EXPECT_GE(ma.at(i, j).upper, e * (1 - 1e-12));
      EXPECT_LE(ma.at(i, j).upper, ma.at(i, j).lower * 1.01 * (1 + 1e-12));
      if (i < j) {
        const double cold = ft::wasserstein(frames[i], frames[j], 0, o).value;
        EXPECT_NEAR(e, cold, 1e-12 * cold);
      }
    }
}
