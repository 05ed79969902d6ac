// The time-series subcommands end to end: the xcorr contract (header, lags, values,
// errors), R's ccf through the CLI, and events -> epoch on the real sheared-wall record.
#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>

#include "forcescape/correlate/lag_correlation.hpp"
#include "forcescape/correlate/series_table.hpp"
#include "test_util.hpp"

using namespace forcescape::correlate;
namespace fs = std::filesystem;

namespace {

struct CliRun {
  int status = 0;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CliRun run(const fs::path& dir, const std::string& args) {
  std::ostringstream cmd;  // (a stream: GCC 12 warns falsely on "lit" + std::string chains)
  cmd << "'" << FORCESCAPE_CLI << "' " << args << " > '" << (dir / "stdout").string() << "' 2> '"
      << (dir / "stderr").string() << "'";
  const int s = std::system(cmd.str().c_str());
  return {WIFEXITED(s) ? WEXITSTATUS(s) : -1, slurp(dir / "stdout"), slurp(dir / "stderr")};
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  std::string l;
  while (std::getline(ss, l)) v.push_back(l);
  return v;
}

std::string forcescape_test_fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string q(const fs::path& p) {
  std::string s(1, '\'');
  s += p.string();
  s += '\'';
  return s;
}

}  // namespace

TEST(CliXcorr, ContractHeaderLagsAndValues) {
  const auto dir = fc_test::temp_dir("cli_xcorr");
  const auto x = fc_test::ar1(500, 0.8, 1), y = fc_test::ar1(500, 0.8, 2);
  fc_test::write_column(dir / "x.csv", x, "x");
  fc_test::write_column(dir / "y.csv", y);  // no header
  const CliRun r = run(dir, "xcorr " + q(dir / "x.csv") + " " + q(dir / "y.csv") + " --max-lag 12 --rate 120");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto l = lines(r.out);
  ASSERT_EQ(l.size(), 26u);
  EXPECT_EQ(l[0], "lag,lag_seconds,r");
  const auto ref = lag_correlation(x, y, {12, CorrelationMethod::direct, NanPolicy::refuse});
  for (int k = -12; k <= 12; ++k) {
    std::stringstream ss(l[static_cast<std::size_t>(k + 13)]);
    std::string a, b, c;
    std::getline(ss, a, ',');
    std::getline(ss, b, ',');
    std::getline(ss, c, ',');
    EXPECT_EQ(std::stoi(a), k);
    EXPECT_EQ(std::stod(b), k / 120.0);
    EXPECT_NEAR(std::stod(c), ref.at(k), 1e-15);  // round-trip digits, either path
  }
  // --out writes the same bytes; the peak goes to stderr and to --peak.
  const CliRun r2 = run(dir, "xcorr " + q(dir / "x.csv") + " " + q(dir / "y.csv") + " --max-lag 12 --rate 120 --out " +
                              q(dir / "o.csv") + " --peak " + q(dir / "p.csv"));
  ASSERT_EQ(r2.status, 0) << r2.err;
  EXPECT_EQ(slurp(dir / "o.csv"), r.out);
  EXPECT_NE(r2.err.find("peak r ="), std::string::npos);
  EXPECT_EQ(lines(slurp(dir / "p.csv")).size(), 2u);
  fs::remove_all(dir);
}

TEST(CliXcorr, BadInputIsOneLineAndNonZero) {
  const auto dir = fc_test::temp_dir("cli_xcorr_bad");
  const auto x = fc_test::ar1(100, 0.8, 1);
  fc_test::write_column(dir / "x.csv", x);
  fc_test::write_column(dir / "c.csv", std::vector<double>(100, 4.0));
  fc_test::write_column(dir / "short.csv", std::vector<double>(x.begin(), x.begin() + 99));
  auto gap = x;
  gap[41] = std::nan("");
  fc_test::write_column(dir / "gap.csv", gap, "v");
  auto check = [&](const std::string& args, const std::string& needle) {
    const CliRun r = run(dir, args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
  };
  check("xcorr " + q(dir / "x.csv") + " " + q(dir / "c.csv") + " --max-lag 3", "c.csv: correlation undefined");
  check("xcorr " + q(dir / "x.csv") + " " + q(dir / "short.csv") + " --max-lag 3", "unequal lengths");
  check("xcorr " + q(dir / "gap.csv") + " " + q(dir / "x.csv") + " --max-lag 3", "gap.csv:43: missing value");
  check("xcorr " + q(dir / "x.csv") + " " + q(dir / "nope.csv") + " --max-lag 3", "nope.csv");
  check("xcorr " + q(dir / "x.csv") + " " + q(dir / "x.csv"), "--max-lag");
  // Gaps skipped on request.
  const CliRun ok = run(dir, "xcorr " + q(dir / "gap.csv") + " " + q(dir / "x.csv") + " --max-lag 3 --nan skip");
  EXPECT_EQ(ok.status, 0) << ok.err;
  fs::remove_all(dir);
}

TEST(CliXcorr, EqualsRsCcf) {
  if (fc_test::rscript().empty()) FORCESCAPE_MISSING_ORACLE() << "Rscript (r-base-core) not found: R ccf oracle not run";
  const auto dir = fc_test::temp_dir("cli_r");
  auto x = fc_test::ar1(30000, 0.95, 3), y = fc_test::ar1(30000, 0.9, 4);
  for (std::size_t t = 20; t < y.size(); ++t) y[t] += x[t - 20];
  fc_test::write_column(dir / "x.csv", x);
  fc_test::write_column(dir / "y.csv", y);
  std::string why;
  ASSERT_TRUE(fc_test::run_r(dir,
                             "x <- scan('" + (dir / "x.csv").string() + "', quiet = TRUE)\n" +
                                 "y <- scan('" + (dir / "y.csv").string() + "', quiet = TRUE)\n" +
                                 "writeLines(sprintf('%.17g', ccf(x, y, lag.max = 3000, plot = FALSE)$acf), '" +
                                 (dir / "r.txt").string() + "')\n",
                             why))
      << why;
  const auto ref = fc_test::read_numbers(dir / "r.txt");
  for (const std::string m : {"direct", "fft"}) {
    const CliRun r = run(dir, "xcorr " + q(dir / "x.csv") + " " + q(dir / "y.csv") + " --max-lag 3000 --method " + m +
                               " --out " + q(dir / "o.csv"));
    ASSERT_EQ(r.status, 0) << r.err;
    const auto t = read_series_table((dir / "o.csv").string());
    const auto rr = t.column("r");
    ASSERT_EQ(rr.size(), ref.size());
    double err = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) err = std::max(err, std::abs(rr[i] - ref[i]));
    EXPECT_LT(err, 1e-12) << m;
    // The planted 20-sample lead of x shows as a peak at lag -20.
    EXPECT_NE(r.err.find("at lag -20 "), std::string::npos) << r.err;
  }
  fs::remove_all(dir);
}

TEST(CliMovcorr, MissingWindowsAreReported) {
  const auto dir = fc_test::temp_dir("cli_mov");
  const auto x = fc_test::ar1(50, 0.5, 1), y = fc_test::ar1(50, 0.5, 2);
  fc_test::write_column(dir / "x.csv", x);
  fc_test::write_column(dir / "y.csv", y);
  const CliRun r = run(dir, "movcorr " + q(dir / "x.csv") + " " + q(dir / "y.csv") + " --window 10 --step 5");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto l = lines(r.out);
  ASSERT_EQ(l.size(), 11u);
  EXPECT_EQ(l[0], "center,center_seconds,first,last,r,status");
  EXPECT_EQ(l[1], "0,0,-5,4,,off_series");
  EXPECT_EQ(l[2].substr(0, 8), "5,5,0,9,");                 // centre 5: samples 0..9 fit
  EXPECT_EQ(l[10].substr(l[10].size() - 3), ",ok");         // centre 45: samples 40..49 fit
  EXPECT_NE(r.err.find("off_series"), std::string::npos);
  fs::remove_all(dir);
}

TEST(CliEventsEpoch, RealShearedWallRecord) {
  const std::string wall = fc_test::shared_data("dem/B_shear/B_shear_wall.txt");
  if (wall.empty()) FORCESCAPE_MISSING_DATA() << FORCESCAPE_SHARED_DATA << "/dem/B_shear/B_shear_wall.txt";
  const auto dir = fc_test::temp_dir("cli_events");
  const CliRun e = run(dir, "events '" + wall + "' --column vx_wall --time-column time --position-column x_wall --out " +
                             q(dir / "events.csv") + " --stats " + q(dir / "stats.csv"));
  ASSERT_EQ(e.status, 0) << e.err;
  EXPECT_NE(e.err.find("start threshold"), std::string::npos);
  const auto ev = read_series_table((dir / "events.csv").string());
  ASSERT_GE(ev.rows(), 1u);
  EXPECT_EQ(ev.names, (std::vector<std::string>{"event", "start", "end", "peak", "start_time", "end_time",
                                                "duration", "size", "peak_velocity", "truncated"}));
  const CliRun p = run(dir, "epoch '" + wall + "' --column F_spring --events " + q(dir / "events.csv") +
                             " --before 100 --after 50 --rate 50 --excluded " + q(dir / "ex.csv") +
                             " --out " + q(dir / "epoch.csv"));
  ASSERT_EQ(p.status, 0) << p.err;
  const auto ep = read_series_table((dir / "epoch.csv").string());
  EXPECT_EQ(ep.rows(), 151u);
  // The spring force before the main slip: averaged over the events that fit.
  const auto n = ep.column("n");
  const auto ex = lines(slurp(dir / "ex.csv"));
  ASSERT_GE(ex.size(), 1u);
  EXPECT_EQ(ex[0], "event,start,reason");
  EXPECT_EQ(static_cast<std::size_t>(n[0]) + ex.size() - 1, ev.rows());
  EXPECT_NE(p.err.find("events averaged"), std::string::npos);
  // Derivative and AUC run too.
  const CliRun d = run(dir, "epoch '" + wall + "' --column F_spring --events " + q(dir / "events.csv") +
                             " --before 100 --after 50 --rate 50 --derivative --auc-horizon 20 --auc-out " +
                             q(dir / "auc.csv"));
  ASSERT_EQ(d.status, 0) << d.err;
  EXPECT_EQ(lines(slurp(dir / "auc.csv")).size(), 2u);
  fs::remove_all(dir);
}

// The real 50 Hz force record has irregular stamps: --x-time/--y-time put both columns
// on a uniform grid over their overlap before correlating, and say so.
TEST(CliXcorr, AlignsOnTimeColumnsOfTheRealRecord) {
  const std::string file =
      fc_test::shared_data("photoelastic/force_timeseries_adaptive_force_chains/random1_1.csv");
  if (file.empty()) FORCESCAPE_MISSING_DATA() << FORCESCAPE_SHARED_DATA << "/photoelastic/force_timeseries_adaptive_force_chains/random1_1.csv";
  const auto dir = fc_test::temp_dir("cli_align");
  const CliRun r = run(dir, "xcorr '" + file + "' '" + file +
                                "' --x-column Force --y-column Displacement --x-time Time --y-time Time"
                                " --rate 50 --max-lag 100");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto l = lines(r.out);
  ASSERT_EQ(l.size(), 202u);
  EXPECT_EQ(l[1].substr(0, 10), "-100,-2,0.");  // a ramp against a ramp: strongly positive
  EXPECT_NE(r.err.find("aligned onto 8378 samples at 50 Hz over the overlap [0, 167.54]"), std::string::npos)
      << r.err;
  // Without the time columns the raw rows are used as they are.
  const CliRun raw = run(dir, "xcorr '" + file + "' '" + file + "' --x-column Force --y-column Displacement --max-lag 1");
  EXPECT_EQ(raw.status, 0) << raw.err;
  fs::remove_all(dir);
}

// events -> epoch on a synthetic record with planted slips of two sizes: every slip is
// found, the size split puts the small and the large ones apart, and a measure that
// rises before each slip is averaged back exactly.
TEST(CliEventsEpoch, PlantedSlipsAndSizeGroups) {
  const auto dir = fc_test::temp_dir("cli_planted");
  const std::size_t n = 12000;
  fc_test::Normal z(77);
  std::vector<double> v(n), m(n, 0.0);
  for (auto& x : v) x = 0.02 + 0.002 * z();
  std::vector<std::size_t> onset;
  for (std::size_t s = 500, i = 0; s + 300 < n; s += 1000, ++i) {
    onset.push_back(s);
    const std::size_t len = i % 2 ? 80 : 20;  // large and small slips alternate
    for (std::size_t k = 0; k < len; ++k) v[s + k] += 1.0;
    v[s - 1] = 0.019;  // below v_s: the start is then exactly the onset (no noise run-in)
    for (std::size_t k = 1; k <= 30; ++k) m[s - k] = 30.0 - static_cast<double>(k);  // precursor
  }
  std::ostringstream csv;
  csv << "v,m\n";
  for (std::size_t i = 0; i < n; ++i) csv << forcescape_test_fmt(v[i]) << "," << forcescape_test_fmt(m[i]) << "\n";
  std::ofstream(dir / "rec.csv") << csv.str();
  const CliRun e = run(dir, "events " + q(dir / "rec.csv") + " --column v --rate 100 --out " + q(dir / "ev.csv"));
  ASSERT_EQ(e.status, 0) << e.err;
  const auto ev = read_series_table((dir / "ev.csv").string());
  ASSERT_EQ(ev.rows(), onset.size());
  for (std::size_t i = 0; i < onset.size(); ++i) EXPECT_EQ(ev.column("start")[i], static_cast<double>(onset[i]));
  const CliRun p = run(dir, "epoch " + q(dir / "rec.csv") + " --column m --events " + q(dir / "ev.csv") +
                                " --before 40 --after 10 --size-groups 2 --out " + q(dir / "ep.csv"));
  ASSERT_EQ(p.status, 0) << p.err;
  const auto ep = read_series_table((dir / "ep.csv").string());
  ASSERT_EQ(ep.rows(), 3u * 51u);  // group 0 (all), 1 (small), 2 (large)
  const auto g = ep.column("group"), off = ep.column("offset"), cnt = ep.column("n"), mean = ep.column("mean");
  for (std::size_t r = 0; r < ep.rows(); ++r) {
    const double k = -off[r];
    EXPECT_DOUBLE_EQ(mean[r], k >= 1 && k <= 30 ? 30.0 - k : 0.0);
    EXPECT_EQ(cnt[r], g[r] == 0 ? static_cast<double>(onset.size()) : static_cast<double>(onset.size()) / 2);
  }
  EXPECT_NE(p.err.find("group 1"), std::string::npos) << p.err;
  fs::remove_all(dir);
}

// Surrogate significance through the CLI: the --peak row carries the p-value, and the
// same seed gives the same bytes.
TEST(CliXcorr, SurrogatePeakRowIsDeterministic) {
  const auto dir = fc_test::temp_dir("cli_surr");
  const auto x = fc_test::ar1(800, 0.9, 31);
  auto y = fc_test::ar1(800, 0.9, 32);
  for (std::size_t t = 3; t < y.size(); ++t) y[t] += 2.0 * x[t - 3];
  fc_test::write_column(dir / "x.csv", x);
  fc_test::write_column(dir / "y.csv", y);
  const std::string args = "xcorr " + q(dir / "x.csv") + " " + q(dir / "y.csv") +
                           " --max-lag 20 --surrogates 19 --surrogate block --block 40 --seed 5 --out " +
                           q(dir / "o.csv") + " --peak ";
  const CliRun a = run(dir, args + q(dir / "p1.csv"));
  const CliRun b = run(dir, args + q(dir / "p2.csv"));
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(slurp(dir / "p1.csv"), slurp(dir / "p2.csv"));
  const auto p = read_series_table((dir / "p1.csv").string());
  EXPECT_EQ(p.column("peak_lag")[0], -3.0);
  EXPECT_DOUBLE_EQ(p.column("surrogate_p")[0], 0.05);  // 1 / (19 + 1): beats every surrogate
  EXPECT_EQ(p.column("surrogates")[0], 19.0);
  fs::remove_all(dir);
}

// Issue 16.4 through the CLI, on the real wall record at the README's drive speed:
// --raw gives the slip and its rebound, the default the slip alone (the counts on
// stderr), --min-size-fraction 0 keeps the rebound (it unloads a little), and the
// options' mistakes are usage errors.
TEST(CliEvents, DefaultsCountSlipsNotTheRebound) {
  const std::string wall = fc_test::shared_data("dem/B_shear/B_shear_wall.txt");
  if (wall.empty()) FORCESCAPE_MISSING_DATA() << FORCESCAPE_SHARED_DATA << "/dem/B_shear/B_shear_wall.txt";
  const auto dir = fc_test::temp_dir("cli_events_defaults");
  const std::string base = "events '" + wall + "' --column vx_wall --time-column time --position-column x_wall --coarse 0.05";
  const CliRun raw = run(dir, base + " --raw");
  ASSERT_EQ(raw.status, 0) << raw.err;
  EXPECT_EQ(lines(raw.out).size(), 3u);  // header + slip + rebound
  EXPECT_NE(raw.err.find("raw: every candidate"), std::string::npos) << raw.err;
  const CliRun def = run(dir, base);
  ASSERT_EQ(def.status, 0) << def.err;
  EXPECT_EQ(lines(def.out).size(), 2u);
  EXPECT_NE(def.err.find("2 candidates: 0 merged into the slip before, 0 unloading nothing, 1 below 0.1 of the largest"),
            std::string::npos)
      << def.err;
  const CliRun all = run(dir, base + " --min-size-fraction 0 --merge-fraction 0.5");
  ASSERT_EQ(all.status, 0) << all.err;
  EXPECT_EQ(lines(all.out).size(), 3u);
  for (const std::string& bad : {std::string(" --raw --merge-fraction 0.2"), std::string(" --min-size-fraction 2"),
                                 std::string(" --merge-fraction -1")}) {
    const CliRun b = run(dir, base + bad);
    EXPECT_EQ(b.status, 2) << bad;
    EXPECT_EQ(lines(b.err).size(), 1u) << b.err;
  }
  fs::remove_all(dir);
}
