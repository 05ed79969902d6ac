// Diagram CSV and edge-list CSV (docs/architecture.md, "File formats"): a write/read round trip that keeps every
// double bit for bit, and bad input rejected with an InputError whose one-line message
// names the file and the 1-based line ("<file>:<line>: <what>").
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "forcescape/io/csv.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/edge_list_csv.hpp"
#include "forcescape/io/error.hpp"

namespace fio = forcescape::io;
namespace ft = forcescape::topology;
namespace fsys = std::filesystem;

namespace {

class TempDir {
 public:
  TempDir() {
    path_ = fsys::temp_directory_path() /
            ("forcescape_io_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fsys::create_directories(path_);
  }
  ~TempDir() { fsys::remove_all(path_); }
  std::string write(const std::string& name, const std::string& text) const {
    const auto p = (path_ / name).string();
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  std::string path(const std::string& name) const { return (path_ / name).string(); }

 private:
  fsys::path path_;
};

ft::PersistencePoint pt(int dim, double birth, double death, bool essential) {
  ft::PersistencePoint p;
  p.dim = dim;
  p.birth = birth;
  p.death = death;
  p.essential = essential;
  return p;
}

// The message of the InputError thrown by f, or "" (and a test failure) if none.
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const fio::InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected InputError, nothing thrown";
  return "";
}

void expect_one_line_naming(const std::string& msg, const std::string& file, const std::string& where) {
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  EXPECT_NE(msg.find(file + where), std::string::npos) << "message '" << msg << "' should contain '"
                                                        << file + where << "'";
}

}  // namespace

TEST(DiagramCsv, RoundTripIsExact) {
  TempDir dir;
  ft::Diagram d;
  const double tiny = std::numeric_limits<double>::denorm_min();
  d.points = {pt(0, 255, 0, true),         pt(0, 0.1 + 0.2, 0.1, false), pt(1, 1.0 / 3.0, 1e-300, false),
              pt(1, 1e300, -1e300, false), pt(0, 7, tiny, false),        pt(2, -0.5, -2.75, false),
              pt(1, 12345678.901234567, 12345678.901234565, false)};
  std::ostringstream os;
  fio::write_diagram_csv(os, d);
  const std::string text = os.str();
  EXPECT_EQ(text.substr(0, text.find('\n')), "dim,birth,death,essential");
  const auto path = dir.write("d.csv", text);
  const ft::Diagram back = fio::read_diagram_csv(path);
  auto key = [](const ft::Diagram& x) {
    std::vector<std::tuple<int, double, double, bool>> k;
    for (const auto& p : x.points) k.emplace_back(p.dim, p.birth, p.death, p.essential);
    std::sort(k.begin(), k.end());
    return k;
  };
  EXPECT_EQ(key(back), key(d));
  // Written in canonical order: rewriting what was read gives the same bytes.
  std::ostringstream again;
  fio::write_diagram_csv(again, back);
  EXPECT_EQ(again.str(), text);
}

TEST(DiagramCsv, ReadsByHeaderNameWithExtraColumns) {
  TempDir dir;
  const auto path = dir.write("d.csv",
                              "birth_x,essential,death,dim,birth\n"
                              "3,0,93,0,200\n"
                              "1,1,0,0,255\r\n"
                              "\n"
                              "4,0,120,1,180\n");
  const ft::Diagram d = fio::read_diagram_csv(path);
  ASSERT_EQ(d.points.size(), 3u);
  std::multiset<std::tuple<int, double, double, bool>> got;
  for (const auto& p : d.points) got.emplace(p.dim, p.birth, p.death, p.essential);
  EXPECT_EQ(got, (std::multiset<std::tuple<int, double, double, bool>>{
                     {0, 255, 0, true}, {0, 200, 93, false}, {1, 180, 120, false}}));
  // essential is optional (default 0)
  const auto q = fio::read_diagram_csv(dir.write("e.csv", "dim,birth,death\n1,2,1\n"));
  ASSERT_EQ(q.points.size(), 1u);
  EXPECT_FALSE(q.points[0].essential);
}

TEST(DiagramCsv, FormatDoubleRoundTrips) {
  for (double x : {0.1, 1.0 / 3.0, 1e-320, -0.0, 255.0, 1e22, 2.5e-8, 9007199254740993.0}) {
    const std::string s = fio::format_double(x);
    EXPECT_EQ(std::strtod(s.c_str(), nullptr), x) << s;
    EXPECT_EQ(std::signbit(std::strtod(s.c_str(), nullptr)), std::signbit(x)) << s;
  }
  EXPECT_EQ(fio::format_double(255), "255");
}

TEST(DiagramCsv, BadInputNamesFileAndLine) {
  TempDir dir;
  struct Case {
    const char* text;
    const char* where;  // ":<line>:" or ":" for file-level errors
  };
  const Case cases[] = {
      {"dim,birth,death,essential\n0,nan,0,1\n", ":2:"},
      {"dim,birth,death,essential\n0,5,0,0\n0,inf,0,0\n", ":3:"},
      {"dim,birth,death,essential\n0,5,-inf,0\n", ":2:"},
      {"dim,birth,death,essential\n0,5,6,0\n", ":2:"},          // birth < death
      {"dim,birth,death,essential\n-1,5,0,0\n", ":2:"},         // bad dim
      {"dim,birth,death,essential\nx,5,0,0\n", ":2:"},
      {"dim,birth,death,essential\n0,5,0,2\n", ":2:"},          // essential not 0/1
      {"dim,birth,death,essential\n0,5,0\n", ":2:"},            // missing field
      {"dim,birth,essential\n0,5,1\n", ":1:"},                  // no death column
      {"u,v,weight\n0,1,2\n", ":1:"},                           // not a diagram
      {"", ":"},                                                 // empty file
      {"\n\n", ":"},                                             // blank lines only
  };
  int k = 0;
  for (const Case& c : cases) {
    const auto path = dir.write("bad" + std::to_string(k++) + ".csv", c.text);
    expect_one_line_naming(input_error([&] { fio::read_diagram_csv(path); }), path, c.where);
  }
  const auto missing = dir.path("missing.csv");
  expect_one_line_naming(input_error([&] { fio::read_diagram_csv(missing); }), missing, ":");
}

TEST(EdgeListCsv, ReadsGoodFiles) {
  TempDir dir;
  const auto g = fio::read_edge_list_csv(
      dir.write("g.csv", "u,v,weight\n0,1,3.5\n7,2,0\r\n\n1000000000000,1,1e-3\n"));
  ASSERT_EQ(g.edges.size(), 3u);
  EXPECT_EQ(g.edges[0].u, 0);
  EXPECT_EQ(g.edges[0].v, 1);
  EXPECT_EQ(g.edges[0].weight, 3.5);
  EXPECT_EQ(g.edges[1].weight, 0.0);  // zero weight is allowed
  EXPECT_EQ(g.edges[2].u, 1000000000000);
  EXPECT_EQ(g.edges[2].weight, 1e-3);
  // columns by header name, extra columns ignored
  const auto h = fio::read_edge_list_csv(dir.write("h.csv", "weight,tangential,v,u\n2,9,5,4\n"));
  ASSERT_EQ(h.edges.size(), 1u);
  EXPECT_EQ(h.edges[0].u, 4);
  EXPECT_EQ(h.edges[0].v, 5);
  EXPECT_EQ(h.edges[0].weight, 2);
  // a header and no edges is an empty graph, not an error
  EXPECT_TRUE(fio::read_edge_list_csv(dir.write("e.csv", "u,v,weight\n")).edges.empty());
}

TEST(EdgeListCsv, BadInputNamesFileAndLine) {
  TempDir dir;
  struct Case {
    const char* text;
    const char* where;
  };
  const Case cases[] = {
      {"u,v,weight\n0,1,nan\n", ":2:"},
      {"u,v,weight\n0,1,1\n1,2,inf\n", ":3:"},
      {"u,v,weight\n0,1,-inf\n", ":2:"},
      {"u,v,weight\n0,1,1\n1,2,-0.5\n", ":3:"},                 // negative weight
      {"u,v,weight\n0,1,1\n\n3,3,1\n", ":4:"},                  // self-loop (blank line counted)
      {"u,v,weight\n0,1,1\n1,2,1\n0,1,2\n", ":4:"},             // duplicate
      {"u,v,weight\n0,1,1\n1,0,1\n", ":3:"},                    // duplicate, reversed
      {"u,v,weight\n-1,1,1\n", ":2:"},                          // negative id
      {"u,v,weight\n0.5,1,1\n", ":2:"},                         // non-integer id
      {"u,v,weight\n0,1\n", ":2:"},                             // missing field
      {"u,v,weight\n0,1,abc\n", ":2:"},
      {"u,weight\n0,1\n", ":1:"},                               // no v column
      {"a,b,c\n0,1,1\n", ":1:"},                                // no header
      {"", ":"},                                                 // empty file
  };
  int k = 0;
  for (const Case& c : cases) {
    const auto path = dir.write("bad" + std::to_string(k++) + ".csv", c.text);
    expect_one_line_naming(input_error([&] { fio::read_edge_list_csv(path); }), path, c.where);
  }
  // a PNG handed over as an edge list
  const std::string png("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\1\0", 20);
  const auto bin = dir.write("frame.csv", png);
  expect_one_line_naming(input_error([&] { fio::read_edge_list_csv(bin); }), bin, ":");
  const auto missing = dir.path("missing.csv");
  expect_one_line_naming(input_error([&] { fio::read_edge_list_csv(missing); }), missing, ":");
  expect_one_line_naming(input_error([&] { fio::read_edge_list_csv(dir.path("")); }), dir.path(""), ":");
}

// The duplicate check runs after parsing (a sort, not a set filled row by row): the
// message must still be that of the first bad row in file order, a duplicate at its
// second occurrence, with its exact wording.
TEST(EdgeListCsv, FirstBadRowInFileOrder) {
  using namespace std::string_literals;
  TempDir dir;
  const std::pair<std::string, std::string> cases[] = {
      {"u,v,weight\n0,1,1\n1,2,1\n1,0,3\n5,x,1\n"s, ":4: duplicate edge 0-1"},
      {"u,v,weight\n0,1,1\n5,x,1\n1,0,3\n"s, ":3: v 'x' is not a non-negative integer id"},
      {"u,v,weight\n0,1,1\n2,3,1\n3,2,1\n0,1,1\n"s, ":4: duplicate edge 2-3"},
      {"u,v,weight\n0,1,1\n2,3,1\n1,0,1\n3,2,1\n"s, ":4: duplicate edge 0-1"},
      {"u,v,weight\n0,1,1\n0,1,1\n0,1,1\n"s, ":3: duplicate edge 0-1"},
      {"u,v,weight\n0,1,1\n\n\r\n1,0,1\n3,3,1\n"s, ":5: duplicate edge 0-1"},  // blank lines count
      {"u,v,weight\n0,1,1\n1,0,1\n2,2,1\n"s, ":3: duplicate edge 0-1"},        // before a self-loop
      {"u,v,weight\n0,1,1\n1,0,1\n\0\n"s, ":3: duplicate edge 0-1"},           // before binary data
      {"u,v,weight\n0,1,1\n1,2,1\n\0\n1,0,1\n"s, ":4: binary data (not a CSV text file)"},
      {"\n\nu,v,weight\n0,1,1\n0,1,2\n"s, ":5: duplicate edge 0-1"},
      {"x,v,weight,u\n,1,1,0\n,0,1,1\n"s, ":3: duplicate edge 0-1"},
      // ids too large to pack into one sort key: the comparison-sort path
      {"u,v,weight\n9223372036854775807,0,1\n5,6,1\n0,9223372036854775807,2\n"s,
       ":4: duplicate edge 0-9223372036854775807"},
      {"u,v,weight\n4294967296,1,1\n1,4294967296,1\n"s, ":3: duplicate edge 1-4294967296"},
  };
  int k = 0;
  for (const auto& [text, where] : cases) {
    const auto path = dir.write("order" + std::to_string(k++) + ".csv", text);
    const std::string msg = input_error([&] { fio::read_edge_list_csv(path); });
    EXPECT_EQ(msg, path + where);
  }
}

// Many rows: the radix sort's passes and a duplicate far from its first occurrence, in
// rows that are not in any sorted order; the first repeat in file order wins even when
// another pair repeats with a smaller key.
TEST(EdgeListCsv, LargeFileDuplicateFoundAtItsLine) {
  TempDir dir;
  std::string text = "u,v,weight\n";
  std::vector<std::pair<long, long>> rows;
  std::uint64_t x = 12345;
  std::set<std::pair<long, long>> seen;
  while (rows.size() < 120000) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    const long u = static_cast<long>((x >> 20) % 3000000), v = static_cast<long>((x >> 42) % 3000000);
    if (u == v || !seen.insert(std::minmax(u, v)).second) continue;
    rows.emplace_back(u, v);
  }
  for (const auto& [u, v] : rows) text += std::to_string(u) + "," + std::to_string(v) + ",0.5\n";
  const auto good = dir.write("good.csv", text);
  const auto g = fio::read_edge_list_csv(good);
  ASSERT_EQ(g.edges.size(), rows.size());
  EXPECT_EQ(g.edges[123456].u, rows[123456].first);
  EXPECT_EQ(g.edges[123456].v, rows[123456].second);
  // rows[90000] repeated (reversed) as row 100001 (line 100003), rows[10] after it
  std::vector<std::pair<long, long>> bad = rows;
  bad.insert(bad.begin() + 100001, {rows[90000].second, rows[90000].first});
  bad.insert(bad.begin() + 110000, rows[10]);
  std::string t2 = "u,v,weight\n";
  for (const auto& [u, v] : bad) t2 += std::to_string(u) + "," + std::to_string(v) + ",1\n";
  const auto dup = dir.write("dup.csv", t2);
  const auto lo = std::min(rows[90000].first, rows[90000].second);
  const auto hi = std::max(rows[90000].first, rows[90000].second);
  EXPECT_EQ(input_error([&] { fio::read_edge_list_csv(dup); }),
            dup + ":100003: duplicate edge " + std::to_string(lo) + "-" + std::to_string(hi));
}

// read_file and the big-file reader read what is not a regular file (a pipe) in pieces.
TEST(EdgeListCsv, ReadsFromAPipe) {
  TempDir dir;
  const auto fifo = dir.path("edges.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string text = "u,v,weight\n";
  for (int i = 0; i < 30000; ++i) text += std::to_string(i) + "," + std::to_string(i + 1) + ",1\n";
  std::thread writer([&] { std::ofstream(fifo, std::ios::binary) << text; });
  const auto g = fio::read_edge_list_csv(fifo);
  writer.join();
  ASSERT_EQ(g.edges.size(), 30000u);
  EXPECT_EQ(g.edges.back().v, 30000);
}

// Issue 14: hostile inputs that were accepted silently or gave misleading messages.
TEST(HostileCsv, DuplicatedHeaderColumnIsRefused) {
  TempDir dir;
  const auto p = dir.write("dup.csv", "u,v,weight,weight\n0,1,1,5\n");
  const std::string msg = input_error([&] { fio::read_edge_list_csv(p); });
  expect_one_line_naming(msg, p, ":1:");
  EXPECT_NE(msg.find("column 'weight' is named twice: columns 3 and 4"), std::string::npos) << msg;
  const auto d = dir.write("dupd.csv", "dim,birth,death,death\n0,2,1,0\n");
  EXPECT_NE(input_error([&] { fio::read_diagram_csv(d); }).find("'death' is named twice"), std::string::npos);
}

TEST(HostileCsv, ByteOrderMarkIsAcceptedOnPurpose) {
  TempDir dir;
  const auto p = dir.write("bom.csv", "\xEF\xBB\xBFu,v,weight\n0,1,1.5\n");
  const auto g = fio::read_edge_list_csv(p);
  ASSERT_EQ(g.edges.size(), 1u);
  EXPECT_EQ(g.edges[0].weight, 1.5);
  const auto d = dir.write("bomd.csv", "\xEF\xBB\xBF" "dim,birth,death\n0,2,1\n");
  EXPECT_EQ(fio::read_diagram_csv(d).points.size(), 1u);
}

TEST(HostileCsv, UnderflowAndOverflowAreNamed) {
  TempDir dir;
  const auto p = dir.write("tiny.csv", "u,v,weight\n0,1,1e-400\n");
  const std::string msg = input_error([&] { fio::read_edge_list_csv(p); });
  expect_one_line_naming(msg, p, ":2:");
  EXPECT_NE(msg.find("weight '1e-400' underflows"), std::string::npos) << msg;
  const auto q = dir.write("huge.csv", "u,v,weight\n0,1,1e400\n");
  EXPECT_NE(input_error([&] { fio::read_edge_list_csv(q); }).find("overflows"), std::string::npos);
  const auto r = dir.write("nan.csv", "u,v,weight\n0,1,nan\n");
  EXPECT_NE(input_error([&] { fio::read_edge_list_csv(r); }).find("'nan' is not a finite number"), std::string::npos);
  const auto d = dir.write("d.csv", "dim,birth,death\n0,1e-999,0\n");
  EXPECT_NE(input_error([&] { fio::read_diagram_csv(d); }).find("birth '1e-999' underflows"), std::string::npos);
}

TEST(HostileCsv, HugeFieldIsQuotedCutAt80) {
  TempDir dir;
  const std::string big(1'000'000, '7');
  const auto p = dir.write("big.csv", "u,v,weight\n0,1,x" + big + "\n");
  const std::string msg = input_error([&] { fio::read_edge_list_csv(p); });
  expect_one_line_naming(msg, p, ":2:");
  EXPECT_LT(msg.size(), p.size() + 200) << msg.substr(0, 300);
  EXPECT_NE(msg.find("...' (1000001 bytes)"), std::string::npos) << msg.substr(0, 300);
  EXPECT_EQ(fio::quote("a\tb"), "'a\\tb'");
  EXPECT_EQ(fio::quote(std::string(100, 'x')), "'" + std::string(80, 'x') + "...' (100 bytes)");
  EXPECT_EQ(fio::format_number(4.319999999999999), "4.32");
}

// Issue 14.4: a CSV given through a symlink whose target is gone said "cannot open file".
TEST(DanglingSymlink, CsvInputSaysTheLinkIsDangling) {
  TempDir d;
  const std::string link = d.path("edges.csv");
  fsys::create_symlink(d.path("moved-away.csv"), link);
  EXPECT_EQ(input_error([&] { fio::read_file(link); }),
            link + ": is a dangling symbolic link (to '" + d.path("moved-away.csv") + "', which does not exist)");
  EXPECT_EQ(input_error([&] { fio::read_edge_list_csv(link); }),
            link + ": is a dangling symbolic link (to '" + d.path("moved-away.csv") + "', which does not exist)");
  EXPECT_EQ(input_error([&] { fio::read_file(d.path("absent.csv")); }), d.path("absent.csv") + ": cannot open file");
}

// The writer formats numbers with std::to_chars straight into its buffer and location
// cells as integers (LocationColumns::ints): the bytes must be those of the former
// writer, kept here as the reference (a std::string per row: fio::format_double for the
// doubles, std::to_string for the cells, through LocationColumns::cells), on random
// doubles of every kind (subnormals, -0, +-inf, 1e-300, integers, 17-digit values) and
// every row length, and every double must read back bit for bit.
TEST(DiagramCsv, WriterBytesAsTheStringWriterOnRandomDoubles) {
  std::uint64_t x = 0x9E3779B97F4A7C15ull;
  auto next = [&] {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    return x;
  };
  auto random_double = [&]() -> double {
    const std::uint64_t r = next();
    switch (r % 9) {
      case 0: {  // any bit pattern but NaN
        std::uint64_t b = next();
        double d;
        std::memcpy(&d, &b, sizeof d);
        return std::isnan(d) ? 0.5 : d;
      }
      case 1: return std::numeric_limits<double>::denorm_min() * static_cast<double>(next() % 100000);  // subnormal
      case 2: return (r & 16) ? -0.0 : 0.0;
      case 3: return (r & 16) ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
      case 4: return 1e-300 * static_cast<double>(next() % 1000);
      case 5: return static_cast<double>(static_cast<std::int64_t>(next() % 2000001) - 1000000);  // integers
      case 6: return static_cast<double>(next() >> 11) / 9007199254740992.0;  // 17-digit fractions
      case 7: return std::numeric_limits<double>::max() / static_cast<double>(1 + next() % 7);
      default: return std::ldexp(static_cast<double>(next() >> 12), static_cast<int>(next() % 200) - 100);
    }
  };
  ft::Diagram d;
  d.shape = {97, 31, 1};
  for (int i = 0; i < 20000; ++i) {
    ft::PersistencePoint p = pt(static_cast<int>(next() % 3), random_double(), random_double(), next() % 5 == 0);
    p.birth_cell = static_cast<std::int64_t>(next() % (97 * 31));
    p.death_cell = next() % 4 == 0 ? -1 : static_cast<std::int64_t>(next() % (97 * 31));
    d.points.push_back(p);
  }
  d.canonicalize();
  ft::WeightedGraph g;
  for (std::int64_t i = 0; i < 97 * 31; ++i)
    g.edges.push_back({static_cast<std::int64_t>(next() % 1000000000000), static_cast<std::int64_t>(next() % 50), 1});
  // the former writer
  auto reference = [](const ft::Diagram& dg, const fio::LocationColumns* loc) {
    std::string s = "dim,birth,death,essential";
    if (loc)
      for (const auto& h : loc->header) s += "," + h;
    s += '\n';
    std::vector<std::string> extra;
    for (const auto& p : dg.points) {
      s += std::to_string(p.dim) + ',' + fio::format_double(p.birth) + ',' + fio::format_double(p.death) +
           (p.essential ? ",1" : ",0");
      if (loc) {
        extra.clear();
        loc->cells(p, extra);
        for (const auto& e : extra) s += ',' + e;
      }
      s += '\n';
    }
    return s;
  };
  auto as_strings = [](fio::LocationColumns loc) {  // the same columns through `cells`
    auto ints = loc.ints;
    const std::size_t n = loc.header.size();
    loc.ints = nullptr;
    loc.cells = [ints, n](const ft::PersistencePoint& p, std::vector<std::string>& out) {
      std::int64_t c[fio::LocationColumns::kMaxInts];
      ints(p, c);
      for (std::size_t k = 0; k < n; ++k)
        out.push_back(c[k] == fio::LocationColumns::kEmptyCell ? std::string() : std::to_string(c[k]));
    };
    return loc;
  };
  const fio::LocationColumns grid = fio::grid_location_columns(d), graph = fio::graph_location_columns(g);
  const fio::LocationColumns grid_s = as_strings(grid), graph_s = as_strings(graph);
  for (const fio::LocationColumns* loc : {static_cast<const fio::LocationColumns*>(nullptr), &grid, &graph}) {
    const fio::LocationColumns* strings = loc == &grid ? &grid_s : loc == &graph ? &graph_s : nullptr;
    std::ostringstream os, os_strings;
    fio::write_diagram_csv(os, d, loc);
    fio::write_diagram_csv(os_strings, d, strings);
    const std::string want = reference(d, strings);
    ASSERT_EQ(os.str().size(), want.size());
    EXPECT_TRUE(os.str() == want);
    EXPECT_TRUE(os_strings.str() == want);
  }
  // a graph point's cells are its edges' ends, smaller first; an essential death is empty
  {
    ft::Diagram one;
    ft::PersistencePoint p = pt(1, 2, 0, true);
    p.birth_cell = 5;
    p.death_cell = -1;
    one.points = {p};
    ft::WeightedGraph h;
    for (std::int64_t i = 0; i < 6; ++i) h.edges.push_back({100 - i, i, 1});
    const auto loc = fio::graph_location_columns(h);
    std::ostringstream os;
    fio::write_diagram_csv(os, one, &loc);
    EXPECT_EQ(os.str(), "dim,birth,death,essential,birth_u,birth_v,death_u,death_v\n1,2,0,1,5,95,,\n");
  }
  // every double reads back exactly (the finite ones: the reader refuses inf)
  for (const auto& p : d.points)
    for (double v : {p.birth, p.death}) {
      std::string s = fio::format_double(v);
      const double back = std::strtod(s.c_str(), nullptr);
      EXPECT_TRUE(std::memcmp(&back, &v, sizeof v) == 0) << s;
    }
}

// The edge-list reader's row fast path (plain digits, from_chars) and the general path
// (split_csv_line, parse_int64, parse_double) must give the same edges: rows written
// with random spacing, tabs, '\r', '+' signs, leading zeros, 19-digit ids, -0, exponents,
// extra columns in any order and blank lines between them, read back against the values
// they were written from, bit for bit.
TEST(EdgeListCsv, EveryRowSpellingReadsAsItsValues) {
  std::uint64_t x = 0xD1B54A32D192ED03ull;
  auto next = [&] {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    return x;
  };
  TempDir dir;
  for (int file = 0; file < 40; ++file) {
    // column order: u, v, weight and 0-2 extra columns, shuffled
    std::vector<std::string> cols{"u", "v", "weight"};
    for (std::uint64_t k = next() % 3; k > 0; --k) cols.push_back("x" + std::to_string(k));
    for (std::size_t i = cols.size(); i > 1; --i) std::swap(cols[i - 1], cols[next() % i]);
    std::string text = next() % 4 == 0 ? "\xEF\xBB\xBF" : "";
    for (std::size_t i = 0; i < cols.size(); ++i) text += (i ? "," : "") + cols[i];
    text += next() % 3 == 0 ? "\r\n" : "\n";
    auto blank = [&] {
      static const char* const kBlank[] = {"", " ", "\t", " \t ", "  "};
      return std::string(kBlank[next() % 5]);
    };
    auto id_text = [&](std::int64_t v) {
      std::string s = std::to_string(v);
      switch (next() % 8) {
        case 0: return "+" + s;
        case 1: return std::string(next() % 3 + 1, '0') + s;  // leading zeros
        case 2: return std::string(20 - std::min<std::size_t>(s.size(), 19), '0') + s;  // > 18 digits
        default: return s;
      }
    };
    std::vector<ft::WeightedEdge> want;
    std::set<std::pair<std::int64_t, std::int64_t>> used;
    const int rows = 50 + static_cast<int>(next() % 400);
    while (static_cast<int>(want.size()) < rows) {
      const std::int64_t u = next() % 8 == 0 ? static_cast<std::int64_t>(next() >> 1) : static_cast<std::int64_t>(next() % 300);
      const std::int64_t v = static_cast<std::int64_t>(next() % 300);
      if (u == v || !used.insert(std::minmax(u, v)).second) continue;
      double w;
      std::string wt;
      switch (next() % 6) {
        case 0: w = -0.0, wt = next() % 2 ? "-0" : "-0.0"; break;  // read as -0, as ever
        case 1: w = static_cast<double>(next() % 1000), wt = std::to_string(static_cast<long long>(w)) + "e0"; break;
        case 2: {
          w = static_cast<double>(next() >> 11) / 9007199254740992.0;
          char b[40];
          std::snprintf(b, sizeof b, next() % 2 ? "%.17g" : "%.17E", w);
          wt = b;
          break;
        }
        case 3: w = std::numeric_limits<double>::denorm_min() * 3, wt = "1.5e-323"; break;
        case 4: w = 2.5, wt = "+2.5"; break;
        default: {
          w = static_cast<double>(next() % 100000) / 64.0;
          char b[40];
          std::snprintf(b, sizeof b, "%.17g", w);
          wt = b;
        }
      }
      if (wt == "1.5e-323") w = std::strtod(wt.c_str(), nullptr);
      want.push_back({u, v, w});
      for (std::size_t i = 0; i < cols.size(); ++i) {
        if (i) text += blank() + (next() % 7 == 0 ? "\r" : "") + ",";
        text += blank();
        if (cols[i] == "u") text += id_text(u);
        else if (cols[i] == "v") text += id_text(v);
        else if (cols[i] == "weight") text += wt;
        else text += next() % 2 ? "anything here" : "";
      }
      text += blank();
      text += next() % 3 == 0 ? "\r\n" : "\n";
      if (next() % 10 == 0) text += next() % 2 ? "\n" : "\r\n";
    }
    if (next() % 2) text.pop_back();  // no newline at the end
    if (!text.empty() && text.back() == '\r') text.pop_back();
    const auto path = dir.write("f" + std::to_string(file) + ".csv", text);
    const auto g = fio::read_edge_list_csv(path);
    ASSERT_EQ(g.edges.size(), want.size()) << path;
    for (std::size_t i = 0; i < want.size(); ++i) {
      EXPECT_EQ(g.edges[i].u, want[i].u) << path << " row " << i;
      EXPECT_EQ(g.edges[i].v, want[i].v) << path << " row " << i;
      EXPECT_TRUE(std::memcmp(&g.edges[i].weight, &want[i].weight, sizeof(double)) == 0)
          << path << " row " << i << ": " << g.edges[i].weight << " vs " << want[i].weight;
    }
  }
}

// Small ids (the counting path of the duplicate check) in a large file: the first repeat
// in file order is reported at its line, whichever pair repeats with a smaller key.
TEST(EdgeListCsv, LargeFileSmallIdsDuplicateFoundAtItsLine) {
  TempDir dir;
  std::vector<std::pair<long, long>> rows;
  std::set<std::pair<long, long>> seen;
  std::uint64_t x = 777;
  while (rows.size() < 100000) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    const long u = static_cast<long>((x >> 20) % 50000), v = static_cast<long>((x >> 42) % 50000);
    if (u == v || !seen.insert(std::minmax(u, v)).second) continue;
    rows.emplace_back(u, v);
  }
  std::vector<std::pair<long, long>> bad = rows;
  bad.insert(bad.begin() + 70001, {rows[60000].second, rows[60000].first});
  bad.insert(bad.begin() + 90000, rows[3]);
  std::string text = "u,v,weight\n";
  for (const auto& [u, v] : bad) text += std::to_string(u) + "," + std::to_string(v) + ",1\n";
  const auto dup = dir.write("dup.csv", text);
  const auto lo = std::min(rows[60000].first, rows[60000].second);
  const auto hi = std::max(rows[60000].first, rows[60000].second);
  EXPECT_EQ(input_error([&] { fio::read_edge_list_csv(dup); }),
            dup + ":70003: duplicate edge " + std::to_string(lo) + "-" + std::to_string(hi));
}
