// io/budget.hpp: the one memory budget (default, --memory-budget, FORCESCAPE_MEMORY_BUDGET),
// its one-line refusals, and the readers' bounds that follow from it.
#include "forcescape/io/budget.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "forcescape/io/edge_list_csv.hpp"

namespace fio = forcescape::io;

namespace {
struct BudgetReset {
  ~BudgetReset() {
    fio::set_memory_budget(0);
    ::unsetenv("FORCESCAPE_MEMORY_BUDGET");
  }
};
}  // namespace

TEST(MemoryBudget, ParsesSizes) {
  EXPECT_EQ(fio::parse_memory_size("1024"), 1024u);
  EXPECT_EQ(fio::parse_memory_size("2K"), 2048u);
  EXPECT_EQ(fio::parse_memory_size("512M"), 512u << 20);
  EXPECT_EQ(fio::parse_memory_size("2G"), std::uint64_t{2} << 30);
  EXPECT_EQ(fio::parse_memory_size("2GB"), std::uint64_t{2} << 30);
  EXPECT_EQ(fio::parse_memory_size("1.5g"), std::uint64_t{3} << 29);
  for (const char* bad : {"", "G", "-1G", "0", "abc", "1X", "nanG"}) EXPECT_THROW(fio::parse_memory_size(bad), std::invalid_argument) << bad;
  EXPECT_EQ(fio::format_bytes(5.6 * 1024 * 1024 * 1024), "5.6 GB");
  EXPECT_EQ(fio::format_bytes(812.0 * 1024 * 1024), "812 MB");
}

TEST(MemoryBudget, DefaultIsAQuarterOfTheMachineAndSettable) {
  BudgetReset reset;
  ::unsetenv("FORCESCAPE_MEMORY_BUDGET");
  EXPECT_EQ(fio::memory_budget(), fio::machine_memory_bytes() / 4);
  ::setenv("FORCESCAPE_MEMORY_BUDGET", "3G", 1);
  EXPECT_EQ(fio::memory_budget(), std::uint64_t{3} << 30);
  fio::set_memory_budget(std::uint64_t{1} << 20);  // the option wins over the environment
  EXPECT_EQ(fio::memory_budget(), std::uint64_t{1} << 20);
  fio::set_memory_budget(0);
  ::setenv("FORCESCAPE_MEMORY_BUDGET", "lots", 1);
  EXPECT_THROW(fio::memory_budget(), fio::InputError);
}

TEST(MemoryBudget, RefusalIsOneLineWithTheEstimateAndHowToRaise) {
  BudgetReset reset;
  fio::set_memory_budget(std::uint64_t{1} << 30);
  EXPECT_NO_THROW(fio::check_memory_budget("f.png", "x", 1e9));
  try {
    fio::check_memory_budget("f.png", "the cubical complex of 8192 x 8192 pixels",
                             fio::estimate_cubical_bytes(8192ull * 8192, true));
    FAIL() << "no refusal";
  } catch (const fio::BudgetError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos);
    EXPECT_EQ(m.rfind("f.png: the cubical complex of 8192 x 8192 pixels needs about ", 0), 0u) << m;
    EXPECT_NE(m.find("GB (estimate), above the memory budget of 1.0 GB; raise it with --memory-budget SIZE"),
              std::string::npos) << m;
    EXPECT_NE(m.find("FORCESCAPE_MEMORY_BUDGET=SIZE"), std::string::npos) << m;
  }
}

TEST(MemoryBudget, FlagBoundsCountTrianglesFromAbove) {
  forcescape::topology::WeightedGraph g;  // K4: 4 triangles, 1 tetrahedron
  for (int u = 0; u < 4; ++u)
    for (int v = u + 1; v < 4; ++v) g.edges.push_back({u, v, 1.0});
  const auto b = fio::flag_bounds(g);
  EXPECT_EQ(b.vertices, 4);
  EXPECT_EQ(b.edges, 6);
  EXPECT_GE(b.triangles, 4 - 1e-9);
  EXPECT_GE(b.tetrahedra, 1 - 1e-9);
  EXPECT_GT(fio::estimate_flag_bytes(b, 2), fio::estimate_flag_bytes(b, 1));
}

// A file larger than the budget is refused before it is read into memory.
TEST(MemoryBudget, WholeFileReadersRefuseAFileAboveTheBudget) {
  BudgetReset reset;
  const auto p = std::filesystem::temp_directory_path() / ("fs_budget_" + std::to_string(::getpid()) + ".csv");
  {
    std::ofstream out(p);
    out << "u,v,weight\n";
    for (int i = 0; i < 200000; ++i) out << i << ',' << i + 1 << ",1\n";
  }
  fio::set_memory_budget(std::uint64_t{1} << 20);
  try {
    fio::read_edge_list_csv(p.string());
    FAIL() << "no refusal";
  } catch (const fio::BudgetError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string() + ": reading the whole file"), std::string::npos) << e.what();
  }
  fio::set_memory_budget(0);
  EXPECT_EQ(fio::read_edge_list_csv(p.string()).edges.size(), 200000u);
  std::filesystem::remove(p);
}
