// Discrete Fourier transforms for the correlation code, through FFTW3 (double precision;
// the FFTW header stays in fft.cpp): a power-of-two transform object for the lag
// correlation's padded products, and dft() for any length (phase-randomised surrogates need
// the DFT of exactly n samples). Plans are FFTW_ESTIMATE, made once per length and shared
// by all threads, so a length always runs the same algorithm: the same bytes every run and
// at any thread count.
#pragma once
#include <complex>
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

namespace forcescape::correlate {

using Complex = std::complex<double>;

// Smallest power of two >= n (n >= 1).
std::size_t next_power_of_two(std::size_t n);

// A power-of-two transform of one size; its plans come from the shared cache (cheap to
// construct after the first time for a size). Safe to use from several threads at once.
// forward: A_k = sum_t a_t exp(-2 pi i k t / N); inverse includes the 1/N factor.
class Fft {
 public:
  explicit Fft(std::size_t n);  // n must be a power of two (throws std::invalid_argument)
  std::size_t size() const { return n_; }
  void forward(std::span<Complex> a) const;
  void inverse(std::span<Complex> a) const;

  struct Plan;  // an FFTW plan (fft.cpp)

 private:
  std::size_t n_;
  std::shared_ptr<const Plan> forward_, inverse_;
};

// DFT of any length. inverse = true computes (1/n) sum_k A_k exp(+2 pi i k t / n).
std::vector<Complex> dft(std::span<const Complex> a, bool inverse = false);

}  // namespace forcescape::correlate
