// Distance series (frame t vs t + stride) and symmetric pairwise matrices over a window.
// Each frame is prepared once (points of the dim merged into multiplicities, kd-tree);
// matrices compute every unordered pair once (common::parallel_for; each pair writes its
// own cells, so the output does not depend on the thread count).
#include "forcescape/topology/distance_series.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include "forcescape/common/parallel.hpp"
#include "wasserstein_detail.hpp"

namespace forcescape::topology {

namespace {
DistanceResult normalised(DistanceResult r, double na, double nb) {
  if (na <= 0 && nb <= 0) return r;
  const double n = 0.5 * (na + nb);
  r.value /= n;
  r.lower /= n;
  r.upper /= n;
  return r;
}
}  // namespace

struct DistanceSeries::Impl {
  SeriesOptions opt;
  std::deque<std::pair<detail::PreparedFrame, double>> recent;
};

DistanceSeries::DistanceSeries(const SeriesOptions& opt) : impl_(std::make_unique<Impl>()) {
  if (opt.stride < 1) throw std::invalid_argument("distance series: stride must be >= 1");
  detail::check_options(opt.distance);
  impl_->opt = opt;
}
DistanceSeries::~DistanceSeries() = default;
DistanceSeries::DistanceSeries(DistanceSeries&&) noexcept = default;
DistanceSeries& DistanceSeries::operator=(DistanceSeries&&) noexcept = default;

std::optional<DistanceResult> DistanceSeries::push(const Diagram& frame, double particles) {
  auto& s = *impl_;
  auto f = detail::prepare_frame(frame.points, s.opt.dim, s.opt.distance.essentials_separately);
  std::optional<DistanceResult> out;
  if (s.recent.size() == static_cast<std::size_t>(s.opt.stride)) {
    const auto& [prev, np] = s.recent.front();
    out = normalised(detail::distance(prev, f, s.opt.distance), particles > 0 ? np : 0,
                     particles);
    s.recent.pop_front();
  }
  s.recent.emplace_back(std::move(f), particles);
  return out;
}

std::vector<DistanceResult> distance_series(std::span<const Diagram> frames,
                                            const SeriesOptions& opt,
                                            std::span<const double> particles) {
  if (!particles.empty() && particles.size() != frames.size())
    throw std::invalid_argument("distance series: one particle count per frame expected");
  DistanceSeries series(opt);
  std::vector<DistanceResult> out;
  for (std::size_t t = 0; t < frames.size(); ++t)
    if (auto r = series.push(frames[t], particles.empty() ? 0.0 : particles[t])) out.push_back(*r);
  return out;
}

namespace detail {

// Row i (pairs (i, i+1), (i, i+2), ...) is solved in order, each pair warm-started from
// the one before: A's potentials, and the previous matching's pairs carried to the next
// frame through each point's kWarmNext nearest points there (next[j]). Measured on the
// first 40 frames of the A_mu0p1 heat map (CPU s, exact): cold 8.8 with 2 carried, 6.3
// with 3, 4.2 with 8, 4.1 with 10 (and 2 nearest neighbours in place of 10 when warm,
// wasserstein_transport.cpp); a4f1e1a 20.9.
constexpr std::size_t kWarmNext = 8;

// Approximate matrices: the pairs bracketed without a solve (wasserstein_bracket.cpp) up
// to this q (the scale of the previous pair keeps (d / scale)^q finite), and the share of
// the relative error the solved pairs are solved at (room left for the plans composed
// from theirs).
constexpr double kBracketMaxQ = 8;
constexpr double kBracketSolveShare = 1;
// After a bracket that missed by more than kBracketRetryGap times the slack, the next
// kBracketWait pairs of the row are solved without trying one (the gap moves slowly
// along a row; a failed try costs two c-transforms).
constexpr double kBracketRetryGap = 3;
constexpr std::size_t kBracketWait = 4;
thread_local BracketStats g_bracket;

MatrixPlan plan_matrix(std::span<const Diagram> frames, int dim, const WassersteinOptions& opt,
                       unsigned threads) {
  MatrixPlan p;
  const std::size_t n = frames.size();
  p.prep.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    p.prep[i] = prepare_frame(frames[i].points, dim, opt.essentials_separately);
  p.warm = !opt.essentials_separately && !std::isinf(opt.q);
  p.next.resize(n);
  p.bracket = matrix_brackets_pairs(opt) && n > 2;
  if (p.bracket) {
    // The consecutive pairs (each row's first pair, solved cold as before), with plans.
    p.step.resize(n - 1);
    p.step_plan.resize(n - 1);
    p.step_warm.resize(n - 1);
    WassersteinOptions so = opt;
    so.rel_error = opt.rel_error * kBracketSolveShare;
    common::parallel_for(n - 1, threads, [&](std::size_t j) {
      p.step[j] = finish(wasserstein_cost(p.prep[j].all, p.prep[j + 1].all, so.q, so.rel_error,
                                          &p.step_plan[j], &p.step_warm[j]),
                         {}, so.q, false);
    });
  }
  if (p.warm)
    common::parallel_for(n > 0 ? n - 1 : 0, threads, [&](std::size_t j) {
      const auto& from = p.prep[j].all;
      const auto& to = p.prep[j + 1].all;
      if (to.tree.empty()) return;
      std::vector<std::int32_t> nb;
      p.next[j].assign(kWarmNext * from.x.size(), -1);
      for (std::size_t b = 0; b < from.x.size(); ++b) {
        nb.clear();
        to.tree.knn(from.x[b], from.y[b], kWarmNext, to.x, to.y, nb);
        for (std::size_t k = 0; k < nb.size() && k < kWarmNext; ++k) p.next[j][kWarmNext * b + k] = nb[k];
      }
    });
  return p;
}

void solve_row(const MatrixPlan& p, std::size_t i, const WassersteinOptions& opt,
               const std::function<void(std::size_t, const DistanceResult&)>& pair_done) {
  const std::size_t n = p.prep.size();
  WarmStart ws;
  std::vector<PlanEntry> plan, composed;  // bracket: the row's last plan (A = frame i)
  const double target = std::pow(1 + opt.rel_error, opt.q);
  double last_gap = 0;     // ub / lb - 1 of the row's last bracket tried
  std::size_t waited = 0;  // pairs solved since
  for (std::size_t j = i + 1; j < n; ++j) {
    if (p.bracket && j == i + 1) {  // solved by plan_matrix
      ws = p.step_warm[i];
      plan = p.step_plan[i];
      ++g_bracket.solved;
      pair_done(j, p.step[i]);
      continue;
    }
    if (p.bracket && ws.scale > 0 && (last_gap <= kBracketRetryGap * (target - 1) || waited >= kBracketWait)) {
      // (A, C) = (i, j) from the plan of (i, j - 1) through the step (j - 1, j), and the
      // dual from A's potentials: no solve when they are within the error.
      const Power pw(opt.q, ws.scale);
      const auto& A = p.prep[i].all;
      const double ub = compose_plans(A, p.prep[j - 1].all, p.prep[j].all, plan,
                                      p.step_plan[j - 1], pw, composed);
      std::vector<double> u = ws.u;
      const double lb = std::isfinite(ub) ? dual_bound(A, p.prep[j].all, u, pw) : 0.0;
      last_gap = ub <= lb ? 0.0 : lb > 0 ? ub / lb - 1 : kInf;
      waited = 0;
      if (std::isfinite(ub) && std::isfinite(lb) && ub <= target * lb) {
        ++g_bracket.bracketed;
        reset_stats(A.x.size(), p.prep[j].all.x.size());  // no rounds, no searches

        plan.swap(composed);
        ws.u = std::move(u);
        ws.edges.clear();
        for (const auto& e : plan)
          if (e.a >= 0 && e.b >= 0) ws.edges.emplace_back(e.a, e.b);
        pair_done(j, finish(CostBounds{ub, std::min(lb, ub), ub, ws.scale}, {}, opt.q, false));
        continue;
      }
    }
    if (p.warm && j > i + 1) {
      const auto& map = p.next[j - 1];
      std::vector<std::pair<std::int32_t, std::int32_t>> carried;
      for (auto [a, b] : ws.edges)
        for (std::size_t k = 0; k < kWarmNext; ++k) {
          const std::size_t at = kWarmNext * static_cast<std::size_t>(b) + k;
          if (at < map.size() && map[at] >= 0) carried.emplace_back(a, map[at]);
        }
      ws.edges = std::move(carried);
    }
    if (p.bracket) {
      ++g_bracket.solved;
      ++waited;
      pair_done(j, finish(wasserstein_cost(p.prep[i].all, p.prep[j].all, opt.q,
                                           opt.rel_error * kBracketSolveShare, &plan, &ws),
                          {}, opt.q, false));
      continue;
    }
    pair_done(j, distance(p.prep[i], p.prep[j], opt, p.warm ? &ws : nullptr));
  }
}

BracketStats bracket_stats() { return g_bracket; }

}  // namespace detail

bool matrix_brackets_pairs(const WassersteinOptions& opt) {
  return opt.rel_error > 0 && opt.q <= detail::kBracketMaxQ && !opt.essentials_separately;
}

DistanceMatrix distance_matrix(std::span<const Diagram> frames, int dim,
                               const WassersteinOptions& opt, std::span<const double> particles,
                               unsigned threads, const std::function<void(std::size_t)>& pairs_done) {
  std::mutex progress_mu;
  detail::check_options(opt);
  if (!particles.empty() && particles.size() != frames.size())
    throw std::invalid_argument("distance matrix: one particle count per frame expected");
  const std::size_t n = frames.size();
  const auto plan = detail::plan_matrix(frames, dim, opt, threads);
  DistanceMatrix m;
  m.n = n;
  m.values.assign(n * n, DistanceResult{});
  // Rows are the parallel tasks, so the values do not depend on the thread count.
  common::parallel_for(n > 0 ? n - 1 : 0, threads, [&](std::size_t i) {
    detail::solve_row(plan, i, opt, [&](std::size_t j, DistanceResult r) {
      if (!particles.empty()) r = normalised(r, particles[i], particles[j]);
      m.values[i * n + j] = m.values[j * n + i] = r;
    });
    if (pairs_done) {
      std::lock_guard<std::mutex> lk(progress_mu);
      pairs_done(n - 1 - i);
    }
  });
  return m;
}

}  // namespace forcescape::topology
