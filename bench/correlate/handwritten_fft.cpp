// The hand-written radix-2 FFT and Bluestein DFT (see handwritten_fft.hpp): correlate/src/fft.cpp
// before the switch to FFTW3, verbatim but for its namespace; bench_fft times it as the anchor.
#include "handwritten_fft.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "forcescape/common/cancel.hpp"

namespace forcescape::bench::handfft {

std::size_t next_power_of_two(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

namespace {

// exp(-2 pi i k / n), with the angle reduced to one octant on the integers and
// reflected, so every twiddle carries the accuracy of sin/cos on [0, pi/4].
Complex unit_root(std::size_t k, std::size_t n) {
  k %= n;
  const std::size_t oct = (8 * k) / n;
  const double frac = static_cast<double>(8 * k - oct * n) / static_cast<double>(n);
  const double q = std::numbers::pi / 4, a = frac * q, b = q - a;
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
  static constexpr int kSign[8][2] = {{1, 1}, {1, 1}, {-1, 1}, {-1, 1},
                                      {-1, -1}, {-1, -1}, {1, -1}, {1, -1}};
  // Even octants use (cos a, sin a) swapped as needed; odd ones the complement b.
  double c = 0, s = 0;
  switch (oct) {
    case 0: case 4: c = ca; s = sa; break;
    case 1: case 5: c = sb; s = cb; break;
    case 2: case 6: c = sa; s = ca; break;
    default: c = cb; s = sb; break;
  }
  c *= kSign[oct][0];
  s *= kSign[oct][1];
  return {c, -s};
}

}  // namespace

Fft::Fft(std::size_t n) : n_(n) {
  if (n == 0 || (n & (n - 1)) != 0) throw std::invalid_argument("Fft: size must be a power of two");
  twiddle_.resize(n / 2 > 0 ? n / 2 : 1);
  for (std::size_t k = 0; k < n / 2; ++k) {
    if ((k & 4095) == 4095) forcescape::common::poll_cancel();  // 4096 roots (sin, cos) between polls
    twiddle_[k] = unit_root(k, n);
  }
  bitrev_.resize(n);
  std::size_t bits = 0;
  while ((std::size_t{1} << bits) < n) ++bits;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t r = 0;
    for (std::size_t b = 0; b < bits; ++b) r |= ((i >> b) & 1u) << (bits - 1 - b);
    bitrev_[i] = r;
  }
}

void Fft::forward(std::span<Complex> a) const { transform(a, false); }

void Fft::inverse(std::span<Complex> a) const {
  transform(a, true);
  const double scale = 1.0 / static_cast<double>(n_);
  for (Complex& z : a) z *= scale;
}

void Fft::transform(std::span<Complex> a, bool inv) const {
  if (a.size() != n_) throw std::invalid_argument("Fft: wrong input length");
  for (std::size_t i = 0; i < n_; ++i)
    if (i < bitrev_[i]) std::swap(a[i], a[bitrev_[i]]);
  // Work on raw doubles: std::complex multiplication carries NaN/inf checks.
  double* d = reinterpret_cast<double*>(a.data());
  const double* w = reinterpret_cast<const double*>(twiddle_.data());
  const double sign = inv ? -1.0 : 1.0;
  for (std::size_t len = 2; len <= n_; len <<= 1) {
    if (n_ >= 4096) forcescape::common::poll_cancel();  // one butterfly stage (n / 2 of them) between polls
    const std::size_t half = len / 2, stride = n_ / len;
    for (std::size_t start = 0; start < n_; start += len) {
      for (std::size_t j = 0; j < half; ++j) {
        const double wr = w[2 * j * stride], wi = sign * w[2 * j * stride + 1];
        double* u = d + 2 * (start + j);
        double* v = d + 2 * (start + j + half);
        const double tr = v[0] * wr - v[1] * wi;
        const double ti = v[0] * wi + v[1] * wr;
        v[0] = u[0] - tr;
        v[1] = u[1] - ti;
        u[0] += tr;
        u[1] += ti;
      }
    }
  }
}

std::vector<Complex> dft(std::span<const Complex> a, bool inverse) {
  const std::size_t n = a.size();
  std::vector<Complex> out(a.begin(), a.end());
  if (n <= 1) return out;
  if ((n & (n - 1)) == 0) {
    Fft f(n);
    inverse ? f.inverse(out) : f.forward(out);
    return out;
  }
  // Bluestein: k t = (k^2 + t^2 - (k - t)^2) / 2 turns the DFT into a convolution with
  // the chirp exp(-i pi j^2 / n); j^2 is reduced mod 2n on integers for accuracy.
  const std::size_t m = next_power_of_two(2 * n - 1);
  std::vector<Complex> chirp(n);
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t j2 = (j * j) % (2 * n);  // j < n <= 2^31 keeps j*j in range
    const Complex r = unit_root(j2, 2 * n);     // exp(-i pi j2 / n)
    chirp[j] = inverse ? std::conj(r) : r;
  }
  Fft f(m);
  std::vector<Complex> p(m), q(m);
  for (std::size_t j = 0; j < n; ++j) p[j] = a[j] * chirp[j];
  q[0] = std::conj(chirp[0]);
  for (std::size_t j = 1; j < n; ++j) q[j] = q[m - j] = std::conj(chirp[j]);
  f.forward(p);
  f.forward(q);
  for (std::size_t k = 0; k < m; ++k) p[k] *= q[k];
  f.inverse(p);
  for (std::size_t k = 0; k < n; ++k) out[k] = p[k] * chirp[k];
  if (inverse) {
    const double s = 1.0 / static_cast<double>(n);
    for (Complex& z : out) z *= s;
  }
  return out;
}

}  // namespace forcescape::bench::handfft
