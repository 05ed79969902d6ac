// bench_correlate [n] [max_lag] [--no-r]: times the lag cross-correlation of an n-sample
// pair (default 300,000) over lags -K..K (default 5,000) by FFT and by the direct sum,
// single-threaded, and R's ccf on the same input (the anchor); prints times, ratios and
// the largest differences. Also times the moving window, slip detection and the epoch
// average at the same length.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "forcescape/correlate/epoch_average.hpp"
#include "forcescape/correlate/lag_correlation.hpp"
#include "forcescape/correlate/moving_correlation.hpp"
#include "forcescape/correlate/slip_events.hpp"
#include "../common/measure.hpp"

namespace fc = forcescape::correlate;
namespace fb = forcescape::bench;

namespace {

double g_cpu = 0;  // CPU time of the best run (the machine may be shared: wall > CPU)

template <class F>
double best_of(int reps, F&& f) {
  double best = 1e300;
  for (int i = 0; i < reps; ++i) {
    const double c0 = fb::process_cpu_seconds();
    const double t0 = fb::wall_seconds();
    f();
    const double wall = fb::wall_seconds() - t0;
    if (wall < best) {
      best = wall;
      g_cpu = fb::process_cpu_seconds() - c0;
    }
  }
  return best;
}

std::vector<double> ar1(std::size_t n, double phi, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::vector<double> x(n);
  double v = 0;
  for (auto& xi : x) {
    const double u1 = (static_cast<double>(g() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = static_cast<double>(g() >> 11) * 0x1.0p-53;
    v = phi * v + std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2);
    xi = 10 + v;
  }
  return x;
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double e = 0;
  for (std::size_t i = 0; i < a.size(); ++i) e = std::max(e, std::abs(a[i] - b[i]));
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t n = 300000;
  std::ptrdiff_t K = 5000;
  bool with_r = true;
  std::vector<std::string> pos;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-r") with_r = false;
    else pos.push_back(a);
  }
  if (pos.size() > 0) n = std::stoul(pos[0]);
  if (pos.size() > 1) K = std::stol(pos[1]);

  const auto x = ar1(n, 0.99, 1);
  auto y = ar1(n, 0.95, 2);
  for (std::size_t t = 100; t < n; ++t) y[t] += 0.5 * (x[t - 100] - 10);

  std::printf("lag cross-correlation: n = %zu, lags %td..%td (%td lags), single thread\n", n, -K, K, 2 * K + 1);
  fc::LagCorrelation fft, direct;
  const double t_fft = best_of(5, [&] { fft = fc::lag_correlation(x, y, {K, fc::CorrelationMethod::fft, fc::NanPolicy::refuse}); });
  std::printf("  fft      %9.4f s wall, %.4f s CPU  (best of 5)\n", t_fft, g_cpu);
  const double t_auto = best_of(3, [&] { (void)fc::lag_correlation(x, y, {K, fc::CorrelationMethod::automatic, fc::NanPolicy::refuse}); });
  std::printf("  auto     %9.4f s wall, %.4f s CPU  (picks %s)\n", t_auto, g_cpu,
              fc::choose_method(n, K) == fc::CorrelationMethod::fft ? "fft" : "direct");
  const double t_direct = best_of(1, [&] { direct = fc::lag_correlation(x, y, {K, fc::CorrelationMethod::direct, fc::NanPolicy::refuse}); });
  std::printf("  direct   %9.4f s wall, %.4f s CPU  (ratio direct/fft %.1f)\n", t_direct, g_cpu, t_direct / t_fft);
  std::printf("  max |r_fft - r_direct| = %.3g\n", max_diff(fft.r, direct.r));
  std::printf("  peak: lag %td, r = %.6f\n", fc::correlation_peak(fft).lag, fc::correlation_peak(fft).r);

  const std::string rscript = FORCESCAPE_RSCRIPT;
  if (with_r && !rscript.empty()) {
    const auto dir = std::filesystem::temp_directory_path() / ("forcescape_bench_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    {
      std::ofstream o(dir / "xy.bin", std::ios::binary);
      o.write(reinterpret_cast<const char*>(x.data()), static_cast<std::streamsize>(n * sizeof(double)));
      o.write(reinterpret_cast<const char*>(y.data()), static_cast<std::streamsize>(n * sizeof(double)));
    }
    std::ostringstream prog;
    prog << "con <- file('" << (dir / "xy.bin").string() << "', 'rb')\n"
         << "x <- readBin(con, 'double', " << n << "); y <- readBin(con, 'double', " << n << "); close(con)\n"
         << "t <- system.time(r <- ccf(x, y, lag.max = " << K << ", plot = FALSE))[['elapsed']]\n"
         << "writeLines(c(sprintf('%.17g', t), sprintf('%.17g', r$acf)), '" << (dir / "r.txt").string() << "')\n";
    std::ofstream(dir / "b.R") << prog.str();
    const std::string cmd = "'" + rscript + "' --vanilla '" + (dir / "b.R").string() + "' > /dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) {
      std::ifstream in(dir / "r.txt");
      std::vector<double> r;
      std::string s;
      while (in >> s) r.push_back(std::stod(s));
      const double t_r = r.front();
      r.erase(r.begin());
      std::printf("  R ccf    %9.4f s  (anchor; ratio R/fft %.0f)\n", t_r, t_r / t_fft);
      std::printf("  max |r_fft - r_R| = %.3g, max |r_direct - r_R| = %.3g\n", max_diff(fft.r, r), max_diff(direct.r, r));
    } else {
      std::printf("  R ccf    failed to run\n");
    }
    std::filesystem::remove_all(dir);
  } else {
    std::printf("  R ccf    not run (%s)\n", with_r ? "Rscript not found" : "--no-r");
  }

  std::printf("moving window: w = 1000, step 10\n");
  const double t_mov = best_of(3, [&] { (void)fc::moving_correlation(x, y, {1000, 10, 0, 0}); });
  std::printf("  %9.4f s wall, %.4f s CPU\n", t_mov, g_cpu);
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = 0.02 + 0.005 * std::sin(0.37 * static_cast<double>(i)) + ((i % 3000) < 60 ? 1.0 : 0.0);
  fc::SlipDetection d;
  const double t_ev = best_of(3, [&] { d = fc::detect_slip_events(v, {}); });
  std::printf("slip events: %zu events in %9.4f s\n", d.events.size(), t_ev);
  std::vector<fc::EventSpan> spans;
  for (const auto& e : d.events) spans.push_back({e.start, e.end});
  const double t_ep = best_of(3, [&] { (void)fc::epoch_average(x, spans, {1000, 500}); });
  std::printf("epoch average [-1000, 500] over %zu events: %9.4f s\n", spans.size(), t_ep);
  return 0;
}
