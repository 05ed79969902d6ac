// Discrete Fourier transforms for the correlation code: an in-place radix-2 transform
// with exactly computed twiddles (no recurrence, so the error stays near eps log2 N),
// and Bluestein's chirp-z algorithm on top of it for any length (phase-randomised
// surrogates need the DFT of exactly n samples).
#pragma once
#include <complex>
#include <cstddef>
#include <span>
#include <vector>

namespace forcescape::correlate {

using Complex = std::complex<double>;

// Smallest power of two >= n (n >= 1).
std::size_t next_power_of_two(std::size_t n);

// A power-of-two transform of one size; the twiddle table is built once and reused.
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
// inverse = true computes (1/n) sum_k A_k exp(+2 pi i k t / n).
std::vector<Complex> dft(std::span<const Complex> a, bool inverse = false);

}  // namespace forcescape::correlate
