// The TOML subset and the run description: what is accepted, and that every mistake is
// an InputError naming the file and line.
#include <gtest/gtest.h>

#include <cmath>

#include "forcescape/io/error.hpp"
#include "forcescape/pipeline/run_description.hpp"
#include "forcescape/pipeline/toml_subset.hpp"

using namespace forcescape::pipeline;
using forcescape::io::InputError;

namespace {

std::string error_of(const std::string& text) {
  try {
    parse_run_description(text, "run.toml", "/base");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

const std::string kMinimal = R"(
[run]
store = "out/run.h5"
[frames]
source = "frames/"
)";

}  // namespace

TEST(TomlSubset, ValuesTablesAndComments) {
  auto doc = parse_toml_subset(R"(# comment
top = 1
[a]
s = "x \"q\" \\ \n"   # trailing comment
lit = 'C:\path'
i = -42
f = 2.5e-1
big = 1_000
b = true
arr = [1, 2.5, "s", [3, 4],]
empty = []
inf = -inf
[a.c]
k = false
)", "t.toml");
  const auto& a = doc.tables.at("a").entries;
  EXPECT_EQ(std::get<std::string>(a.at("s").v), "x \"q\" \\ \n");
  EXPECT_EQ(std::get<std::string>(a.at("lit").v), "C:\\path");
  EXPECT_EQ(std::get<std::int64_t>(a.at("i").v), -42);
  EXPECT_DOUBLE_EQ(std::get<double>(a.at("f").v), 0.25);
  EXPECT_EQ(std::get<std::int64_t>(a.at("big").v), 1000);
  EXPECT_TRUE(std::get<bool>(a.at("b").v));
  const auto& arr = std::get<TomlValue::Array>(a.at("arr").v);
  ASSERT_EQ(arr.size(), 4u);
  EXPECT_EQ(std::get<TomlValue::Array>(arr[3].v).size(), 2u);
  EXPECT_TRUE(std::get<TomlValue::Array>(a.at("empty").v).empty());
  EXPECT_TRUE(std::isinf(std::get<double>(a.at("inf").v)));
  EXPECT_EQ(a.at("i").line, 6);
  EXPECT_FALSE(std::get<bool>(doc.tables.at("a.c").entries.at("k").v));
  EXPECT_EQ(std::get<std::int64_t>(doc.tables.at("").entries.at("top").v), 1);
}

// Full TOML 1.0 (toml++): what the old subset refused now reads as the standard says.
TEST(Toml, FullSyntaxReadsIntoTheDocumentModel) {
  auto doc = parse_toml_subset(R"(frames = {source = "f", channel = "green"}
compute.dims = [0, 1]
[run]
note = """two
lines"""
[preprocess]
threshold = 0x10
arr = [
  1,  # a comment inside an array
  2,
]
)", "t.toml");
  EXPECT_EQ(std::get<std::string>(doc.tables.at("frames").entries.at("source").v), "f");
  EXPECT_EQ(std::get<TomlValue::Array>(doc.tables.at("compute").entries.at("dims").v).size(), 2u);
  EXPECT_EQ(std::get<std::string>(doc.tables.at("run").entries.at("note").v), "two\nlines");
  EXPECT_EQ(std::get<std::int64_t>(doc.tables.at("preprocess").entries.at("threshold").v), 16);
  EXPECT_EQ(std::get<TomlValue::Array>(doc.tables.at("preprocess").entries.at("arr").v).size(), 2u);
  EXPECT_EQ(doc.tables.at("preprocess").entries.at("threshold").line, 7);
  EXPECT_EQ(doc.tables.at("run").line, 3);
}

TEST(Toml, SyntaxErrorsNameFileLineAndColumn) {
  struct Case {
    const char* text;
    const char* expect;
  };
  const Case cases[] = {
      {"a = 1\nb = \n", "t.toml:2:"},
      {"a = \"open\n", "t.toml:1:"},
      {"a = [1, 2\n", "t.toml:1:11: Error while parsing array"},
      {"a = 1\na = 2\n", "t.toml:2:5: Error while parsing key-value pair: cannot redefine existing integer 'a'"},
      {"[t]\n[t]\n", "t.toml:2:1: Error while parsing table header: cannot redefine existing table 't'"},
      {"a = bare\n", "t.toml:1:5: Error while parsing value"},
      {"a = 1 2\n", "t.toml:1:7:"},
      {"a = 99999999999999999999\n", "is not representable in 64 bits"},
      {"a = \"\\q\"\n", "unknown escape sequence '\\q'"},
      // issue 14: accepted silently once
      {"a = 1__0\n", "t.toml:1:7: Error while parsing decimal integer: underscores may only follow digits"},
      {"a = _1\n", "values may not begin with underscores"},
      {"a = 1_\n", "t.toml:1:"},
      {"a = \"x\x01y\"\n", "t.toml:1:7: Error while parsing string: unescaped control characters"},
      {"a = 'x\x7fy'\n", "control characters other than TAB"},
      // valid TOML that run descriptions never use: refused with the place
      {"[[t]]\nx = 1\n", "t.toml:1:1: 't': arrays of tables ([[...]]) are not used in run descriptions"},
      {"a = [{x = 1}]\n", "t.toml:1:5: 'a': arrays of tables ([[...]]) are not used in run descriptions"},
      {"a = [1, {x = 1}]\n", "t.toml:1:9: 'a': tables inside arrays are not used in run descriptions"},
      {"a = 1979-05-27\n", "t.toml:1:5: 'a': dates and times are not used in run descriptions"},
      {"[a]\nb = true\n[a.b]\nk = 1\n", "t.toml:3:1: Error while parsing table header: cannot redefine existing boolean"},
  };
  for (const auto& c : cases) {
    try {
      parse_toml_subset(c.text, "t.toml");
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << c.text << " -> " << e.what();
    }
  }
}

TEST(Toml, NulInAStringIsRefused) {
  try {
    parse_toml_subset(std::string("a = \"x\0y\"\n", 11), "t.toml");
    ADD_FAILURE() << "accepted a NUL";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.toml:1:7: Error while parsing string: unescaped control characters"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(std::get<std::int64_t>(parse_toml_subset("a = 1_000\n", "t.toml").tables.at("").entries.at("a").v), 1000);
}

TEST(RunDescription, DefaultsAndResolvedPaths) {
  auto d = parse_run_description(kMinimal, "run.toml", "/base");
  EXPECT_EQ(d.store, "/base/out/run.h5");
  ASSERT_TRUE(d.frames);
  EXPECT_EQ(d.frames->source, "/base/frames/");
  EXPECT_EQ(d.frames->threshold, 90);
  EXPECT_EQ(d.frames->rescale, "frame");
  EXPECT_EQ(d.dims, (std::vector<int>{0, 1}));
  EXPECT_TRUE(d.w2_dims.empty());
  EXPECT_EQ(d.text, kMinimal);
  EXPECT_EQ(produced_series(d), (std::vector<std::string>{"tp0", "n0", "tp1", "n1"}));
}

TEST(RunDescription, FullDescription) {
  auto d = parse_run_description(kMinimal + R"(
[preprocess]
threshold = "p75"
rescale = "global"
close_radius = 0
connectivity = 4
[select]
first = 10
last = 99
stride = 3
[signals.force]
file = "/abs/force.csv"
time = "t"
column = "F"
[compute]
dims = [1, 0]
measures = ["tp", "mean_lifespan"]
bands = [0, 1, 2.5]
w2 = [0]
q = "inf"
heatmap = [5, 20]
[correlate]
pairs = ["force:tp1", "w2_0:force"]
max_lag = 12
[events]
velocity = "force"
series = ["tp0_band2"]
)", "run.toml", "/base");
  EXPECT_EQ(d.frames->threshold_mode, "percentile");
  EXPECT_EQ(d.frames->threshold, 75);
  EXPECT_EQ(d.frames->connectivity, 4);
  EXPECT_EQ(d.first, 10);
  EXPECT_EQ(d.last, 99);
  EXPECT_EQ(d.stride, 3);
  ASSERT_EQ(d.signals.size(), 1u);
  EXPECT_EQ(d.signals[0].file, "/abs/force.csv");
  EXPECT_EQ(d.dims, (std::vector<int>{0, 1}));
  EXPECT_FALSE(d.counts);
  EXPECT_TRUE(std::isinf(d.q));
  ASSERT_TRUE(d.heatmap);
  EXPECT_EQ(d.heatmap->second, 20);
  ASSERT_EQ(d.correlations.size(), 2u);
  EXPECT_EQ(d.correlations[1].x, "w2_0");
  EXPECT_EQ(d.max_lag, 12);
}

TEST(RunDescription, MistakesNameFileAndLine) {
  struct Case {
    std::string text;
    const char* expect;
  };
  const Case cases[] = {
      {kMinimal + "[compute]\ndimz = [0]\n", "run.toml:7: unknown key 'dimz' in [compute]"},
      {kMinimal + "[computer]\n", "run.toml:6: unknown table [computer]"},
      {kMinimal + "[compute]\ndims = [0, 3]\n", "run.toml:7: compute.dims: dimensions are 0, 1 or 2"},
      {kMinimal + "[compute]\ndims = \"0\"\n", "run.toml:7: compute.dims must be an array"},
      {kMinimal + "[select]\nstride = 0\n", "run.toml:7: select.stride must be >= 1"},
      {kMinimal + "[compute]\ndims = [0]\n[correlate]\npairs = [\"tp0:tp1\"]\n",
       "run.toml:9: correlate.pairs: series 'tp1' is not produced by this run (add its dimension"},
      {kMinimal + "[correlate]\npairs = [\"tp0\"]\n", "run.toml:7: correlate.pairs entries are \"x:y\""},
      {kMinimal + "[events]\nvelocity = \"v\"\n", "run.toml:7: events.velocity must name a signal"},
      {kMinimal + "[preprocess]\nrescale = \"per-frame\"\n", "run.toml:7: preprocess.rescale must be"},
      // Refused at its own line, before the region and mask options below it are read.
      {kMinimal + "[preprocess]\nconnectivity = 5\nroi = \"nonsense\"\n",
       "run.toml:7: preprocess.connectivity must be 4 or 8"},
      {kMinimal + "[frames]\n", "run.toml:6:1: Error while parsing table header: cannot redefine existing table 'frames'"},
      {"[run]\nstore = \"x.h5\"\n", "run.toml: no input"},
      {kMinimal + "[compute]\nheatmap = [0, 1]\n", "run.toml:7: compute.heatmap is [first, count]"},
      {kMinimal + "[report]\nframe = 3\n", "run.toml:6: [report] given but [run] has no report"},
      {kMinimal + "[compute]\nq = 0.5\n", "run.toml:7: compute.q must be >= 1"},
      // A signal named like a per-frame series: the store kept one of them, and the
      // measures after it were stored under their neighbours' names (found by the MPI
      // store phase on examples/compression-3d, whose signal was `pressure`).
      {kMinimal + "[signals.tp0]\nfile = \"s.csv\"\ncolumn = \"f\"\n",
       "run.toml:6: signal 'tp0' has the name of a per-frame series this run computes ('tp0')"},
  };
  for (const auto& c : cases) {
    const std::string e = error_of(c.text);
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.text << "\n -> " << e;
  }
  // A missing [run] store has no line of its own: the message says what to add.
  EXPECT_NE(error_of("[frames]\nsource = \"f\"\n").find("[run] needs store"), std::string::npos);
}
