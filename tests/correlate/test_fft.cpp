// FFT and Bluestein DFT against the O(n^2) definition, and round trips.
#include "forcescape/correlate/fft.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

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
