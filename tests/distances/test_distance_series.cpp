// Distance series and matrices: they must equal pairwise calls, be symmetric with a zero
// diagonal, be identical at any thread count, and normalise by particle count.
#include <gtest/gtest.h>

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
        EXPECT_EQ(m1.at(i, j).value, ft::wasserstein(frames[i], frames[j], 0, o).value);
      }
    }
  }
  std::vector<double> np(frames.size(), 50.0);
  const auto mn = ft::distance_matrix(frames, 0, o, np, 2);
  EXPECT_DOUBLE_EQ(mn.at(2, 5).value, m1.at(2, 5).value / 50.0);
}
