// common::parallel_for / parallel_invoke / ThreadGroup: every task runs once, a worker's
// exception reaches the caller (the lowest failing index, at any thread count), no task
// starts after a failure is seen, and the engine gives the same bytes at 1 and N threads.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "forcescape/common/parallel.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "forcescape/topology/distance_series.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "forcescape/synthetic/photoelastic.hpp"

namespace fc = forcescape::common;
namespace ft = forcescape::topology;
namespace fsyn = forcescape::synthetic;

namespace {

std::string thrown_by(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(nothing)";
}

TEST(Parallel, ThreadCountOfZeroIsAtLeastOne) {
  EXPECT_GE(fc::thread_count(0u), 1u);
  EXPECT_EQ(fc::thread_count(3u), 3u);
  EXPECT_GE(fc::thread_count(-1), 1u);
}

TEST(Parallel, EveryIndexRunsExactlyOnce) {
  for (unsigned threads : {1u, 2u, 4u, 0u}) {
    std::vector<std::atomic<int>> hits(1000);
    fc::parallel_for(hits.size(), threads, [&](std::size_t i) { hits[i].fetch_add(1); });
    for (std::size_t i = 0; i < hits.size(); ++i) ASSERT_EQ(hits[i].load(), 1) << i << " at " << threads;
  }
  fc::parallel_for(0, 4u, [](std::size_t) { FAIL() << "no task for n = 0"; });
}

TEST(Parallel, WorkerExceptionReachesTheCaller) {
  for (unsigned threads : {1u, 2u, 4u}) {
    const std::string got = thrown_by([&] {
      fc::parallel_for(100, threads, [](std::size_t i) {
        if (i == 37) throw std::runtime_error("task 37");
      });
    });
    EXPECT_EQ(got, "task 37") << threads << " threads";
  }
}

TEST(Parallel, BadAllocInAWorkerReachesTheCaller) {
  EXPECT_THROW(fc::parallel_for(8, 4u,
                                [](std::size_t i) {
                                  if (i == 5) throw std::bad_alloc();
                                }),
               std::bad_alloc);
}

// Every index from 5 on throws: a serial loop throws 5's, so must every thread count,
// every time, whichever thread gets there first.
TEST(Parallel, LowestFailingIndexWins) {
  for (int rep = 0; rep < 200; ++rep)
    for (unsigned threads : {2u, 3u, 8u}) {
      const std::string got = thrown_by([&] {
        fc::parallel_for(64, threads, [](std::size_t i) {
          if (i >= 5) throw std::runtime_error("task " + std::to_string(i));
        });
      });
      ASSERT_EQ(got, "task 5") << "rep " << rep << ", " << threads << " threads";
    }
}

// A slow failure at a low index still wins over a quick one at a higher index.
TEST(Parallel, SlowLowIndexWinsOverQuickHighIndex) {
  const std::string got = thrown_by([] {
    fc::parallel_for(4, 4u, [](std::size_t i) {
      if (i == 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        throw std::runtime_error("task 0");
      }
      if (i == 3) throw std::runtime_error("task 3");
    });
  });
  EXPECT_EQ(got, "task 0");
}

TEST(Parallel, NoTaskStartsAfterAFailureIsSeen) {
  std::atomic<std::size_t> ran{0};
  constexpr std::size_t n = 1'000'000;
  EXPECT_THROW(fc::parallel_for(n, 2u,
                                [&](std::size_t i) {
                                  ran.fetch_add(1);
                                  if (i == 0) throw std::runtime_error("first");
                                  std::this_thread::sleep_for(std::chrono::microseconds(1));
                                }),
               std::runtime_error);
  EXPECT_LT(ran.load(), n / 100);
}

TEST(Parallel, InvokeRunsEachCallableAndRethrowsTheFirstFailure) {
  int a = 0, b = 0;
  fc::parallel_invoke(2u, [&] { a = 1; }, [&] { b = 2; });
  EXPECT_EQ(a + b, 3);
  for (unsigned threads : {1u, 2u}) {
    const std::string got = thrown_by([&] {
      fc::parallel_invoke(
          threads,
          [] {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            throw std::runtime_error("first");
          },
          [] { throw std::runtime_error("second"); });
    });
    EXPECT_EQ(got, "first") << threads << " threads";
  }
}

TEST(ThreadGroup, JoinRethrowsTheLowestWorkersException) {
  fc::ThreadGroup g;
  EXPECT_EQ(g.start(4, [](unsigned w) {
              if (w == 1) {
                std::this_thread::sleep_for(std::chrono::milliseconds(30));
                throw std::runtime_error("worker 1");
              }
              if (w == 3) throw std::runtime_error("worker 3");
            }),
            4u);
  EXPECT_EQ(thrown_by([&] { g.join(); }), "worker 1");
  EXPECT_NO_THROW(g.join());  // nothing left
}

TEST(ThreadGroup, DestructorJoinsWithoutTerminating) {
  std::atomic<bool> done{false};
  {
    fc::ThreadGroup g;
    g.start(2, [&](unsigned w) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (w == 0) throw std::bad_alloc();
      done = true;
    });
    EXPECT_EQ(g.size(), 2u);
  }
  EXPECT_TRUE(done.load());
}

// ---- the engine: same bytes at 1 and N threads --------------------------------------

std::vector<std::uint8_t> frame(std::int64_t side, std::uint64_t seed) {
  fsyn::PackingOptions po;
  po.n_particles = side * side / 500;
  po.seed = seed;
  fsyn::PhotoelasticOptions ro;
  ro.width = ro.height = side;
  ro.seed = seed;
  return fsyn::render_photoelastic(fsyn::disk_packing_2d(po), ro).pixels;
}

std::vector<std::uint8_t> noise(std::size_t n, std::uint64_t seed) {
  std::vector<std::uint8_t> v(n);
  std::uint64_t x = seed;
  for (auto& b : v) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    b = static_cast<std::uint8_t>((x >> 59) * 8);  // 32 levels: many ties
  }
  return v;
}

// The points, field by field, as bytes: what the CSV and the store are written from.
std::string bytes_of(const ft::Diagram& d) {
  std::string s;
  for (const auto& p : d.points) {
    s.append(reinterpret_cast<const char*>(&p.birth), sizeof p.birth);
    s.append(reinterpret_cast<const char*>(&p.death), sizeof p.death);
    s.append(reinterpret_cast<const char*>(&p.birth_cell), sizeof p.birth_cell);
    s.append(reinterpret_cast<const char*>(&p.death_cell), sizeof p.death_cell);
    s.append(reinterpret_cast<const char*>(&p.dim), sizeof p.dim);
    s.push_back(p.essential ? 1 : 0);
  }
  return s;
}

ft::Diagram cubical(const std::vector<std::uint8_t>& v, std::int64_t nx, std::int64_t ny,
                    std::int64_t nz, ft::DimSet dims, unsigned threads, bool reference = false) {
  ft::CubicalOptions o;
  o.dims = dims;
  o.threads = threads;
  o.reference_algorithm = reference;
  return ft::cubical_persistence(ft::GridView<std::uint8_t>{v.data(), nx, ny, nz}, o);
}

TEST(EngineThreads, Frame2DSameBytesAtOneAndTwoThreads) {
  const auto v = frame(700, 7);
  for (bool reference : {false, true}) {
    const std::string one = bytes_of(cubical(v, 700, 700, 1, {0, 1}, 1, reference));
    EXPECT_GT(one.size(), 1000u);
    for (unsigned t : {2u, 0u, 5u})
      EXPECT_EQ(bytes_of(cubical(v, 700, 700, 1, {0, 1}, t, reference)), one)
          << t << " threads, reference " << reference;
  }
}

TEST(EngineThreads, Grid3DSameBytesAtOneAndTwoThreads) {
  const auto v = noise(48 * 48 * 48, 11);
  const std::string one = bytes_of(cubical(v, 48, 48, 48, {0, 1, 2}, 1));
  EXPECT_GT(one.size(), 1000u);
  for (unsigned t : {2u, 3u, 0u})
    EXPECT_EQ(bytes_of(cubical(v, 48, 48, 48, {0, 1, 2}, t)), one) << t << " threads";
}

TEST(EngineThreads, DistanceMatrixSameBytesAtOneAndTwoThreads) {
  std::vector<ft::Diagram> frames;
  for (std::uint64_t s = 1; s <= 6; ++s) frames.push_back(cubical(frame(160, s), 160, 160, 1, {0, 1}, 1));
  const auto one = ft::distance_matrix(frames, 1, {}, {}, 1);
  for (unsigned t : {2u, 4u}) {
    const auto many = ft::distance_matrix(frames, 1, {}, {}, t);
    ASSERT_EQ(many.values.size(), one.values.size());
    for (std::size_t k = 0; k < one.values.size(); ++k)
      ASSERT_EQ(std::memcmp(&many.values[k].value, &one.values[k].value, sizeof(double)), 0) << k;
  }
}

}  // namespace

namespace {
namespace fc = forcescape::common;

TEST(Cancel, NoScopeNeverThrows) {
  EXPECT_FALSE(fc::cancel_requested());
  EXPECT_NO_THROW(fc::poll_cancel());
}

TEST(Cancel, ScopeFlagThrowsAndScopesNest) {
  std::atomic<bool> stop{false};
  std::atomic<bool> other{true};
  {
    fc::CancelScope scope(&stop);
    EXPECT_NO_THROW(fc::poll_cancel());
    stop = true;
    EXPECT_THROW(fc::poll_cancel(), fc::Cancelled);
    {
      std::atomic<bool> inner{false};
      fc::CancelScope nested(&inner);
      EXPECT_NO_THROW(fc::poll_cancel());
    }
    EXPECT_THROW(fc::poll_cancel(), fc::Cancelled);
    fc::CancelScope none(nullptr);
    EXPECT_NO_THROW(fc::poll_cancel());
  }
  EXPECT_EQ(fc::current_cancel_flag(), nullptr);
  (void)other;
}

TEST(Cancel, WorkersSeeTheCallersFlagAndTheErrorReachesTheCaller) {
  std::atomic<bool> stop{false};
  std::atomic<int> ran{0};
  fc::CancelScope scope(&stop);
  EXPECT_THROW(fc::parallel_for(1000, 4u,
                                [&](std::size_t i) {
                                  if (i == 10) stop = true;
                                  ++ran;
                                  EXPECT_NE(fc::current_cancel_flag(), nullptr);
                                  fc::poll_cancel();
                                }),
               fc::Cancelled);
  EXPECT_LT(ran.load(), 1000);
}

}  // namespace
