// The time-series reader on the formats met in practice, its errors, and the real files.
#include "forcescape/correlate/series_table.hpp"

#include <gtest/gtest.h>

#include "forcescape/io/error.hpp"
#include "test_util.hpp"

using namespace forcescape::correlate;
using forcescape::io::InputError;

namespace {
std::string write(const std::string& name, const std::string& text) {
  const auto p = fc_test::temp_dir("table") / name;
  std::ofstream(p) << text;
  return p.string();
}
std::string error_of(const std::string& path) {
  try {
    const auto t = read_series_table(path);
    for (std::size_t i = 0; i < t.columns.size(); ++i) t.series(i);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SeriesTable, HeaderQuotesUnitsAndMissingValues) {
  const auto p = write("a.csv", "\nTime,Force\n(s),(N)\n\"0.0\",\"1.5\"\n\"0.5\",\"\"\n1.0,NA\r\n1.5,-2e-3\n");
  const auto t = read_series_table(p);
  EXPECT_EQ(t.names, (std::vector<std::string>{"Time", "Force"}));
  EXPECT_EQ(t.units, (std::vector<std::string>{"(s)", "(N)"}));
  ASSERT_EQ(t.rows(), 4u);
  EXPECT_EQ(t.line, (std::vector<std::int64_t>{4, 5, 6, 7}));
  EXPECT_EQ(t.column("Force")[0], 1.5);
  EXPECT_TRUE(std::isnan(t.column("2")[1]));
  EXPECT_TRUE(std::isnan(t.column("Force")[2]));
  EXPECT_EQ(t.column("Force")[3], -2e-3);
}

TEST(SeriesTable, WhitespaceColumnsWithCommentHeader) {
  const auto p = write("b.txt", "# step time v\n100 0.5 1e-3\n200 1.0 -0\n");
  const auto t = read_series_table(p);
  EXPECT_EQ(t.names, (std::vector<std::string>{"step", "time", "v"}));
  EXPECT_EQ(t.column("v")[0], 1e-3);
}

TEST(SeriesTable, HeaderlessSingleColumn) {
  const auto p = write("c.csv", "1\n2.5\n3\n");
  EXPECT_EQ(read_series_column(p), (std::vector<double>{1, 2.5, 3}));
  const auto q = write("d.csv", "x,y\n1,2\n");
  EXPECT_THROW(read_series_column(q), InputError);
  EXPECT_EQ(read_series_column(q, "y"), (std::vector<double>{2}));
  EXPECT_THROW(read_series_column(q, "z"), InputError);
}

TEST(SeriesTable, TextColumnsAreKeptButAreNotSeries) {
  // As `forcescape series images` writes it: frame,file,tp0,...
  const auto p = write("t.csv", "frame,file,tp0\n0,f_0001.png,1.5\n1,f_0002.png,2\n");
  const auto t = read_series_table(p);
  EXPECT_EQ(t.names, (std::vector<std::string>{"frame", "file", "tp0"}));
  EXPECT_TRUE(t.units.empty());
  EXPECT_EQ(t.column("tp0")[1], 2.0);
  try {
    t.column("file");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), p + ":2: 'f_0001.png' in column 'file' is not a finite number");
  }
}

TEST(SeriesTable, ErrorsNameFileAndLine) {
  const auto p = write("e.csv", "x\n1\n2\nabc\n");
  EXPECT_EQ(error_of(p), p + ":4: 'abc' in column 'x' is not a finite number");
  const auto q = write("f.csv", "x,y\n1,2\n3\n");
  EXPECT_EQ(error_of(q), q + ":3: expected 2 fields, found 1");
  const auto r = write("g.csv", "x\n1\ninf\n");
  EXPECT_NE(error_of(r).find(":3:"), std::string::npos);
  EXPECT_EQ(error_of(write("h.csv", "x\n")), write("h.csv", "x\n") + ": no data rows");
  EXPECT_NE(error_of("/nonexistent/file.csv").find("cannot open"), std::string::npos);
}

TEST(SeriesTable, RealFiles) {
  const std::string a =
      fc_test::shared_data("photoelastic/force_timeseries_adaptive_force_chains/random1_1.csv");
  const std::string b = fc_test::shared_data("dem/B_shear/B_shear_wall.txt");
  if (a.empty() || b.empty()) FORCESCAPE_MISSING_DATA() << FORCESCAPE_SHARED_DATA << "/photoelastic/force_timeseries_adaptive_force_chains/random1_1.csv or /dem/B_shear/B_shear_wall.txt";
  const auto t = read_series_table(a);
  EXPECT_EQ(t.names, (std::vector<std::string>{"Time", "Displacement", "Force"}));
  EXPECT_EQ(t.rows(), 8381u);
  EXPECT_EQ(t.column("Time").back(), 167.544);
  EXPECT_EQ(t.column("Force").back(), 10.0002);
  const auto w = read_series_table(b);
  EXPECT_EQ(w.names.size(), 10u);
  EXPECT_EQ(w.names[4], "vx_wall");
  EXPECT_EQ(w.rows(), 501u);
  EXPECT_EQ(w.column("step").front(), 1380000.0);
}
