// Invariance of the import under what the engines change from frame to frame (README
// gotchas 3 and 7): row order of atoms and contacts, and which id of a pair is listed
// first (the vectors then act on the other particle, so they are negated). The real
// B_shear dump is rewritten that way; networks, measures and diagrams must be identical.
#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>

#include "dem_test_util.hpp"
#include "forcescape/dem/classical_measures.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/lammps_import.hpp"
#include "forcescape/topology/flag_persistence.hpp"

namespace forcescape::dem {
namespace {

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> out;
  std::string l;
  while (std::getline(f, l)) out.push_back(l);
  return out;
}

std::string negate(const std::string& t) { return t[0] == '-' ? t.substr(1) : "-" + t; }

// Rewrites every frame: rows shuffled; in contact rows, with probability 1/2, ids
// (columns 2, 3) swapped and the vector columns (6..11) negated.
std::string rewrite(const std::vector<std::string>& in, bool contacts, std::mt19937_64& rng) {
  std::string out;
  std::size_t i = 0;
  while (i < in.size()) {
    const std::size_t n = std::stoul(in[i + 3]);
    for (std::size_t k = 0; k < 9; ++k) out += in[i + k] + "\n";
    std::vector<std::string> rows(in.begin() + static_cast<std::ptrdiff_t>(i + 9),
                                  in.begin() + static_cast<std::ptrdiff_t>(i + 9 + n));
    std::shuffle(rows.begin(), rows.end(), rng);
    for (auto& r : rows) {
      if (contacts && (rng() & 1)) {
        std::stringstream ss(r);
        std::vector<std::string> t;
        std::string x;
        while (ss >> x) t.push_back(x);
        std::swap(t[1], t[2]);
        for (std::size_t c = 5; c <= 10; ++c) t[c] = negate(t[c]);
        r.clear();
        for (const auto& s : t) r += s + " ";
      }
      out += r + "\n";
    }
    i += 9 + n;
  }
  return out;
}

TEST(DemInvariance, RowOrderAndPairOrientationDoNotMatter) {
  FORCESCAPE_REQUIRE_SHARED();
  const std::string base = test::shared_dem() + "/B_shear/B_shear";
  const std::string map = "id1=2,id2=3,fn=5,fnx=6,fny=7,fnz=8,ftx=9,fty=10,ftz=11,ft=12";
  std::mt19937_64 rng(5);
  const std::string a2 = test::write_text("inv_a.dump", rewrite(lines_of(base + "_particles.dump"), false, rng));
  const std::string c2 = test::write_text("inv_c.dump", rewrite(lines_of(base + "_contacts.dump"), true, rng));
  ImportOptions opt;
  opt.walls.types = {3, 4};
  DumpPairReader r1(base + "_particles.dump", base + "_contacts.dump", ColumnMap::parse(map), opt);
  DumpPairReader r2(a2, c2, ColumnMap::parse(map), opt);
  ContactNetwork n1, n2;
  int frames = 0;
  topology::WeightedGraph g1, g2;
  while (r1.next(n1)) {
    ASSERT_TRUE(r2.next(n2));
    ++frames;
    ASSERT_EQ(n1.contacts.size(), n2.contacts.size());
    for (std::size_t k = 0; k < n1.contacts.size(); ++k) {
      const Contact &a = n1.contacts[k], &b = n2.contacts[k];
      ASSERT_EQ(a.id1, b.id1);
      ASSERT_EQ(a.id2, b.id2);
      EXPECT_EQ(a.fn, b.fn);
      EXPECT_EQ(a.ft, b.ft);
      EXPECT_EQ(a.branch, b.branch);
      EXPECT_EQ(a.fn_mag, b.fn_mag);
    }
    const auto m1 = static_measures(n1, {.mu = 0.5}), m2 = static_measures(n2, {.mu = 0.5});
    EXPECT_EQ(m1.mean_fn, m2.mean_fn);
    EXPECT_EQ(m1.pressure, m2.pressure);
    EXPECT_EQ(m1.stress, m2.stress);
    EXPECT_EQ(m1.z_grains, m2.z_grains);
    EXPECT_EQ(m1.ke_trans, m2.ke_trans);
    EXPECT_EQ(m1.ke_rot, m2.ke_rot);
    EXPECT_EQ(m1.volume_fraction, m2.volume_fraction);
    EXPECT_EQ(m1.speed_std, m2.speed_std);
    graph_view(n1, {}, g1);
    graph_view(n2, {}, g2);
    auto d1 = topology::flag_persistence(g1), d2 = topology::flag_persistence(g2);
    d1.canonicalize();
    d2.canonicalize();
    EXPECT_EQ(d1.points, d2.points);
  }
  EXPECT_FALSE(r2.next(n2));
  EXPECT_EQ(frames, 8);
}

}  // namespace
}  // namespace forcescape::dem
