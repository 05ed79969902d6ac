// Importer behaviour on small hand-written dumps: column map, any column order, minimum
// image, swapped and doubled pairs, gzip, walls, total-force split, dynamic measures;
// and bad input: every error is one InputError naming the file and the timestep.
#include <zlib.h>

#include <cmath>
#include <random>
#include <string>

#include "dem_test_util.hpp"
#include "forcescape/dem/classical_measures.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/lammps_import.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::dem {
namespace {

using test::write_text;

std::string atoms_frame(long ts, const std::string& rows, int n, const std::string& cols = "id type x y z radius",
                        const std::string& box = "pp pp pp", const std::string& bounds = "0 10\n0 10\n0 10\n") {
  return "ITEM: TIMESTEP\n" + std::to_string(ts) + "\nITEM: NUMBER OF ATOMS\n" + std::to_string(n) +
         "\nITEM: BOX BOUNDS " + box + "\n" + bounds + "ITEM: ATOMS " + cols + " \n" + rows;
}
std::string local_frame(long ts, const std::string& rows, int n, const std::string& cols = "c_p[1] c_p[2] c_p[3] c_p[4] c_p[5] c_p[6]") {
  return "ITEM: TIMESTEP\n" + std::to_string(ts) + "\nITEM: NUMBER OF ENTRIES\n" + std::to_string(n) +
         "\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\nITEM: ENTRIES " + cols + " \n" + rows;
}

// Three spheres of radius 0.6 on the x axis: 1 at 0.5, 2 at 9.5 (periodic neighbour of 1
// at distance 1), 3 at 1.5.
const std::string kAtoms = "2 1 9.5 5 5 0.6 \n1 1 0.5 5 5 0.6 \n3 2 1.5 5 5 0.6 \n";
const std::string kMap = "id1=c_p[1],id2=c_p[2],fnx=c_p[3],fny=c_p[4],fnz=c_p[5],ft=c_p[6]";

ContactNetwork one(const std::string& a, const std::string& c, const std::string& map = kMap,
                   ImportOptions opt = {}) {
  DumpPairReader r(write_text("a.dump", a), write_text("c.dump", c), ColumnMap::parse(map), opt);
  ContactNetwork net;
  EXPECT_TRUE(r.next(net));
  return net;
}

std::string error_of(const std::string& a, const std::string& c, const std::string& map = kMap) {
  try {
    DumpPairReader r(write_text("a.dump", a), write_text("c.dump", c), ColumnMap::parse(map));
    ContactNetwork net;
    while (r.next(net)) {
    }
  } catch (const io::InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << "one line: " << m;
    return m;
  }
  return "";
}

TEST(DemImport, MinimumImageSwapAndOrder) {
  // Row "1 2": force on 1 is +x (pushed away from its periodic neighbour 2 at -x).
  // Row "3 1": listed with id1 > id2; force on 3 is +x.
  const auto net = one(atoms_frame(5, kAtoms, 3),
                       local_frame(5, "3 1 2 0 0 0.5 \n1 2 1 0 0 0.25 \n", 2));
  ASSERT_EQ(net.contacts.size(), 2u);
  EXPECT_EQ(net.dimension, 2);  // all z equal
  const Contact& a = net.contacts[0];  // 1-2
  EXPECT_EQ(a.id1, 1);
  EXPECT_EQ(a.id2, 2);
  EXPECT_NEAR(a.branch.x, 1.0, 1e-12);  // minimum image: 0.5 - 9.5 + 10
  EXPECT_EQ(a.fn.x, 1);
  EXPECT_GT(a.fn_signed, 0);
  EXPECT_NEAR(a.overlap, 0.2, 1e-12);
  const Contact& b = net.contacts[1];  // 1-3, swapped: force on 1 is -x
  EXPECT_EQ(b.id1, 1);
  EXPECT_EQ(b.id2, 3);
  EXPECT_EQ(b.fn.x, -2);
  EXPECT_NEAR(b.branch.x, -1.0, 1e-12);
  EXPECT_GT(b.fn_signed, 0);
  EXPECT_EQ(b.ft_mag, 0.5);
}

TEST(DemImport, AtomColumnsInAnyOrderAndScaled) {
  const std::string rows = "0.6 0.95 2 0.5 0.5 \n0.6 0.05 1 0.5 0.5 \n";
  const auto net = one(atoms_frame(1, rows, 2, "radius xs id ys zs"), local_frame(1, "2 1 -1 0 0 0 \n", 1));
  ASSERT_EQ(net.contacts.size(), 1u);
  EXPECT_EQ(net.dimension, 2);
  EXPECT_NEAR(net.contacts[0].branch.x, 1.0, 1e-12);
  EXPECT_EQ(net.contacts[0].fn.x, 1);  // negated with the swap
}

TEST(DemImport, PairsListedTwiceAreMergedAndCountedOnce) {
  const auto net = one(atoms_frame(1, kAtoms, 3), local_frame(1, "1 3 -2 0 0 0 \n3 1 2 0 0 0 \n1 2 1 0 0 0 \n", 3));
  EXPECT_EQ(net.contacts.size(), 2u);
  EXPECT_EQ(net.duplicate_rows, 1u);
  EXPECT_DOUBLE_EQ(static_measures(net).coordination, 4.0 / 3.0);
}

TEST(DemImport, TotalForceSplitAlongCentreLine) {
  const std::string atoms = "1 1 1 1 0 0.6 \n2 1 2 2 0 0.6 \n";
  // Total force on 1 = (-1, -3, 0): normal part along (1,1)/sqrt2 is -2 sqrt2 ... the
  // branch from 2 to 1 is (-1,-1), so F.n = (1 + 3)/sqrt2 > 0 (repulsive).
  const auto net = one(atoms_frame(1, atoms, 2), local_frame(1, "1 2 -1 -3 0 0 \n", 1),
                       "id1=c_p[1],id2=c_p[2],fx=c_p[3],fy=c_p[4],fz=c_p[5]");
  const Contact& c = net.contacts[0];
  EXPECT_NEAR(c.fn_signed, 4 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(c.fn.x, -2, 1e-12);
  EXPECT_NEAR(c.fn.y, -2, 1e-12);
  EXPECT_NEAR(c.ft.x, 1, 1e-12);
  EXPECT_NEAR(c.ft.y, -1, 1e-12);
  EXPECT_NEAR(c.ft_mag, std::sqrt(2.0), 1e-12);
}

TEST(DemImport, GzipDumpsReadLikePlain) {
  const std::string a = atoms_frame(7, kAtoms, 3), c = local_frame(7, "1 2 1 0 0 0.25 \n", 1);
  const std::string ap = test::temp_path("a.dump.gz");
  gzFile f = gzopen(ap.c_str(), "wb");
  gzwrite(f, a.data(), static_cast<unsigned>(a.size()));
  gzclose(f);
  DumpPairReader r(ap, write_text("c.dump", c), ColumnMap::parse(kMap));
  ContactNetwork net;
  ASSERT_TRUE(r.next(net));
  EXPECT_EQ(net.timestep, 7);
  EXPECT_EQ(net.contacts.size(), 1u);
  EXPECT_FALSE(r.next(net));
}

TEST(DemImport, WallsByTypeAndIdKeptApart) {
  ImportOptions opt;
  opt.walls.types = {2};
  const auto net = one(atoms_frame(1, kAtoms, 3), local_frame(1, "1 3 -2 0 0 0 \n1 2 1 0 0 0 \n", 2), kMap, opt);
  EXPECT_FALSE(net.contacts[0].wall);
  EXPECT_TRUE(net.contacts[1].wall);  // 1-3, 3 is type 2
  topology::WeightedGraph g;
  GraphViewOptions gv;
  gv.exclude_walls = true;
  graph_view(net, gv, g);
  ASSERT_EQ(g.edges.size(), 1u);
  EXPECT_EQ(g.edges[0].v, 2);
  const auto m = static_measures(net);
  EXPECT_EQ(m.n_wall_contacts, 1u);
  EXPECT_DOUBLE_EQ(m.z_grains, 3.0 / 2.0);  // (2*1 + 1) / 2 grains
  opt.walls = {};
  opt.walls.ids = {2};
  const auto net2 = one(atoms_frame(1, kAtoms, 3), local_frame(1, "1 2 1 0 0 0 \n", 1), kMap, opt);
  EXPECT_TRUE(net2.contacts[0].wall);
}

TEST(DemImport, BrokenContactsAndPercolationOfTheDifferentialNetwork) {
  // A chain 1-2-3-4 across x in a non-periodic box; frame 2 loses 3-4 and changes 1-2.
  const std::string atoms = "1 1 0.5 5 5 0.5 \n2 1 1.5 5 5 0.5 \n3 1 2.5 5 5 0.5 \n4 1 3.5 5 5 0.5 \n";
  const std::string box = "ff ff ff", bounds = "0 4\n0 10\n0 10\n";
  const std::string a = atoms_frame(1, atoms, 4, "id type x y z radius", box, bounds) +
                        atoms_frame(2, atoms, 4, "id type x y z radius", box, bounds);
  const std::string c = local_frame(1, "1 2 -1 0 0 0 \n2 3 -2 0 0 0 \n3 4 -3 0 0 0 \n", 3) +
                        local_frame(2, "1 2 -5 0 0 0 \n2 3 -2 0 0 0 \n", 2);
  DumpPairReader r(write_text("a.dump", a), write_text("c.dump", c), ColumnMap::parse(kMap));
  ContactNetwork t0, t1;
  ASSERT_TRUE(r.next(t0));
  ASSERT_TRUE(r.next(t1));
  const DynamicMeasures d = dynamic_measures(t0, t1, 1.0);
  EXPECT_DOUBLE_EQ(d.broken_ratio, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(d.mean_fn_broken, 3.0);
  // |df| = 4 (1-2), 0 (2-3), 3 (3-4): the faces (x <= 1 and x >= 3) join at 0.
  EXPECT_DOUBLE_EQ(d.percolation_lr, 0.0);
  EXPECT_TRUE(std::isnan(d.percolation_tb));
}

TEST(DemImport, VirialPressureOfTwoDisks) {
  // 2D box 10 x 10, one repulsive contact f = 2 along branch length 1: p = f l / (2 A).
  const auto net = one(atoms_frame(1, "1 1 1 5 0 0.6 \n2 1 2 5 0 0.6 \n", 2, "id type x y z radius", "ff ff pp"),
                       local_frame(1, "2 1 2 0 0 0 \n", 1));
  const auto m = static_measures(net);
  EXPECT_DOUBLE_EQ(m.pressure, 2.0 * 1.0 / (2 * 100.0));
  EXPECT_DOUBLE_EQ(m.stress[0], 2.0 / 100.0);
  EXPECT_DOUBLE_EQ(m.stress[1], 0.0);
}

// ---- bad input ---------------------------------------------------------------------

TEST(DemBadInput, TruncatedFrameNamesFileAndTimestep) {
  const std::string m = error_of(atoms_frame(12, kAtoms, 3), local_frame(12, "1 2 1 0 0 0 \n", 2));
  EXPECT_NE(m.find("c.dump"), std::string::npos) << m;
  EXPECT_NE(m.find("timestep 12"), std::string::npos) << m;
  EXPECT_NE(m.find("truncated"), std::string::npos) << m;
  // Truncation followed by the next frame's header.
  const std::string m2 = error_of(atoms_frame(12, "1 1 0.5 5 5 0.6 \n", 3) + atoms_frame(13, kAtoms, 3),
                                  local_frame(12, "", 0));
  EXPECT_NE(m2.find("a.dump"), std::string::npos) << m2;
  EXPECT_NE(m2.find("timestep 12"), std::string::npos) << m2;
  EXPECT_NE(m2.find("truncated"), std::string::npos) << m2;
}

TEST(DemBadInput, HugeDeclaredCountDoesNotAllocate) {
  const std::string m = error_of(std::string("ITEM: TIMESTEP\n3\nITEM: NUMBER OF ATOMS\n1000000000000\n"
                                     "ITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\nITEM: ATOMS id x y z\n1 0 0 0\n"),
                                 local_frame(3, "", 0));
  EXPECT_NE(m.find("timestep 3"), std::string::npos) << m;
  EXPECT_NE(m.find("1000000000000 rows declared, 1 present"), std::string::npos) << m;
}

TEST(DemBadInput, MissingColumns) {
  std::string m = error_of(atoms_frame(4, "1 0.5 5 5\n", 1, "id x y z"),
                           local_frame(4, "1 1 0 0 0 0 \n", 1), "id1=c_p[1],id2=c_p[2],fn=c_q[9]");
  EXPECT_NE(m.find("c.dump"), std::string::npos) << m;
  EXPECT_NE(m.find("timestep 4"), std::string::npos) << m;
  EXPECT_NE(m.find("c_q[9]"), std::string::npos) << m;
  m = error_of(atoms_frame(4, "1 0.5 5\n", 1, "type x y"), local_frame(4, "", 0));
  EXPECT_NE(m.find("a.dump: timestep 4: missing atom column 'id'"), std::string::npos) << m;
  m = error_of(atoms_frame(4, "1 0.5 5\n", 1, "id x y z"), local_frame(4, "", 0));
  EXPECT_NE(m.find("timestep 4"), std::string::npos) << m;
  EXPECT_NE(m.find("fields"), std::string::npos) << m;
}

TEST(DemBadInput, NaNPosition) {
  const std::string m = error_of(atoms_frame(8, "1 1 nan 5 5 0.6 \n2 1 1 5 5 0.6 \n", 2), local_frame(8, "", 0));
  EXPECT_NE(m.find("a.dump: timestep 8: atom id 1: non-finite position"), std::string::npos) << m;
}

TEST(DemBadInput, UnknownAtomIdInContact) {
  const std::string m = error_of(atoms_frame(9, kAtoms, 3), local_frame(9, "1 77 1 0 0 0 \n", 1));
  EXPECT_NE(m.find("c.dump"), std::string::npos) << m;
  EXPECT_NE(m.find("timestep 9"), std::string::npos) << m;
  EXPECT_NE(m.find("unknown atom id 77"), std::string::npos) << m;
}

TEST(DemBadInput, MismatchedTimesteps) {
  const std::string m = error_of(atoms_frame(10, kAtoms, 3), local_frame(11, "", 0));
  EXPECT_NE(m.find("timestep 11"), std::string::npos) << m;
  EXPECT_NE(m.find("mismatched timesteps"), std::string::npos) << m;
  EXPECT_NE(m.find("timestep 10"), std::string::npos) << m;
  // One file has a frame more than the other.
  const std::string m2 = error_of(atoms_frame(10, kAtoms, 3) + atoms_frame(20, kAtoms, 3), local_frame(10, "", 0));
  EXPECT_NE(m2.find("timestep 20: no contact frame"), std::string::npos) << m2;
}

TEST(DemBadInput, TriclinicBoxRejected) {
  const std::string m = error_of(atoms_frame(2, kAtoms, 3, "id type x y z radius", "xy xz yz pp pp pp",
                                             "0 10 0\n0 10 0\n0 10 0\n"),
                                 local_frame(2, "", 0));
  EXPECT_NE(m.find("timestep 2"), std::string::npos) << m;
  EXPECT_NE(m.find("triclinic"), std::string::npos) << m;
}

TEST(DemBadInput, ExponentIdsAndNotADump) {
  std::string m = error_of(atoms_frame(2, kAtoms, 3), local_frame(2, "1.23457e+06 2 1 0 0 0 \n", 1));
  EXPECT_NE(m.find("exponent form"), std::string::npos) << m;
  m = error_of("hello\n", local_frame(2, "", 0));
  EXPECT_NE(m.find("a.dump:1:"), std::string::npos) << m;
  EXPECT_THROW(ColumnMap::parse("id1=1,id2=2,fnx=3"), std::invalid_argument);
  EXPECT_THROW(ColumnMap::parse("id1=1,id2=2,fn=3,fx=4,fy=5"), std::invalid_argument);
  EXPECT_THROW(ColumnMap::parse("id1=1,id2=2,fn=3,colour=4"), std::invalid_argument);
  EXPECT_THROW(ColumnMap::parse("id1=1,fn=3"), std::invalid_argument);
}

}  // namespace
}  // namespace forcescape::dem

// ---- contacts from geometry --------------------------------------------------------
#include "forcescape/dem/contact_detection.hpp"

namespace forcescape::dem {
namespace {

TEST(DemDetect, KdTreeEqualsBruteForceWithPeriodicImages) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 10), r(0.3, 0.6);
  for (int rep = 0; rep < 5; ++rep) {
    ContactNetwork net;
    net.box.hi = {10, 10, 10};
    net.box.periodic = {true, rep % 2 == 0, true};
    for (int k = 0; k < 400; ++k) {
      Particle p;
      p.id = 1000 - k;
      p.x = {u(rng), u(rng), u(rng)};
      p.radius = r(rng);
      net.particles.push_back(p);
    }
    DetectOptions o;
    o.kn = 100;
    detect_contacts(net, o);
    std::size_t brute = 0;
    for (std::size_t i = 0; i < net.particles.size(); ++i)
      for (std::size_t j = i + 1; j < net.particles.size(); ++j) {
        const auto& a = net.particles[i];
        const auto& b = net.particles[j];
        if (norm(net.box.minimum_image(a.x - b.x)) < a.radius + b.radius) ++brute;
      }
    EXPECT_EQ(net.contacts.size(), brute) << rep;
    EXPECT_GT(brute, 50u);
    for (const auto& c : net.contacts) {
      ASSERT_LT(c.id1, c.id2);
      EXPECT_NEAR(c.fn_mag, 100 * c.overlap, 1e-12);
      EXPECT_GT(dot(c.fn, c.branch), 0);  // repulsive on id1
      EXPECT_LT(norm(c.branch), 1.2);     // minimum image
    }
  }
}

TEST(DemDetect, HertzianForceOfOnePair) {
  ContactNetwork net;
  net.box.hi = {10, 10, 10};
  Particle a, b;
  a.id = 1, b.id = 2;
  a.x = {5, 5, 5}, b.x = {5.9, 5, 5};
  a.radius = b.radius = 0.5;
  net.particles = {a, b};
  DetectOptions o;
  o.model = ForceModel::hertz;
  o.kn = 10;
  detect_contacts(net, o);
  ASSERT_EQ(net.contacts.size(), 1u);
  // x = 0.1, sqrt(d d / 2d) = sqrt(0.5): F = 10 * 0.1 * sqrt(0.5) * sqrt(0.1).
  EXPECT_NEAR(net.contacts[0].fn_signed, 1.0 * std::sqrt(0.5) * std::sqrt(0.1), 1e-12);
  EXPECT_NEAR(net.contacts[0].fn.x, -net.contacts[0].fn_signed, 1e-12);
}

}  // namespace
}  // namespace forcescape::dem

// ---- generic CSV -------------------------------------------------------------------
#include "forcescape/dem/csv_import.hpp"

namespace forcescape::dem {
namespace {

TEST(DemCsv, FramesByColumnRenamedParticleColumnsAndErrors) {
  const std::string parts = test::write_text(
      "p.csv", "step,pid,px,py,r\n0,1,0,0,0.55\n0,2,1,0,0.55\n0,3,2,0,0.55\n5,1,0,0,0.55\n5,2,1,0,0.55\n5,3,2,0,0.55\n");
  const std::string cons = test::write_text("c.csv", "step,a,b,normal\n0,1,2,3\n0,3,2,1\n5,2,1,2\n");
  CsvOptions o;
  o.frame_column = "step";
  o.particle_names = {{"id", "pid"}, {"x", "px"}, {"y", "py"}, {"radius", "r"}};
  CsvPairReader r(parts, cons, ColumnMap::parse("id1=a,id2=b,fn=normal"), o);
  ContactNetwork net;
  ASSERT_TRUE(r.next(net));
  EXPECT_EQ(net.timestep, 0);
  EXPECT_EQ(net.particles.size(), 3u);
  ASSERT_EQ(net.contacts.size(), 2u);
  EXPECT_EQ(net.contacts[1].id1, 2);  // 3-2 canonicalised
  EXPECT_NEAR(net.contacts[0].overlap, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(static_measures(net).mean_fn, 2.0);
  ASSERT_TRUE(r.next(net));
  EXPECT_EQ(net.timestep, 5);
  EXPECT_EQ(net.contacts.size(), 1u);
  EXPECT_FALSE(r.next(net));

  const std::string bad = test::write_text("c2.csv", "step,a,b,normal\n0,1,2,3\n0,1,9,1\n");
  CsvPairReader r2(parts, bad, ColumnMap::parse("id1=a,id2=b,fn=normal"), o);
  try {
    r2.next(net);
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("c2.csv:3: timestep 0: unknown atom id 9"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace forcescape::dem

namespace forcescape::dem {
namespace {

TEST(DemBadInput, TruncatedGzipStream) {
  std::string text;
  for (int f = 0; f < 50; ++f) text += atoms_frame(f, kAtoms, 3);
  const std::string ap = test::temp_path("trunc.dump.gz");
  gzFile g = gzopen(ap.c_str(), "wb");
  gzwrite(g, text.data(), static_cast<unsigned>(text.size()));
  gzclose(g);
  std::filesystem::resize_file(ap, std::filesystem::file_size(ap) / 2);
  try {
    DumpReader r(ap);
    DumpFrame f;
    while (r.next(f)) {
    }
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trunc.dump.gz: corrupt or truncated gzip stream"), std::string::npos)
        << e.what();
  }
}

// DumpFrame::values is exactly rows x columns after each frame, also when a smaller frame
// follows a larger one in the same reused DumpFrame (fuzz finding F5).
TEST(DemImport, ReusedFrameValuesHoldExactlyRowsTimesColumns) {
  const std::string text = atoms_frame(0, kAtoms, 3) + atoms_frame(1, "7 1 2 3 4 0.5\n", 1) +
                           atoms_frame(2, "", 0) + atoms_frame(3, "8 1 2 3 4 0.5 9\n", 1, "id type x y z radius vx");
  DumpReader r(write_text("shrink.dump", text));
  DumpFrame f;
  const std::size_t want_rows[] = {3, 1, 0, 1};
  const std::size_t want_cols[] = {6, 6, 6, 7};
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(r.next(f)) << k;
    EXPECT_EQ(f.rows, want_rows[k]) << k;
    EXPECT_EQ(f.ncols(), want_cols[k]) << k;
    EXPECT_EQ(f.values.size(), f.rows * f.ncols()) << k;
    if (k == 1) {
      EXPECT_EQ(f.at(0, 0), 7.0);
    }
    if (k == 3) {
      EXPECT_EQ(f.at(0, 6), 9.0);
    }
  }
  EXPECT_FALSE(r.next(f));
}

TEST(DemImport, DuplicateAtomIdIsAnError) {
  const std::string m = error_of(atoms_frame(6, "1 1 1 1 1 0.5\n1 1 2 1 1 0.5\n", 2), local_frame(6, "", 0));
  EXPECT_NE(m.find("a.dump: timestep 6: duplicate atom id 1"), std::string::npos) << m;
}

}  // namespace
}  // namespace forcescape::dem

// ---- issue 14: hostile dumps --------------------------------------------------------
#include "forcescape/io/budget.hpp"

namespace forcescape::dem {
namespace {

TEST(DemHostile, AtomIdInExponentFormIsRefused) {
  const std::string m = error_of(atoms_frame(2, "1.23457e+06 1 0.5 5 5 0.6 \n2 1 1.5 5 5 0.6 \n", 2),
                                 local_frame(2, "", 0));
  EXPECT_NE(m.find("a.dump: timestep 2"), std::string::npos) << m;
  EXPECT_NE(m.find("column 'id': id written in %g exponent form ('1.23457e+06')"), std::string::npos) << m;
}

TEST(DemHostile, NegativeAtomIdIsRefused) {
  const std::string m = error_of(atoms_frame(2, "-4 1 0.5 5 5 0.6 \n2 1 1.5 5 5 0.6 \n", 2), local_frame(2, "", 0));
  EXPECT_NE(m.find("a.dump: timestep 2"), std::string::npos) << m;
  EXPECT_NE(m.find("atom id -4 is negative"), std::string::npos) << m;
}

TEST(DemHostile, AtomTypeThatIsNoIntIsRefused) {
  // Fuzz finding F10: a type of 1e127 was cast to int (undefined behaviour).
  for (const char* type : {"1e127", "1.5", "-3e10"}) {
    const std::string m = error_of(atoms_frame(2, std::string("1 ") + type + " 0.5 5 5 0.6 \n2 1 1.5 5 5 0.6 \n", 2),
                                   local_frame(2, "", 0));
    EXPECT_NE(m.find("a.dump: timestep 2: atom id 1: atom type"), std::string::npos) << m;
    EXPECT_NE(m.find("is not an integer"), std::string::npos) << m;
  }
}

TEST(DemHostile, RepeatedTimestepInAFileIsRefused) {
  const std::string a = atoms_frame(2, kAtoms, 3) + atoms_frame(2, kAtoms, 3);
  const std::string c = local_frame(2, "", 0) + local_frame(2, "", 0);
  const std::string m = error_of(a, c);
  EXPECT_NE(m.find("a.dump:"), std::string::npos) << m;
  EXPECT_NE(m.find("timestep 2 again"), std::string::npos) << m;
  EXPECT_NE(m.find("strictly increasing"), std::string::npos) << m;
}

TEST(DemHostile, OverDeclaredFrameSaysSoNotNotANumber) {
  // c_p[1] is not asked for by this map: the next frame's 'ITEM: TIMESTEP' used to be
  // parsed from its second token ("not a number: 'TIMESTEP'").
  const std::string map = "id1=c_p[2],id2=c_p[3],fn=c_p[4]";
  const std::string c = local_frame(2, "0 1 2 1 0 0 \n", 2) + local_frame(3, "", 0);
  const std::string a = atoms_frame(2, kAtoms, 3) + atoms_frame(3, kAtoms, 3);
  const std::string m = error_of(a, c, map);
  EXPECT_NE(m.find("truncated frame: 2 rows declared, 1 present"), std::string::npos) << m;
}

// Issue 14.5: a frame header that does not parse named its line, not its frame.
TEST(DemHostile, BadFrameHeaderNamesTheFrame) {
  const std::string c = local_frame(2, "", 0) + local_frame(3, "", 0);
  EXPECT_NE(error_of(atoms_frame(2, kAtoms, 3) + "garbage\n" + atoms_frame(3, kAtoms, 3), c)
                .find("a.dump:13: frame 1 (after timestep 2): expected 'ITEM: TIMESTEP', found 'garbage'"),
            std::string::npos)
      << error_of(atoms_frame(2, kAtoms, 3) + "garbage\n" + atoms_frame(3, kAtoms, 3), c);
  const std::string m = error_of("ITEM: TIMESTEP\nsoon\n", c);
  EXPECT_NE(m.find("a.dump:2: frame 0: expected a timestep after 'ITEM: TIMESTEP'"), std::string::npos) << m;
}

// Issue 14.5: a bad CSV row named its line only; now the frame of its frame column.
TEST(DemHostile, BadCsvRowNamesItsFrame) {
  const std::string parts = test::write_text("p5.csv", "step,pid,px,py,r\n0,1,0,0,0.55\n0,2,1,0,0.55\n5,1,0,0,0.55\n5,2,1,0,0.55\n");
  for (const auto& [contacts, want] : std::vector<std::pair<std::string, std::string>>{
           {"step,a,b,normal\n0,1,2,3\n5,2,1,x\n", "c5.csv:3: frame 5: column 'normal': 'x' is not a number"},
           {"step,a,b,normal\n0,1,2,3\n5,2,1\n", "c5.csv:3: frame 5: row has 3 fields, the header names 4"},
           {"step,a,b,normal\n0,1,2,3\nz,2,1,1\n", "c5.csv:3: column 'step': 'z' is not a number"}}) {
    const std::string cons = test::write_text("c5.csv", contacts);
    CsvOptions o;
    o.frame_column = "step";
    o.particle_names = {{"id", "pid"}, {"x", "px"}, {"y", "py"}, {"radius", "r"}};
    try {
      CsvPairReader r(parts, cons, ColumnMap::parse("id1=a,id2=b,fn=normal"), o);
      ContactNetwork net;
      while (r.next(net)) {
      }
      ADD_FAILURE() << "no error for " << contacts;
    } catch (const io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
    }
  }
}

TEST(DemHostile, TabInTheHeaderIsShown) {
  const std::string m = error_of("ITEM:\tTIMESTEP\n2\n", local_frame(2, "", 0));
  EXPECT_NE(m.find("found 'ITEM:\\tTIMESTEP'"), std::string::npos) << m;
}

TEST(DemHostile, LongLineIsRefusedAtTheBudget) {
  // A gzip of spaces and no newline: ~64 MB decompressed, under a 64 MB budget (line
  // bound 1 MB). Used to grow one line buffer to the whole stream (6.3 GB for 2 MB).
  const std::string ap = test::temp_path("spaces.dump.gz");
  gzFile g = gzopen(ap.c_str(), "wb9");
  const std::string chunk(1 << 20, ' ');
  for (int i = 0; i < 64; ++i) gzwrite(g, chunk.data(), static_cast<unsigned>(chunk.size()));
  gzclose(g);
  io::set_memory_budget(std::uint64_t{64} << 20);
  try {
    DumpReader r(ap);
    DumpFrame f;
    while (r.next(f)) {
    }
    FAIL() << "no error";
  } catch (const io::BudgetError& e) {
    EXPECT_NE(std::string(e.what()).find("spaces.dump.gz:1: line longer than 1.0 MB"), std::string::npos)
        << e.what();
  }
  io::set_memory_budget(0);
}

// zlib stops at the end of the last gzip member and ignores bytes after it that are not
// another member (gzip -d warns "trailing garbage ignored" and keeps the data): accepted
// on purpose, docs/dem.md.
TEST(DemHostile, GzipTrailingGarbageIsAcceptedOnPurpose) {
  const std::string text = atoms_frame(2, kAtoms, 3);
  const std::string ap = test::temp_path("trail.dump.gz");
  gzFile g = gzopen(ap.c_str(), "wb");
  gzwrite(g, text.data(), static_cast<unsigned>(text.size()));
  gzclose(g);
  std::ofstream(ap, std::ios::app | std::ios::binary) << "garbage after the member\n";
  DumpReader r(ap);
  DumpFrame f;
  ASSERT_TRUE(r.next(f));
  EXPECT_EQ(f.rows, 3u);
  EXPECT_FALSE(r.next(f));
}

}  // namespace
}  // namespace forcescape::dem

namespace forcescape::dem {
namespace {

TEST(DemHostile, CsvSameNumberedFrameTwiceIsRefused) {
  const std::string parts = test::write_text(
      "p3.csv", "step,pid,px,py,r\n0,1,0,0,0.55\n0,2,1,0,0.55\n5,1,0,0,0.55\n5,2,1,0,0.55\n0,1,0,0,0.55\n0,2,1,0,0.55\n");
  const std::string cons = test::write_text("c3.csv", "step,a,b,normal\n0,1,2,3\n5,2,1,2\n0,1,2,3\n");
  CsvOptions o;
  o.frame_column = "step";
  o.particle_names = {{"id", "pid"}, {"x", "px"}, {"y", "py"}, {"radius", "r"}};
  CsvPairReader r(parts, cons, ColumnMap::parse("id1=a,id2=b,fn=normal"), o);
  ContactNetwork net;
  try {
    while (r.next(net)) {
    }
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("p3.csv:6: frame 0 after frame 5 (which began at line 4)"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace forcescape::dem
