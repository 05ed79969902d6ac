// bench_fft [--reps R] [--no-measure] [--max-n N]: the FFT of correlate/ against FFTW3
// (double) on the lengths the toolkit sees. Issue 15 asks to keep a hand-written piece only
// where a measurement shows it wins; this is that measurement.
//
// 1. Transforms: one forward + one inverse (1/n included) of a random complex signal, for
//    powers of two 2^10..2^20 and awkward lengths (30,000 frames at 120 fps, 300,000 DEM
//    frames, primes, 2*3*5*7*11*13[*17], small ones the naive DFT can check). Timed: the
//    hand-written radix-2 / Bluestein code (handwritten_fft.cpp, the anchor: a non-power of
//    two builds its Bluestein tables every call, as dft() always did), the library's dft()
//    (what correlate/ calls today), FFTW_ESTIMATE and FFTW_MEASURE with new-array execute
//    (planning timed apart). Error of each: max |A - ref| / max |ref| of the forward
//    transform, ref = a long-double naive DFT (n <= 4096) or FFTW's long-double transform
//    (larger n), and max |inv(fwd(a)) - a| / max |a|.
// 2. Lag correlation as correlate/ computes it (lag_correlation.cpp: centred pair packed
//    into one complex transform of size N >= n + K, one inverse), for the series the
//    toolkit sees: the library's call, the same recipe on the hand-written Fft, and on FFTW
//    at N = 2^ceil(log2(n + K)) and at the smallest 2^a 3^b 5^c 7^d >= n + K; error =
//    max |r - r_direct| (the direct sum, no FFT).
// CPU time (user + system) of this thread, min and max over R repetitions; the load
// average is printed. Built only when pkg-config finds fftw3 (bench/correlate/CMakeLists).
#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "../common/measure.hpp"
#include "forcescape/correlate/fft.hpp"
#include "forcescape/correlate/lag_correlation.hpp"
#include "handwritten_fft.hpp"

namespace fc = forcescape::correlate;
namespace fb = forcescape::bench;
namespace hf = forcescape::bench::handfft;
using Complex = std::complex<double>;

namespace {

struct Options {
  int reps = 5;
  bool measure = true;
  std::size_t max_n = std::size_t{1} << 20;
};

struct Range {
  double lo = 1e300, hi = 0;
  void add(double v) { lo = std::min(lo, v), hi = std::max(hi, v); }
};

// CPU seconds per call of f: R repetitions of `iters` calls each (iters chosen so that one
// repetition is >= ~20 ms of work), thread CPU time, min and max over the repetitions.
template <class F>
Range time_per_call(int reps, std::size_t iters, F&& f) {
  Range r;
  for (int k = 0; k < reps; ++k) {
    const double c0 = fb::thread_cpu_seconds();
    for (std::size_t i = 0; i < iters; ++i) f();
    r.add((fb::thread_cpu_seconds() - c0) / static_cast<double>(iters));
  }
  return r;
}

std::vector<Complex> random_signal(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> z;
  std::vector<Complex> a(n);
  for (auto& v : a) v = Complex(z(g), z(g));
  return a;
}

// The O(n^2) definition in long double, roots from a table (index k t mod n).
std::vector<Complex> naive_dft(const std::vector<Complex>& a) {
  const std::size_t n = a.size();
  std::vector<std::complex<long double>> w(n);
  for (std::size_t j = 0; j < n; ++j) {
    const long double ang = -2.0L * std::numbers::pi_v<long double> * static_cast<long double>(j) /
                            static_cast<long double>(n);
    w[j] = {std::cos(ang), std::sin(ang)};
  }
  std::vector<Complex> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    std::complex<long double> s = 0;
    for (std::size_t t = 0, kt = 0; t < n; ++t, kt = (kt + k) % n)
      s += std::complex<long double>(a[t].real(), a[t].imag()) * w[kt];
    out[k] = Complex(static_cast<double>(s.real()), static_cast<double>(s.imag()));
  }
  return out;
}

// FFTW's long-double transform (eps ~1e-19): the reference where the naive DFT is too slow.
std::vector<Complex> long_double_dft(const std::vector<Complex>& a) {
  const std::size_t n = a.size();
  auto* buf = static_cast<fftwl_complex*>(fftwl_malloc(sizeof(fftwl_complex) * n));
  fftwl_plan p = fftwl_plan_dft_1d(static_cast<int>(n), buf, buf, FFTW_FORWARD, FFTW_ESTIMATE);
  for (std::size_t i = 0; i < n; ++i) buf[i][0] = a[i].real(), buf[i][1] = a[i].imag();
  fftwl_execute(p);
  std::vector<Complex> out(n);
  for (std::size_t i = 0; i < n; ++i)
    out[i] = Complex(static_cast<double>(buf[i][0]), static_cast<double>(buf[i][1]));
  fftwl_destroy_plan(p);
  fftwl_free(buf);
  return out;
}

double rel_err(const std::vector<Complex>& got, const std::vector<Complex>& ref) {
  double e = 0, m = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    e = std::max(e, std::abs(got[i] - ref[i]));
    m = std::max(m, std::abs(ref[i]));
  }
  return m > 0 ? e / m : e;
}

// One forward + inverse pair through FFTW plans made with `flags` on aligned buffers, the
// arrays given at execute time (fftw_execute_dft), as a plan cache would use them.
struct FftwPair {
  std::size_t n;
  fftw_complex* buf;
  fftw_plan fwd = nullptr, bwd = nullptr;
  double plan_seconds = 0;
  FftwPair(std::size_t n_, unsigned flags) : n(n_) {
    buf = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * n));
    const double c0 = fb::thread_cpu_seconds();
    fwd = fftw_plan_dft_1d(static_cast<int>(n), buf, buf, FFTW_FORWARD, flags);
    bwd = fftw_plan_dft_1d(static_cast<int>(n), buf, buf, FFTW_BACKWARD, flags);
    plan_seconds = fb::thread_cpu_seconds() - c0;
  }
  ~FftwPair() {
    fftw_destroy_plan(fwd);
    fftw_destroy_plan(bwd);
    fftw_free(buf);
  }
  FftwPair(const FftwPair&) = delete;
  FftwPair& operator=(const FftwPair&) = delete;
  void forward(Complex* a) const {
    fftw_execute_dft(fwd, reinterpret_cast<fftw_complex*>(a), reinterpret_cast<fftw_complex*>(a));
  }
  void inverse(Complex* a) const {
    fftw_execute_dft(bwd, reinterpret_cast<fftw_complex*>(a), reinterpret_cast<fftw_complex*>(a));
    const double s = 1.0 / static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) a[i] *= s;
  }
};

// An fftw_malloc'd array of n complex values holding a copy of v.
struct Aligned {
  Complex* p;
  std::size_t n;
  explicit Aligned(const std::vector<Complex>& v) : n(v.size()) {
    p = reinterpret_cast<Complex*>(fftw_malloc(sizeof(Complex) * n));
    std::copy(v.begin(), v.end(), p);
  }
  ~Aligned() { fftw_free(p); }
  Aligned(const Aligned&) = delete;
  Aligned& operator=(const Aligned&) = delete;
  std::vector<Complex> vec() const { return {p, p + n}; }
};

struct Row {
  const char* name;
  Range t;
  double plan = 0, fwd_err = 0, rt_err = 0;
};

void print_rows(std::size_t n, const char* kind, const char* ref_name,
                const std::vector<Row>& rows) {
  std::printf("n = %zu (%s), error reference: %s\n", n, kind, ref_name);
  const double anchor = rows.front().t.lo;
  for (const Row& r : rows)
    std::printf(
        "  %-16s %11.1f-%-11.1f us  plan %9.1f us  hand/this %6.2f  fwd err %8.2e  round trip "
        "%8.2e\n",
        r.name, 1e6 * r.t.lo, 1e6 * r.t.hi, 1e6 * r.plan, anchor / r.t.lo, r.fwd_err, r.rt_err);
}

const char* length_kind(std::size_t n) {
  if ((n & (n - 1)) == 0) return "power of two";
  switch (n) {
    case 30000:
      return "30,000 frames at 120 fps";
    case 300000:
      return "300,000 DEM frames";
    case 30011:
    case 300007:
    case 4093:
      return "prime";
    case 30030:
      return "2*3*5*7*11*13";
    case 510510:
      return "2*3*5*7*11*13*17";
    case 4095:
      return "3^2*5*7*13";
    default:
      return "other";
  }
}

// Section 1 for one length: every implementation's forward + inverse, plan, errors.
void bench_transform(std::size_t n, const Options& opt) {
  const auto a = random_signal(n, 1000 + n);
  const bool naive = n <= 4096;
  const auto ref = naive ? naive_dft(a) : long_double_dft(a);
  const std::size_t iters = std::max<std::size_t>(1, (std::size_t{1} << 21) / n);
  double amax = 0;
  for (const Complex& v : a) amax = std::max(amax, std::abs(v));
  const auto rt = [&](const std::vector<Complex>& back) {
    double e = 0;
    for (std::size_t i = 0; i < n; ++i) e = std::max(e, std::abs(back[i] - a[i]));
    return e / amax;
  };
  std::vector<Row> rows;
  const bool pow2 = (n & (n - 1)) == 0;
  {  // the anchor: the hand-written code as correlate/ called it
    Row r{pow2 ? "hand radix-2" : "hand Bluestein", {}};
    std::vector<Complex> w = a;
    if (pow2) {
      const double c0 = fb::thread_cpu_seconds();
      const hf::Fft f(n);
      r.plan = fb::thread_cpu_seconds() - c0;
      r.t = time_per_call(opt.reps, iters, [&] {
        f.forward(w);
        f.inverse(w);
      });
      w = a;
      f.forward(w);
      r.fwd_err = rel_err(w, ref);
      f.inverse(w);
      r.rt_err = rt(w);
    } else {
      r.t = time_per_call(opt.reps, iters, [&] { w = hf::dft(hf::dft(w), true); });
      const auto A = hf::dft(a);
      r.fwd_err = rel_err(A, ref);
      r.rt_err = rt(hf::dft(A, true));
    }
    rows.push_back(r);
  }
  {  // what correlate/ calls today (its dft, whatever it is built on)
    Row r{"library dft()", {}};
    std::vector<Complex> w = a;
    r.t = time_per_call(opt.reps, iters, [&] { w = fc::dft(fc::dft(w), true); });
    const auto A = fc::dft(a);
    r.fwd_err = rel_err(A, ref);
    r.rt_err = rt(fc::dft(A, true));
    rows.push_back(r);
  }
  for (const unsigned flags : {unsigned{FFTW_ESTIMATE}, unsigned{FFTW_MEASURE}}) {
    if (flags == FFTW_MEASURE && !opt.measure) continue;
    Row r{flags == FFTW_ESTIMATE ? "fftw ESTIMATE" : "fftw MEASURE", {}};
    const FftwPair f(n, flags);
    r.plan = f.plan_seconds;
    Aligned w(a);
    r.t = time_per_call(opt.reps, iters, [&] {
      f.forward(w.p);
      f.inverse(w.p);
    });
    Aligned v(a);
    f.forward(v.p);
    r.fwd_err = rel_err(v.vec(), ref);
    f.inverse(v.p);
    r.rt_err = rt(v.vec());
    rows.push_back(r);
  }
  fftw_forget_wisdom();  // MEASURE's wisdom must not help the next length's ESTIMATE plans
  print_rows(n, length_kind(n), naive ? "long-double naive DFT" : "FFTW long double", rows);
}

// ----- Section 2: the lag correlation recipe of lag_correlation.cpp ------------------------

std::vector<double> ar1(std::size_t n, double phi, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> z;
  std::vector<double> x(n);
  double v = 0;
  for (auto& xi : x) xi = 10 + (v = phi * v + z(g));
  return x;
}

std::vector<double> centred(const std::vector<double>& x) {
  long double s = 0;
  for (double v : x) s += v;
  const double m = static_cast<double>(s / static_cast<long double>(x.size()));
  std::vector<double> c(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) c[i] = x[i] - m;
  return c;
}

// r(k), k = -K..K, from centred a, b through transforms of size N (fwd, inv act in place
// on N complex values, inv with 1/N): lag_correlation.cpp's fft_lagged_dots and scaling.
template <class Fwd, class Inv>
std::vector<double> lag_r(const std::vector<double>& a, const std::vector<double>& b,
                          std::ptrdiff_t K, std::size_t N, Complex* z, Complex* p, Fwd&& fwd,
                          Inv&& inv) {
  const std::size_t n = a.size();
  for (std::size_t i = 0; i < N; ++i) z[i] = i < n ? Complex(a[i], b[i]) : Complex(0, 0);
  fwd(z);
  for (std::size_t k = 0; k < N; ++k) {
    const Complex zk = z[k], zm = std::conj(z[k == 0 ? 0 : N - k]);
    p[k] = 0.5 * (zk + zm) * std::conj(Complex(0, -0.5) * (zk - zm));
  }
  inv(p);
  double saa = 0, sbb = 0;
  for (std::size_t i = 0; i < n; ++i) saa += a[i] * a[i], sbb += b[i] * b[i];
  const double scale =
      std::sqrt(saa / static_cast<double>(n)) * std::sqrt(sbb / static_cast<double>(n));
  std::vector<double> r(static_cast<std::size_t>(2 * K + 1));
  for (std::ptrdiff_t k = -K; k <= K; ++k) {
    const std::size_t idx = k >= 0 ? static_cast<std::size_t>(k) : N - static_cast<std::size_t>(-k);
    r[static_cast<std::size_t>(k + K)] =
        std::clamp(p[idx].real() / static_cast<double>(n) / scale, -1.0, 1.0);
  }
  return r;
}

std::size_t smooth_size(std::size_t n) {  // smallest 2^a 3^b 5^c 7^d >= n
  for (std::size_t m = n;; ++m) {
    std::size_t r = m;
    for (std::size_t f : {2u, 3u, 5u, 7u})
      while (r % f == 0) r /= f;
    if (r == 1) return m;
  }
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double e = 0;
  for (std::size_t i = 0; i < a.size(); ++i) e = std::max(e, std::abs(a[i] - b[i]));
  return e;
}

struct LagCase {
  std::size_t n;
  std::ptrdiff_t K;
  const char* what;
};

void bench_lag(const LagCase& c, const Options& opt) {
  const auto x = ar1(c.n, 0.99, 1), y0 = ar1(c.n, 0.95, 2);
  auto y = y0;
  for (std::size_t t = 100; t < c.n; ++t) y[t] += 0.5 * (x[t - 100] - 10);
  const std::size_t N2 = fc::next_power_of_two(c.n + static_cast<std::size_t>(c.K));
  const std::size_t Ns = smooth_size(c.n + static_cast<std::size_t>(c.K));
  std::printf(
      "lag correlation: n = %zu, lags -%td..%td (%s); N = %zu (power of two), %zu (2^a3^b5^c7^d)\n",
      c.n, c.K, c.K, c.what, N2, Ns);
  const auto direct =
      fc::lag_correlation(x, y, {c.K, fc::CorrelationMethod::direct, fc::NanPolicy::refuse}).r;
  const std::size_t iters = std::max<std::size_t>(1, (std::size_t{1} << 20) / N2);
  std::vector<Row> rows;
  {
    Row r{"hand radix-2", {}};
    const double c0 = fb::thread_cpu_seconds();
    const hf::Fft f(N2);  // lag_correlation.cpp built its plan every call: timed with the call
    r.plan = fb::thread_cpu_seconds() - c0;
    std::vector<Complex> z(N2), p(N2);
    std::vector<double> res;
    r.t = time_per_call(opt.reps, iters, [&] {
      const hf::Fft g(N2);
      res = lag_r(
          centred(x), centred(y), c.K, N2, z.data(), p.data(),
          [&](Complex* v) {
            g.forward({v, N2});
          },
          [&](Complex* v) {
            g.inverse({v, N2});
          });
    });
    r.fwd_err = max_diff(res, direct);
    rows.push_back(r);
  }
  {
    Row r{"library", {}};
    std::vector<double> res;
    r.t = time_per_call(opt.reps, iters, [&] {
      res = fc::lag_correlation(x, y, {c.K, fc::CorrelationMethod::fft, fc::NanPolicy::refuse}).r;
    });
    r.fwd_err = max_diff(res, direct);
    rows.push_back(r);
  }
  for (const std::size_t N : {N2, Ns}) {
    Row r{N == N2 ? "fftw ESTIMATE 2^k" : "fftw ESTIMATE smooth", {}};
    const FftwPair f(N, FFTW_ESTIMATE);
    r.plan = f.plan_seconds;
    auto* z = reinterpret_cast<Complex*>(fftw_malloc(sizeof(Complex) * N));
    auto* p = reinterpret_cast<Complex*>(fftw_malloc(sizeof(Complex) * N));
    std::vector<double> res;
    r.t = time_per_call(opt.reps, iters, [&] {
      res = lag_r(
          centred(x), centred(y), c.K, N, z, p, [&](Complex* v) { f.forward(v); },
          [&](Complex* v) { f.inverse(v); });
    });
    r.fwd_err = max_diff(res, direct);
    fftw_free(z);
    fftw_free(p);
    rows.push_back(r);
  }
  const double anchor = rows.front().t.lo;
  for (const Row& r : rows)
    std::printf(
        "  %-20s %9.3f-%-9.3f ms  plan %8.3f ms  hand/this %5.2f  max |r - r_direct| %8.2e\n",
        r.name, 1e3 * r.t.lo, 1e3 * r.t.hi, 1e3 * r.plan, anchor / r.t.lo, r.fwd_err);
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--reps" && i + 1 < argc)
      opt.reps = std::max(1, std::atoi(argv[++i]));
    else if (a == "--no-measure")
      opt.measure = false;
    else if (a == "--max-n" && i + 1 < argc)
      opt.max_n = std::strtoull(argv[++i], nullptr, 10);
    else {
      std::fprintf(stderr, "usage: bench_fft [--reps R] [--no-measure] [--max-n N]\n");
      return 2;
    }
  }
  std::printf(
      "bench_fft: FFTW %s, %d repetitions, CPU time of this thread (user + sys), min-max; load "
      "average %.2f\n",
      fftw_version, opt.reps, fb::load_average());
  std::printf(
      "times: one forward + one inverse transform; hand/this = the hand-written code's time / this "
      "row's (min)\n");
  std::vector<std::size_t> lengths = {1000, 4093, 4095};
  for (std::size_t k = 10; k <= 20; ++k) lengths.push_back(std::size_t{1} << k);
  for (std::size_t n : {30000u, 30011u, 30030u, 300000u, 300007u, 510510u}) lengths.push_back(n);
  for (std::size_t n : lengths)
    if (n <= opt.max_n) bench_transform(n, opt);
  std::printf("\n");
  for (const LagCase& c : {LagCase{30000, 600, "30,000 frames at 120 fps, +-5 s"},
                           LagCase{30011, 3000, "prime length, +-3000"},
                           LagCase{300000, 5000, "300,000 DEM frames, +-5000"},
                           LagCase{1000000, 20000, "10^6 samples, +-20000"}})
    if (c.n <= opt.max_n) bench_lag(c, opt);
  std::printf("load average at the end %.2f\n", fb::load_average());
  fftw_cleanup();
  fftwl_cleanup();
  return 0;
}
