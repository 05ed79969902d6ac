// `forcescape diagram image|graph` end to end (docs/cli.md, "The command contract"): good inputs give the
// contract's CSV, equal to GUDHI's diagram of the same data; bad inputs give a non-zero
// exit and exactly one stderr line naming the file (and the line, for CSV rows).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "forcescape/imaging/image_io.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "gudhi_oracle.hpp"

namespace fo = forcescape::oracle;
namespace ft = forcescape::topology;
namespace fsys = std::filesystem;

namespace {

struct Result {
  int exit_code = -1;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q.append("'\\''");
    else q.push_back(c);
  }
  q.push_back('\'');
  return q;
}

class Sandbox {
 public:
  Sandbox() {
    dir_ = fsys::temp_directory_path() /
           ("forcescape_cli_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fsys::create_directories(dir_);
  }
  ~Sandbox() { fsys::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
    return path(name);
  }
  // Runs forcescape with the arguments (each shell-quoted).
  Result run(const std::vector<std::string>& args) const {
    std::string cmd = quote(FORCESCAPE_EXE);
    for (const auto& a : args) {
      cmd.append(" ");
      cmd.append(quote(a));
    }
    cmd.append(" >");
    cmd.append(quote(path("stdout")));
    cmd.append(" 2>");
    cmd.append(quote(path("stderr")));
    const int status = std::system(cmd.c_str());
    Result r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(path("stdout"));
    r.err = slurp(path("stderr"));
    return r;
  }

 private:
  fsys::path dir_;
};

void expect_one_line_error(const Result& r, const std::string& file, const std::string& where = "") {
  EXPECT_NE(r.exit_code, 0);
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line expected, got:\n" << r.err;
  EXPECT_NE(r.err.find(file + where), std::string::npos)
      << "stderr should name '" << file + where << "': " << r.err;
  EXPECT_TRUE(r.out.empty()) << "nothing on stdout on error";
}

fo::Points csv_points(const Sandbox& box, const std::string& text) {
  return fo::from_diagram(forcescape::io::read_diagram_csv(box.write("parsed.csv", text)));
}

}  // namespace

TEST(CliDiagramImage, BundledFrameMatchesGudhi) {
  Sandbox box;
  const auto img = forcescape::imaging::read_grey_image(FORCESCAPE_BUNDLED_FRAME);
  ASSERT_EQ(img.width, 256);
  ASSERT_EQ(img.bits, 8);
  const std::vector<double> f(img.u8.begin(), img.u8.end());
  const std::vector<unsigned> shape{static_cast<unsigned>(img.width), static_cast<unsigned>(img.height)};

  const Result r = box.run({"diagram", "image", FORCESCAPE_BUNDLED_FRAME});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, r.out.find('\n')).substr(0, 25), "dim,birth,death,essential");
  EXPECT_EQ(fo::diff(csv_points(box, r.out), fo::cubical_top_cells(f, shape, {0, 1}, 0)), "");

  const auto out = box.path("d4.csv");
  const Result r4 = box.run({"diagram", "image", FORCESCAPE_BUNDLED_FRAME, "--connectivity", "4",
                             "--dims", "1", "--floor", "90", "--out", out});
  ASSERT_EQ(r4.exit_code, 0) << r4.err;
  EXPECT_EQ(fo::diff(csv_points(box, slurp(out)), fo::cubical_vertices(f, shape, {1}, 90)), "");
}

TEST(CliDiagramImage, SixteenBitPngMatchesGudhi) {
  Sandbox box;
  forcescape::imaging::GreyImage img;
  img.width = 37;
  img.height = 23;
  img.bits = 16;
  std::uint64_t s = 99;
  for (std::int64_t i = 0; i < img.size(); ++i) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    img.u16.push_back(static_cast<std::uint16_t>(1000 * ((s >> 33) % 4)));  // 4 levels: ties
  }
  const auto png = box.path("f16.png");
  forcescape::imaging::write_png(png, img);
  const std::vector<double> f(img.u16.begin(), img.u16.end());
  const Result r = box.run({"diagram", "image", png, "--dims", "0,1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(fo::diff(csv_points(box, r.out), fo::cubical_top_cells(f, {37, 23}, {0, 1}, 0)), "");
}

TEST(CliDiagramImage, BadFilesGiveOneLineNamingTheFile) {
  Sandbox box;
  const auto text = box.write("notes.png", "this is not an image\n");
  expect_one_line_error(box.run({"diagram", "image", text}), text);
  const auto empty = box.write("empty.png", "");
  expect_one_line_error(box.run({"diagram", "image", empty}), empty);
  const auto missing = box.path("missing.png");
  expect_one_line_error(box.run({"diagram", "image", missing}), missing);
  // a truncated PNG: the real signature and header, then nothing
  const std::string head = slurp(FORCESCAPE_BUNDLED_FRAME).substr(0, 60);
  const auto cut = box.write("cut.png", head);
  expect_one_line_error(box.run({"diagram", "image", cut}), cut);
}

TEST(CliDiagramImage, UsageErrors) {
  Sandbox box;
  const Result r = box.run({"diagram", "image", FORCESCAPE_BUNDLED_FRAME, "--connectivity", "6"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  const Result h = box.run({"diagram", "--help"});
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("diagram image"), std::string::npos);
}

TEST(CliDiagramGraph, PackingMatchesGudhi) {
  Sandbox box;
  forcescape::synthetic::PackingOptions o;
  o.n_particles = 400;
  o.seed = 5;
  o.force_levels = 6;  // ties
  for (int dim : {2, 3}) {
    const auto p = dim == 2 ? forcescape::synthetic::disk_packing_2d(o)
                            : forcescape::synthetic::sphere_packing_3d(o);
    const auto g = forcescape::synthetic::contact_graph(p);
    std::string csv = "u,v,weight\n";
    for (const auto& e : g.edges)
      csv += std::to_string(e.u + 1000) + "," + std::to_string(e.v + 1000) + "," +
             forcescape::io::format_double(e.weight) + "\n";
    const auto path = box.write("g.csv", csv);
    ft::WeightedGraph shifted = g;
    for (auto& e : shifted.edges) e.u += 1000, e.v += 1000;
    const ft::DimSet dims = dim == 2 ? ft::DimSet{0, 1} : ft::DimSet{0, 1, 2};
    const Result r = box.run({"diagram", "graph", path, "--dims", dim == 2 ? "0,1" : "0,1,2"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out.substr(0, 25), "dim,birth,death,essential");
    EXPECT_EQ(fo::diff(csv_points(box, r.out), fo::flag(shifted, dims, 0)), "") << dim << "D";
    const Result f = box.run({"diagram", "graph", path, "--dims", "1", "--floor", "2"});
    ASSERT_EQ(f.exit_code, 0) << f.err;
    EXPECT_EQ(fo::diff(csv_points(box, f.out), fo::flag(shifted, {1}, 2)), "") << dim << "D floor 2";
  }
}

TEST(CliDiagramGraph, BadEdgeListsGiveOneLineNamingFileAndLine) {
  Sandbox box;
  struct Case {
    const char* name;
    const char* text;
    const char* where;
  };
  const Case cases[] = {
      {"negative.csv", "u,v,weight\n0,1,1\n1,2,-3\n", ":3:"},
      {"nan.csv", "u,v,weight\n0,1,nan\n", ":2:"},
      {"inf.csv", "u,v,weight\n0,1,1\n2,1,inf\n", ":3:"},
      {"loop.csv", "u,v,weight\n4,4,1\n", ":2:"},
      {"dup.csv", "u,v,weight\n0,1,1\n1,0,2\n", ":3:"},
      {"header.csv", "source,target,weight\n0,1,1\n", ":1:"},
      {"empty.csv", "", ""},
  };
  for (const Case& c : cases) {
    const auto path = box.write(c.name, c.text);
    expect_one_line_error(box.run({"diagram", "graph", path}), path, c.where);
  }
  const auto missing = box.path("missing.csv");
  expect_one_line_error(box.run({"diagram", "graph", missing}), missing);
  const auto frame = std::string(FORCESCAPE_BUNDLED_FRAME);
  expect_one_line_error(box.run({"diagram", "graph", frame}), frame);
}
