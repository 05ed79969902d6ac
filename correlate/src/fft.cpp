// Discrete Fourier transforms through FFTW3 (see fft.hpp). FFTW replaced the hand-written
// radix-2/Bluestein code (issue 15): bench/correlate/bench_fft measured it 2.2-4.7x faster on
// 2^10..2^20 and 3.7-81x on other lengths (29x at 30,000, 81x at 300,000), errors within 1.5x
// (docs/correlate.md, "FFT: FFTW3 against the hand-written code").
#include "forcescape/correlate/fft.hpp"

#include <fftw3.h>

#include <climits>
#include <cstring>
#include <list>
#include <mutex>
#include <new>
#include <stdexcept>
#include <string>

#include "forcescape/common/cancel.hpp"

namespace forcescape::correlate {

std::size_t next_power_of_two(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

// One FFTW plan: in place, FFTW_ESTIMATE (a fixed algorithm for the length; FFTW_MEASURE
// may pick another one every run, and the bytes would change with it).
struct Fft::Plan {
  fftw_plan plan = nullptr;
  std::size_t n = 0;
};

namespace {

// FFTW's planner (making and destroying plans) is not thread-safe; executing a plan is.
std::mutex& planner_mutex() {
  static std::mutex m;
  return m;
}

void destroy_plan(const Fft::Plan* p) {
  {
    const std::lock_guard lock(planner_mutex());
    fftw_destroy_plan(p->plan);
  }
  delete p;
}

// n complex values with FFTW's SIMD alignment (fftw_malloc).
class AlignedBuffer {
 public:
  explicit AlignedBuffer(std::size_t n)
      : p_(static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * n))) {
    if (p_ == nullptr) throw std::bad_alloc();
  }
  ~AlignedBuffer() { fftw_free(p_); }
  AlignedBuffer(const AlignedBuffer&) = delete;
  AlignedBuffer& operator=(const AlignedBuffer&) = delete;
  fftw_complex* get() const { return p_; }

 private:
  fftw_complex* p_;
};

// The caller holds planner_mutex().
std::shared_ptr<const Fft::Plan> make_plan(std::size_t n, int sign) {
  if (n > static_cast<std::size_t>(INT_MAX))
    throw std::length_error("FFT length " + std::to_string(n) + " is over FFTW's int range");
  auto plan = std::make_unique<Fft::Plan>();
  plan->n = n;
  const AlignedBuffer buf(n);  // FFTW_ESTIMATE reads only its alignment and never writes it
  plan->plan = fftw_plan_dft_1d(static_cast<int>(n), buf.get(), buf.get(), sign, FFTW_ESTIMATE);
  if (plan->plan == nullptr)
    throw std::runtime_error("FFTW could not plan a transform of length " + std::to_string(n));
  return std::shared_ptr<const Fft::Plan>(plan.release(), destroy_plan);
}

// The shared plans, most recently used first. At most kMaxPlans are kept (a plan holds O(n)
// twiddles, some MB at 2^20); one in use elsewhere lives on through its shared_ptr.
std::shared_ptr<const Fft::Plan> plan_for(std::size_t n, int sign) {
  struct Entry {
    std::size_t n;
    int sign;
    std::shared_ptr<const Fft::Plan> plan;
  };
  static constexpr std::size_t kMaxPlans = 16;
  // Never destroyed: a thread may still transform while static objects are destroyed.
  static auto* const cache = new std::list<Entry>;
  std::shared_ptr<const Fft::Plan> evicted;  // released after the lock (destroy_plan locks)
  const std::lock_guard lock(planner_mutex());
  for (auto it = cache->begin(); it != cache->end(); ++it)
    if (it->n == n && it->sign == sign) {
      cache->splice(cache->begin(), *cache, it);
      return cache->front().plan;
    }
  cache->push_front({n, sign, make_plan(n, sign)});
  if (cache->size() > kMaxPlans) {
    evicted = std::move(cache->back().plan);
    cache->pop_back();
  }
  return cache->front().plan;
}

// One uninterruptible FFTW call (20-30 ms of CPU at 2^20, 0.2 ms at 30,000): a poll before each.
void execute(const Fft::Plan& p, Complex* a) {
  common::poll_cancel();
  auto* d = reinterpret_cast<fftw_complex*>(a);  // std::complex<double> is double[2]
  if (fftw_alignment_of(reinterpret_cast<double*>(a)) == 0) {
    fftw_execute_dft(p.plan, d, d);
    return;
  }
  // Off FFTW's alignment (never for std::vector storage on glibc): through an aligned copy,
  // so the one plan of the length, and so the same bytes, serve it too.
  const AlignedBuffer tmp(p.n);
  std::memcpy(tmp.get(), d, sizeof(fftw_complex) * p.n);
  fftw_execute_dft(p.plan, tmp.get(), tmp.get());
  std::memcpy(d, tmp.get(), sizeof(fftw_complex) * p.n);
}

void scale(std::span<Complex> a, std::size_t n) {
  const double s = 1.0 / static_cast<double>(n);
  for (Complex& z : a) z *= s;
}

}  // namespace

Fft::Fft(std::size_t n) : n_(n) {
  if (n == 0 || (n & (n - 1)) != 0) throw std::invalid_argument("Fft: size must be a power of two");
  forward_ = plan_for(n, FFTW_FORWARD);
  inverse_ = plan_for(n, FFTW_BACKWARD);
}

void Fft::forward(std::span<Complex> a) const {
  if (a.size() != n_) throw std::invalid_argument("Fft: wrong input length");
  execute(*forward_, a.data());
}

void Fft::inverse(std::span<Complex> a) const {
  if (a.size() != n_) throw std::invalid_argument("Fft: wrong input length");
  execute(*inverse_, a.data());
  scale(a, n_);
}

std::vector<Complex> dft(std::span<const Complex> a, bool inverse) {
  std::vector<Complex> out(a.begin(), a.end());
  if (out.size() <= 1) return out;
  execute(*plan_for(out.size(), inverse ? FFTW_BACKWARD : FFTW_FORWARD), out.data());
  if (inverse) scale(out, out.size());
  return out;
}

}  // namespace forcescape::correlate
