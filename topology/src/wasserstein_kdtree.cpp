// The static 2D kd-tree of the distance solvers (L-infinity metric): k nearest
// neighbours for the candidate graph; its node boxes also drive the certification's
// branch and bound (wasserstein_transport.cpp) and the bottleneck's range queries.
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <span>
#include <utility>
#include <vector>

#include "wasserstein_detail.hpp"

namespace forcescape::topology::detail {

KdTree::KdTree(std::span<const double> x, std::span<const double> y) {
  const auto n = static_cast<std::int32_t>(x.size());
  perm_.resize(x.size());
  std::iota(perm_.begin(), perm_.end(), 0);
  if (n > 0) {
    nodes_.reserve(2 * x.size() / 4 + 2);
    build(x, y, 0, n, 0);
  }
}

std::int32_t KdTree::build(std::span<const double> x, std::span<const double> y,
                           std::int32_t b, std::int32_t e, int depth) {
  Node nd{kInf, -kInf, kInf, -kInf, b, e, -1, -1};
  for (std::int32_t i = b; i < e; ++i) {
    const auto p = perm_[i];
    nd.x0 = std::min(nd.x0, x[p]);
    nd.x1 = std::max(nd.x1, x[p]);
    nd.y0 = std::min(nd.y0, y[p]);
    nd.y1 = std::max(nd.y1, y[p]);
  }
  const auto id = static_cast<std::int32_t>(nodes_.size());
  nodes_.push_back(nd);
  if (e - b > 8) {
    const bool by_x = (nd.x1 - nd.x0) >= (nd.y1 - nd.y0);
    (void)depth;
    const std::int32_t m = b + (e - b) / 2;
    std::nth_element(perm_.begin() + b, perm_.begin() + m, perm_.begin() + e,
                     [&](std::int32_t i, std::int32_t j) {
                       const double vi = by_x ? x[i] : y[i], vj = by_x ? x[j] : y[j];
                       return vi < vj || (vi == vj && i < j);
                     });
    const auto l = build(x, y, b, m, depth + 1);
    const auto r = build(x, y, m, e, depth + 1);
    nodes_[id].left = l;
    nodes_[id].right = r;
  }
  return id;
}

void KdTree::knn(double qx, double qy, std::size_t k, std::span<const double> x,
                 std::span<const double> y, std::vector<std::int32_t>& out) const {
  if (nodes_.empty() || k == 0) return;
  // max-heap of (dist, index): the current k best
  std::vector<std::pair<double, std::int32_t>> best;
  best.reserve(k + 1);
  auto worst = [&] { return best.size() < k ? kInf : best.front().first; };
  // explicit stack of (node, bound)
  std::vector<std::pair<std::int32_t, double>> stack{{0, box_dist(nodes_[0], qx, qy)}};
  while (!stack.empty()) {
    auto [ni, bd] = stack.back();
    stack.pop_back();
    if (bd > worst()) continue;
    const Node& nd = nodes_[ni];
    if (nd.left < 0) {
      for (std::int32_t i = nd.begin; i < nd.end; ++i) {
        const auto p = perm_[i];
        const double d = linf(qx, qy, x[p], y[p]);
        std::pair<double, std::int32_t> c{d, p};
        if (best.size() < k) {
          best.push_back(c);
          std::push_heap(best.begin(), best.end());
        } else if (c < best.front()) {
          std::pop_heap(best.begin(), best.end());
          best.back() = c;
          std::push_heap(best.begin(), best.end());
        }
      }
      continue;
    }
    const double dl = box_dist(nodes_[nd.left], qx, qy);
    const double dr = box_dist(nodes_[nd.right], qx, qy);
    if (dl <= dr) {
      stack.push_back({nd.right, dr});
      stack.push_back({nd.left, dl});
    } else {
      stack.push_back({nd.left, dl});
      stack.push_back({nd.right, dr});
    }
  }
  for (const auto& [d, p] : best) out.push_back(p);
}
}  // namespace forcescape::topology::detail
