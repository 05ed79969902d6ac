// The FFT (FFTW3) and the any-length DFT against the O(n^2) definition, round trips,
// and the same bytes from many threads.
#include "forcescape/correlate/fft.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <thread>
#include <vector>

#include "test_util.hpp"

using forcescape::correlate::Complex;

namespace {

std::vector<Complex> naive_dft(const std::vector<Complex>& a) {
  const std::size_t n = a.size();
  std::vector<Complex> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    std::complex<long double> s = 0;
    for (std::size_t t = 0; t < n; ++t) {
      const long double ang = -2.0L * std::numbers::pi_v<long double> *
                              static_cast<long double>((k * t) % n) / static_cast<long double>(n);
      s += std::complex<long double>(a[t].real(), a[t].imag()) *
           std::complex<long double>(std::cos(ang), std::sin(ang));
    }
    out[k] = Complex(static_cast<double>(s.real()), static_cast<double>(s.imag()));
  }
  return out;
}

std::vector<Complex> random_signal(std::size_t n, std::uint64_t seed) {
  fc_test::Normal z(seed);
  std::vector<Complex> a(n);
  for (auto& v : a) v = Complex(z(), z());
  return a;
}

}  // namespace

TEST(Fft, MatchesDefinitionForPowersOfTwoAndOtherLengths) {
  for (std::size_t n : {1u, 2u, 4u, 8u, 64u, 256u, 3u, 5u, 12u, 97u, 100u, 243u, 1000u}) {
    const auto a = random_signal(n, 17 + n);
    const auto ref = naive_dft(a);
    const auto got = forcescape::correlate::dft(a);
    double err = 0, norm = 0;
    for (std::size_t k = 0; k < n; ++k) {
      err = std::max(err, std::abs(got[k] - ref[k]));
      norm = std::max(norm, std::abs(ref[k]));
    }
    EXPECT_LT(err, 1e-13 * std::max(1.0, norm)) << "n = " << n;
  }
}

TEST(Fft, InverseRoundTrip) {
  for (std::size_t n : {1024u, 1000u, 4096u + 3u}) {
    const auto a = random_signal(n, n);
    const auto back = forcescape::correlate::dft(forcescape::correlate::dft(a), true);
    double err = 0;
    for (std::size_t i = 0; i < n; ++i) err = std::max(err, std::abs(back[i] - a[i]));
    EXPECT_LT(err, 1e-13) << "n = " << n;
  }
}

TEST(Fft, RejectsNonPowerOfTwoPlan) {
  EXPECT_THROW(forcescape::correlate::Fft(12), std::invalid_argument);
  EXPECT_THROW(forcescape::correlate::Fft(0), std::invalid_argument);
}

// The same bytes from any thread and however the plan cache (16 plans) has turned over:
// 24 lengths (powers of two through Fft, others through dft), computed once on this thread,
// then by 4 threads at once, each walking the lengths in its own order, three times over.
TEST(Fft, SameBytesFromManyThreadsAndPastThePlanCache) {
  std::vector<std::size_t> lengths;
  for (std::size_t n = 16; n <= (std::size_t{1} << 15); n <<= 1) lengths.push_back(n);  // 12
  for (std::size_t n : {1000u, 1009u, 3000u, 4093u, 4095u, 7919u, 9000u, 12345u, 30000u, 30011u, 2310u, 6561u})
    lengths.push_back(n);
  auto transform = [](std::size_t n) {
    auto a = random_signal(n, 1000 + n);
    if ((n & (n - 1)) == 0) {
      forcescape::correlate::Fft f(n);
      f.forward(a);
      f.inverse(a);  // the round trip: both plans of the length
      f.forward(a);
      return a;
    }
    return forcescape::correlate::dft(forcescape::correlate::dft(a), true);
  };
  std::vector<std::vector<Complex>> want;
  for (std::size_t n : lengths) want.push_back(transform(n));
  std::vector<int> bad(4, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int round = 0; round < 3; ++round)
        for (std::size_t k = 0; k < lengths.size(); ++k) {
          const std::size_t i = (k * (2 * t + 1) + static_cast<std::size_t>(round * 7)) % lengths.size();
          const auto got = transform(lengths[i]);
          bad[static_cast<std::size_t>(t)] +=
              std::memcmp(got.data(), want[i].data(), got.size() * sizeof(Complex)) != 0;
        }
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(bad[static_cast<std::size_t>(t)], 0) << "thread " << t;
}
