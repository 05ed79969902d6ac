// PeGS2 force solutions (../shared/data/photoelastic/pegs2_step09/pegs2_solution_luedkej):
// 4 frames of 29 disks; every disk-disk contact is listed once from each side with two
// different estimates (merged by the mean), wall contacts have id2 = -1. Counts per
// frame were taken from the raw text with awk (distinct pairs, wall rows).
#include <algorithm>
#include <cmath>

#include "dem_test_util.hpp"  // also tests/support/require.hpp
#include "forcescape/dem/classical_measures.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/pegs2_import.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::dem {
namespace {

std::string pegs2_dir() {
  return std::string(FORCESCAPE_SHARED_DATA) + "/photoelastic/pegs2_step09/pegs2_solution_luedkej";
}

TEST(Pegs2, FramesPairsAndWalls) {
  if (!std::filesystem::exists(pegs2_dir() + "/Adjacency_list.txt"))
    FORCESCAPE_MISSING_DATA() << "PeGS2 sample not found at " << pegs2_dir();
  const auto nets = read_pegs2(pegs2_dir() + "/particle_positions.txt", pegs2_dir() + "/Adjacency_list.txt");
  ASSERT_EQ(nets.size(), 4u);
  const std::size_t pairs[4] = {25, 26, 23, 25}, walls[4] = {8, 8, 9, 9};
  for (std::size_t f = 0; f < 4; ++f) {
    const auto& net = nets[f];
    EXPECT_EQ(net.timestep, static_cast<std::int64_t>(f + 1));
    EXPECT_EQ(net.particles.size(), 29u);
    EXPECT_EQ(net.contacts.size(), pairs[f] + walls[f]);
    EXPECT_EQ(net.duplicate_rows, pairs[f]);
    const auto m = static_measures(net);
    EXPECT_EQ(m.n_wall_contacts, walls[f]);
    topology::WeightedGraph g;
    graph_view(net, {}, g);
    EXPECT_EQ(g.edges.size(), pairs[f]);  // walls are never edges
  }
  // Frame 1, pair 2-13: rows "1,13,2,-0.00927027388045629,-0.00435536095602562" and
  // "1,2,13,0.0015810538775947,0.0205484542779532".
  const auto& c = *std::find_if(nets[0].contacts.begin(), nets[0].contacts.end(),
                                [](const Contact& k) { return k.id1 == 2 && k.id2 == 13; });
  EXPECT_DOUBLE_EQ(c.fn_signed, 0.5 * (-0.00435536095602562 + 0.0205484542779532));
  EXPECT_DOUBLE_EQ(c.ft_mag, 0.5 * (0.00927027388045629 + 0.0015810538775947));
}

// The error of reading these two files' texts (written as pos.txt and adj.txt), or
// "<no error>".
std::string pegs2_error(const std::string& pos, const std::string& adj) {
  try {
    read_pegs2(test::write_text("pos.txt", pos), test::write_text("adj.txt", adj));
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(Pegs2, UnknownParticleIsAnError) {
  const std::string e = pegs2_error("1,1,0,0,5,0\n1,2,9,0,5,0\n", "1,1,2,0.1,1.0\n1,1,3,0.1,1.0\n");
  EXPECT_NE(e.find("adj.txt:2: frame 1: unknown particle id 3"), std::string::npos) << e;
}

// Two disks of one frame with one id: a contact could not say which one it touches (the
// lookup took the first, silently). Refused at the second one's line; the same id in
// another frame is fine.
TEST(Pegs2, DuplicateParticleIdInAFrameIsAnError) {
  const std::string e = pegs2_error("1,1,0,0,5,0\n1,2,9,0,5,0\n2,1,0,0,5,0\n1,1,20,0,5,0\n", "1,1,2,0.1,1.0\n");
  EXPECT_NE(e.find("pos.txt:4: frame 1: particle id 1 again"), std::string::npos) << e;
}

// Issue 14.5: a non-positive radius and a self-contact named their line, not the frame.
TEST(Pegs2, BadRowsNameTheFrame) {
  const auto error = pegs2_error;
  EXPECT_NE(error("1,1,0,0,5,0\n3,2,9,0,0,0\n", "1,1,2,0.1,1.0\n").find("pos.txt:2: frame 3: particle id 2: radius must be > 0"),
            std::string::npos) << error("1,1,0,0,5,0\n3,2,9,0,0,0\n", "1,1,2,0.1,1.0\n");
  EXPECT_NE(error("4,1,0,0,5,0\n4,2,9,0,5,0\n", "4,1,2,0.1,1.0\n4,2,2,0.1,1.0\n").find("adj.txt:2: frame 4: self-contact of particle id 2"),
            std::string::npos);
  EXPECT_NE(error("4,1,0,0,5,0\n4,2,9,0,5,0\n", "4,1,2,0.1,1.0\n4,2,1,x,1.0\n").find("adj.txt:2: frame 4: field 4 is not a finite number"),
            std::string::npos);
  EXPECT_NE(error("4,1,0,0,5,0\n4,2,9,0,5\n", "4,1,2,0.1,1.0\n").find("pos.txt:2: frame 4: expected 6 fields, found 5"),
            std::string::npos);
}

}  // namespace
}  // namespace forcescape::dem
