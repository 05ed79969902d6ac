// The hand-written radix-2 FFT and Bluestein DFT that correlate/ used before it called
// FFTW3 (correlate/src/fft.cpp at d1c2811), kept verbatim as bench_fft's anchor so the
// measurement that decided the switch can be re-run. Not used by any library.
#pragma once
#include <complex>
#include <cstddef>
#include <span>
#include <vector>

namespace forcescape::bench::handfft {

using Complex = std::complex<double>;

std::size_t next_power_of_two(std::size_t n);

// forward: A_k = sum_t a_t exp(-2 pi i k t / N); inverse includes the 1/N factor.
class Fft {
 public:
  explicit Fft(std::size_t n);  // n must be a power of two (throws std::invalid_argument)
  std::size_t size() const { return n_; }
  void forward(std::span<Complex> a) const;
  void inverse(std::span<Complex> a) const;

 private:
  void transform(std::span<Complex> a, bool inverse) const;
  std::size_t n_;
  std::vector<Complex> twiddle_;  // exp(-2 pi i k / N), k < N/2
  std::vector<std::size_t> bitrev_;
};

// DFT of any length (radix-2 when the length is a power of two, Bluestein otherwise).
std::vector<Complex> dft(std::span<const Complex> a, bool inverse = false);

}  // namespace forcescape::bench::handfft
