// R's ccf as the oracle: deterministic series are written to a temp dir, Rscript
// computes ccf(x, y) and the results must agree to 1e-12 (both paths). Skips visibly
// when Rscript is not installed.
#include <gtest/gtest.h>

#include <sstream>

#include "forcescape/correlate/lag_correlation.hpp"
#include "forcescape/correlate/series_table.hpp"
#include "test_util.hpp"

using namespace forcescape::correlate;

namespace {

#define REQUIRE_R()                                                        \
  if (fc_test::rscript().empty()) FORCESCAPE_MISSING_ORACLE() << "Rscript (r-base-core) not found: R ccf oracle not run"

struct Case {
  std::size_t n;
  std::ptrdiff_t max_lag;
  double phi_x, phi_y;
  bool gaps;
};

void compare_with_r(const Case& c, const std::string& name) {
  const auto dir = fc_test::temp_dir(name);
  auto x = fc_test::ar1(c.n, c.phi_x, 100 + c.n, 12.0);
  auto y = fc_test::ar1(c.n, c.phi_y, 200 + c.n, -4.0);
  // y partly follows x 7 samples later, so the correlation is not just noise.
  for (std::size_t t = 7; t < c.n; ++t) y[t] += 0.8 * (x[t - 7] - 12.0);
  if (c.gaps)
    for (std::size_t t = 3; t < c.n; t += 97) (t % 2 ? x : y)[t] = std::nan("");
  fc_test::write_column(dir / "x.txt", x);
  fc_test::write_column(dir / "y.txt", y);
  std::ostringstream program;  // (a stream: GCC 12 warns falsely on long string + chains)
  program << "x <- scan('" << (dir / "x.txt").string() << "', quiet = TRUE, na.strings = 'NA')\n"
          << "y <- scan('" << (dir / "y.txt").string() << "', quiet = TRUE, na.strings = 'NA')\n"
          << "r <- ccf(x, y, lag.max = " << c.max_lag << ", plot = FALSE"
          << (c.gaps ? ", na.action = na.pass" : "") << ")\n"
          << "stopifnot(all(r$lag[, 1, 1] == -" << c.max_lag << ":" << c.max_lag << "))\n"
          << "writeLines(sprintf('%.17g', r$acf[, 1, 1]), '" << (dir / "r.txt").string() << "')\n";
  std::string why;
  ASSERT_TRUE(fc_test::run_r(dir, program.str(), why)) << why;
  const auto ref = fc_test::read_numbers(dir / "r.txt");
  ASSERT_EQ(ref.size(), static_cast<std::size_t>(2 * c.max_lag + 1));
  for (auto m : {CorrelationMethod::direct, CorrelationMethod::fft}) {
    LagCorrelationOptions o;
    o.max_lag = c.max_lag;
    o.method = m;
    o.nan = c.gaps ? NanPolicy::skip : NanPolicy::refuse;
    const auto got = lag_correlation(x, y, o);
    ASSERT_EQ(got.r.size(), ref.size());
    double err = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) err = std::max(err, std::abs(got.r[i] - ref[i]));
    EXPECT_LT(err, 1e-12) << name << (m == CorrelationMethod::fft ? " fft" : " direct");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", err);
    ::testing::Test::RecordProperty(name + (m == CorrelationMethod::fft ? "_fft" : "_direct") + "_max_abs_diff", buf);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace

TEST(ROracle, ShortSeriesAllLags) { REQUIRE_R(); compare_with_r({40, 39, 0.5, 0.2, false}, "short"); }
TEST(ROracle, AutocorrelatedSeries) { REQUIRE_R(); compare_with_r({2000, 60, 0.97, 0.9, false}, "ar"); }
TEST(ROracle, LongSeriesWideLags) { REQUIRE_R(); compare_with_r({20000, 2000, 0.9, 0.5, false}, "long"); }
TEST(ROracle, GapsSkippedAsNaPass) { REQUIRE_R(); compare_with_r({3000, 40, 0.8, 0.6, true}, "gaps"); }

// The real force record (../shared/data): R reads the raw export itself, so this also
// checks the reader (quoted fields, units line) against R's read.csv.
TEST(ROracle, RealForceRecordDisplacementVsForce) {
  REQUIRE_R();
  const std::string file =
      fc_test::shared_data("photoelastic/force_timeseries_adaptive_force_chains/random1_1.csv");
  if (file.empty()) FORCESCAPE_MISSING_DATA() << FORCESCAPE_SHARED_DATA << "/photoelastic/force_timeseries_adaptive_force_chains/random1_1.csv";
  const auto dir = fc_test::temp_dir("real");
  const SeriesTable t = read_series_table(file);
  const auto force = t.column("Force"), disp = t.column("Displacement");
  // The record is a ramp; correlate the increments, which carry the sensor noise.
  std::ostringstream program;
  program << "d <- read.csv('" << file << "', skip = 1, header = TRUE)[-1, ]\n"
          << "f <- diff(as.numeric(d$Force)); s <- diff(as.numeric(d$Displacement))\n"
          << "r <- ccf(f, s, lag.max = 300, plot = FALSE)\n"
          << "writeLines(sprintf('%.17g', c(length(f), r$acf[, 1, 1])), '" << (dir / "r.txt").string() << "')\n";
  std::string why;
  ASSERT_TRUE(fc_test::run_r(dir, program.str(), why)) << why;
  const auto ref = fc_test::read_numbers(dir / "r.txt");
  std::vector<double> df, ds;
  for (std::size_t i = 1; i < force.size(); ++i) {
    df.push_back(force[i] - force[i - 1]);
    ds.push_back(disp[i] - disp[i - 1]);
  }
  ASSERT_EQ(static_cast<std::size_t>(ref[0]), df.size());
  for (auto m : {CorrelationMethod::direct, CorrelationMethod::fft}) {
    const auto got = lag_correlation(df, ds, {300, m, NanPolicy::refuse});
    double err = 0;
    for (std::size_t i = 0; i < got.r.size(); ++i) err = std::max(err, std::abs(got.r[i] - ref[i + 1]));
    EXPECT_LT(err, 1e-12);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", err);
    RecordProperty(std::string("real_") + (m == CorrelationMethod::fft ? "fft" : "direct") + "_max_abs_diff", buf);
  }
  std::filesystem::remove_all(dir);
}

#include "forcescape/correlate/normal_quantile.hpp"

namespace {

// qnorm / pnorm over the centre and both far tails: agree with R to a few ulps.
TEST(ROracle, NormalQuantileAndCdfEqualRsQnormPnorm) {
  REQUIRE_R();
  const auto dir = fc_test::temp_dir("qnorm");
  std::vector<double> p;
  for (double e = -300; e <= -1; e += 7.5) p.push_back(std::pow(10.0, e));
  for (int k = 1; k < 200; ++k) p.push_back(k / 200.0);
  for (double e = -16; e <= -1; e += 0.5) p.push_back(1 - std::pow(10.0, e));
  fc_test::write_column(dir / "p.txt", p);
  std::ostringstream program;
  program << "p <- scan('" << (dir / "p.txt").string() << "', quiet = TRUE)\n"
          << "writeLines(sprintf('%.17g', qnorm(p)), '" << (dir / "q.txt").string() << "')\n"
          << "z <- seq(-37, 8, by = 0.25)\n"
          << "writeLines(sprintf('%.17g', pnorm(z)), '" << (dir / "c.txt").string() << "')\n";
  std::string why;
  ASSERT_TRUE(fc_test::run_r(dir, program.str(), why)) << why;
  const auto q = fc_test::read_numbers(dir / "q.txt"), c = fc_test::read_numbers(dir / "c.txt");
  ASSERT_EQ(q.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double got = normal_quantile(p[i]);
    EXPECT_LE(std::abs(got - q[i]), 4e-15 * std::max(1.0, std::abs(q[i]))) << "p = " << p[i];
  }
  std::size_t i = 0;
  for (double z = -37; z <= 8; z += 0.25, ++i) {
    ASSERT_LT(i, c.size());
    EXPECT_LE(std::abs(normal_cdf(z) - c[i]), 4e-15 * c[i]) << "z = " << z;
  }
  EXPECT_THROW(normal_quantile(0), std::invalid_argument);
  EXPECT_THROW(normal_quantile(1), std::invalid_argument);
  EXPECT_THROW(normal_quantile(std::nan("")), std::invalid_argument);
}

}  // namespace
