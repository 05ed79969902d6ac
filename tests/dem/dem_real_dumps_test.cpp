// The real LIGGGHTS 3.8.0 and LAMMPS 29Sep2021 dumps of ../shared/data/dem: every frame
// imported, and the measures equal to the reference values computed independently from
// the raw text (*_measures_ref.csv, a separate Python script), and the pressure equal to
// the engine's own thermo output. Skips visibly when the data are absent.
#include <cmath>
#include <string>

#include "dem_test_util.hpp"
#include "forcescape/dem/classical_measures.hpp"
#include "forcescape/dem/lammps_import.hpp"

namespace forcescape::dem {
namespace {

using test::read_csv;
using test::shared_dem;

struct Dataset {
  std::string name, map;
  double mu;
  std::vector<int> wall_types;
};

const Dataset kA01{"A_mu0p1", "id1=1,id2=2,fnx=7,fny=8,fnz=9,ftx=10,fty=11,ftz=12,overlap=14", 0.1, {}};
const Dataset kA0{"A_mu0",
                  "id1=c_pgl[7],id2=c_pgl[8],fnx=c_pgl[13],fny=c_pgl[14],fnz=c_pgl[15],"
                  "ftx=c_pgl[16],fty=c_pgl[17],ftz=c_pgl[18],overlap=c_pgl[20]",
                  0, {}};
const Dataset kB{"B_shear", "id1=2,id2=3,fn=5,fnx=6,fny=7,fnz=8,ftx=9,fty=10,ftz=11,ft=12", 0.5, {3, 4}};

std::vector<ContactNetwork> load(const Dataset& d, const std::string& contacts_suffix = "_contacts.dump") {
  ImportOptions opt;
  opt.walls.types = d.wall_types;
  const std::string dir = shared_dem() + "/" + d.name + "/" + d.name;
  DumpPairReader r(dir + "_particles.dump", dir + contacts_suffix, ColumnMap::parse(d.map), opt);
  std::vector<ContactNetwork> out;
  ContactNetwork net;
  while (r.next(net)) out.push_back(net);
  return out;
}

double num(const std::string& s) { return s.empty() ? std::nan("") : std::stod(s); }

// The reference has 9 significant digits.
void expect_rel(double got, const std::string& ref, double tol, const std::string& what) {
  const double want = num(ref);
  if (std::isnan(want)) {
    EXPECT_TRUE(std::isnan(got)) << what << ": got " << got << ", reference empty";
    return;
  }
  EXPECT_NEAR(got, want, tol * std::max(1e-300, std::fabs(want))) << what;
}

void check_against_reference(const Dataset& d) {
  const auto nets = load(d);
  const auto ref = read_csv(shared_dem() + "/" + d.name + "/" + d.name + "_measures_ref.csv");
  ASSERT_EQ(nets.size(), ref.size()) << d.name << ": every frame imported";
  MeasureOptions mo;
  mo.mu = d.mu;
  for (std::size_t k = 0; k < nets.size(); ++k) {
    const auto& net = nets[k];
    const auto& r = ref[k];
    const std::string at = d.name + " timestep " + std::to_string(net.timestep);
    ASSERT_EQ(std::to_string(net.timestep), r.at("timestep"));
    const StaticMeasures m = static_measures(net, mo);
    EXPECT_EQ(std::to_string(m.n_particles), r.at("n_particles")) << at;
    EXPECT_EQ(std::to_string(m.n_contacts), r.at("n_contacts")) << at;
    EXPECT_EQ(net.duplicate_rows, 0u) << at;
    expect_rel(m.mean_fn, r.at("mean_fn"), 1e-8, at + " mean_fn");
    expect_rel(m.mean_ft, r.at("mean_ft"), 1e-8, at + " mean_ft");
    expect_rel(m.mean_ft_over_fn, r.at("mean_ft_over_fn"), 1e-8, at + " mean_ft_over_fn");
    expect_rel(m.coordination, r.at("coordination"), 1e-8, at + " coordination");
    EXPECT_EQ(std::to_string(m.n_tensile), r.at("n_tensile")) << at;
    if (d.mu > 0) {
      expect_rel(m.sliding_fraction, r.at("sliding_fraction"), 1e-8, at + " sliding");
    } else {
      EXPECT_TRUE(std::isnan(m.sliding_fraction)) << at << ": sliding undefined at mu = 0";
    }
    EXPECT_EQ(std::to_string(count_rattlers(net, 2)), r.at("n_rattlers_lt2")) << at;
    EXPECT_EQ(std::to_string(count_rattlers(net, 4)), r.at("n_rattlers_lt4")) << at;
    if (k + 1 < nets.size()) {
      const DynamicMeasures dm = dynamic_measures(net, nets[k + 1]);
      expect_rel(dm.broken_ratio, r.at("broken_ratio"), 1e-8, at + " broken_ratio");
      expect_rel(dm.mean_fn_broken, r.at("mean_fn_broken"), 1e-8, at + " mean_fn_broken");
    } else {
      EXPECT_EQ(r.at("broken_ratio"), "") << at;
    }
    if (r.count("p_love")) expect_rel(m.pressure, r.at("p_love"), 2e-6, at + " pressure");
    if (r.count("n_wall_contacts")) {
      EXPECT_EQ(std::to_string(m.n_wall_contacts), r.at("n_wall_contacts")) << at;
      expect_rel(m.z_grains, r.at("z_grains"), 1e-8, at + " z_grains");
    }
  }
}

TEST(RealDumps, LiggghtsMu01MatchesReference) {
  FORCESCAPE_REQUIRE_SHARED();
  check_against_reference(kA01);
}

TEST(RealDumps, LiggghtsMu0WithEmptyFrameMatchesReference) {
  FORCESCAPE_REQUIRE_SHARED();
  check_against_reference(kA0);
}

TEST(RealDumps, LammpsShearWithWallsMatchesReference) {
  FORCESCAPE_REQUIRE_SHARED();
  check_against_reference(kB);
}

// The 20-column full file holds exactly the rows of the main file at its steps; matched
// against the every-frame particle file by skipping unmatched frames.
TEST(RealDumps, FullContactFileAgreesWithMainFile) {
  FORCESCAPE_REQUIRE_SHARED();
  const std::string dir = shared_dem() + "/A_mu0p1/A_mu0p1";
  ImportOptions opt;
  opt.skip_unmatched = true;
  DumpPairReader full(dir + "_particles.dump", dir + "_contacts_full.dump",
                      ColumnMap::parse("id1=7,id2=8,fnx=13,fny=14,fnz=15,ftx=16,fty=17,ftz=18,overlap=20"), opt);
  const auto main = load(kA01);
  ContactNetwork net;
  int matched = 0;
  while (full.next(net)) {
    for (const auto& m : main) {
      if (m.timestep != net.timestep) continue;
      ++matched;
      ASSERT_EQ(m.contacts.size(), net.contacts.size());
      for (std::size_t c = 0; c < m.contacts.size(); ++c) {
        EXPECT_EQ(m.contacts[c].id1, net.contacts[c].id1);
        EXPECT_EQ(m.contacts[c].fn, net.contacts[c].fn);
      }
    }
  }
  EXPECT_EQ(matched, 2);
}

// Total force only (LIGGGHTS default 25 columns): split along the centre line.
// n_contacts against the thermo's own contact count, pressure (virial + kinetic)
// against the thermo pressure (compute stress/atom), and the split itself against the
// vector-level identity F = Fn + Ft with Fn parallel to the branch vector.
TEST(RealDumps, DefaultColumnsTotalForceSplitAndThermoPressure) {
  FORCESCAPE_REQUIRE_SHARED();
  const std::string dir = shared_dem() + "/A_defcols/A_defcols";
  DumpPairReader r(dir + "_particles.dump", dir + "_contacts.dump",
                   ColumnMap::parse("id1=13,id2=14,fx=16,fy=17,fz=18"));
  std::ifstream tf(dir + "_thermo.txt");
  std::map<long long, std::vector<double>> rows;
  std::string line;
  while (std::getline(tf, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::vector<double> v;
    double x;
    while (ss >> x) v.push_back(x);
    rows[static_cast<long long>(v[0])] = v;
  }
  ContactNetwork net;
  MeasureOptions mo;
  mo.density = 2500;
  int frames = 0;
  while (r.next(net)) {
    ++frames;
    const auto& t = rows.at(net.timestep);
    const StaticMeasures m = static_measures(net, mo);
    EXPECT_NEAR(static_cast<double>(m.n_contacts), t[16], 1);
    const double p = m.pressure + m.pressure_kinetic;
    EXPECT_NEAR(p, t[9], 2e-3 * t[9]) << "timestep " << net.timestep;
    EXPECT_NEAR(m.ke_trans, t[7], 1e-4 * t[7]);
    EXPECT_NEAR(m.volume_fraction, t[6], 1e-4);
    for (const auto& c : net.contacts) {
      const double bl = norm(c.branch);
      EXPECT_NEAR(norm(cross(c.fn, c.branch)), 0, 1e-9 * (c.fn_mag * bl + 1e-30));
      EXPECT_NEAR(dot(c.ft, c.branch), 0, 1e-9 * (c.ft_mag * bl + 1e-30));
    }
  }
  EXPECT_EQ(frames, 2);
}

TEST(RealDumps, LiggghtsPressureMatchesThermo) {
  FORCESCAPE_REQUIRE_SHARED();
  const auto nets = load(kA01);
  std::ifstream tf(shared_dem() + "/A_mu0p1/A_mu0p1_thermo.txt");
  std::map<long long, std::vector<double>> rows;
  std::string line;
  while (std::getline(tf, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::vector<double> v;
    double x;
    while (ss >> x) v.push_back(x);
    rows[static_cast<long long>(v[0])] = v;
  }
  MeasureOptions mo;
  mo.density = 2500;
  int compared = 0;
  for (const auto& net : nets) {
    auto it = rows.find(net.timestep);
    if (it == rows.end()) continue;  // 160000 precedes the thermo rows (README gotcha 9)
    const StaticMeasures m = static_measures(net, mo);
    const double p = m.pressure + m.pressure_kinetic;
    // Dilute frames (p < 1 Pa, a handful of contacts) are dominated by the kinetic part,
    // whose stress/atom form differs slightly; compare the contact-dominated ones.
    if (it->second[9] < 1) continue;
    EXPECT_NEAR(p, it->second[9], 2e-3 * it->second[9]) << "timestep " << net.timestep;
    EXPECT_NEAR(m.stress[0], it->second[10], 5e-3 * it->second[9]);
    // compute contact/atom (thermo) and pair/gran/local (dump) may disagree on a pair
    // exactly at touching; the reference counts are the dump rows.
    EXPECT_NEAR(static_cast<double>(m.n_contacts), it->second[16], 1);
    ++compared;
  }
  EXPECT_GE(compared, 5);
}

// Gotcha 3: rows list id1 > id2 in 60 % of A rows; stored pairs are canonical and the
// vectors (which act on the first-listed particle) negated with them, so Fn on id1
// always points from id2 to id1 for a repulsive contact.
TEST(RealDumps, PairsCanonicalAndVectorsOnId1) {
  FORCESCAPE_REQUIRE_SHARED();
  for (const auto& net : load(kB)) {
    for (std::size_t c = 0; c < net.contacts.size(); ++c) {
      const Contact& k = net.contacts[c];
      ASSERT_LT(k.id1, k.id2);
      if (c) {
        ASSERT_TRUE(pair_less(net.contacts[c - 1], k));
      }
      EXPECT_EQ(dot(k.fn, k.branch) >= 0, k.fn_signed >= 0) << k.id1 << "-" << k.id2;
      // LAMMPS dist = |branch| under the minimum image in x (periodic), y fixed.
      EXPECT_LT(norm(k.branch), 1.3);
    }
  }
}

}  // namespace
}  // namespace forcescape::dem

#include "forcescape/dem/graph_view.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "forcescape/topology/measures.hpp"

namespace forcescape::dem {
namespace {

// Regional variants: slabs partition the particles and the contacts; one slab is the
// whole frame (the same counts, mean force and total persistence).
TEST(RealDumps, SlabsPartitionTheFrame) {
  FORCESCAPE_REQUIRE_SHARED();
  for (const auto& net : load(kB)) {
    for (int axis : {0, 1}) {
      const SlabMeasures s = slab_measures(net, axis, 5);
      std::size_t np = 0, nc = 0;
      for (int k = 0; k < 5; ++k) np += s.n_particles[static_cast<std::size_t>(k)], nc += s.n_contacts[static_cast<std::size_t>(k)];
      EXPECT_EQ(np, net.particles.size());
      EXPECT_EQ(nc, net.contacts.size());
    }
    const SlabMeasures one = slab_measures(net, 1, 1);
    EXPECT_NEAR(one.mean_fn[0], static_measures(net).mean_fn, 1e-12 * one.mean_fn[0]);
    topology::WeightedGraph all, sub;
    graph_view(net, {}, all);
    graph_view(net, {}, one.contacts[0], sub);
    const auto da = topology::flag_persistence(all), ds = topology::flag_persistence(sub);
    EXPECT_EQ(topology::total_persistence(da, 1), topology::total_persistence(ds, 1));
  }
}

}  // namespace
}  // namespace forcescape::dem

#include "forcescape/dem/contact_detection.hpp"

namespace forcescape::dem {
namespace {

// Contacts from geometry on the real periodic LIGGGHTS frames (21 % of the contacts
// cross the boundary) against the engine's own contact list: the same pairs, except
// those whose overlap is within the %g position precision (README gotcha 6: up to
// 1e-7 m); the detected overlap equals the dumped delta to that precision.
TEST(RealDumps, DetectedContactsEqualTheEnginesOnPeriodicFrames) {
  FORCESCAPE_REQUIRE_SHARED();
  int frames = 0;
  for (const auto& dumped : load(kA01)) {
    ContactNetwork det = dumped;
    detect_contacts(det);
    std::size_t ia = 0, ib = 0, both = 0;
    const auto& a = dumped.contacts;
    const auto& b = det.contacts;
    while (ia < a.size() || ib < b.size()) {
      if (ib == b.size() || (ia < a.size() && pair_less(a[ia], b[ib]))) {
        EXPECT_LT(a[ia].overlap, 2e-7) << "missed contact " << a[ia].id1 << "-" << a[ia].id2;
        ++ia;
      } else if (ia == a.size() || pair_less(b[ib], a[ia])) {
        EXPECT_LT(b[ib].overlap, 2e-7) << "extra contact " << b[ib].id1 << "-" << b[ib].id2;
        ++ib;
      } else {
        EXPECT_NEAR(a[ia].overlap, b[ib].overlap, 2e-7);
        EXPECT_NEAR(norm(a[ia].branch - b[ib].branch), 0, 1e-12);
        ++both, ++ia, ++ib;
      }
    }
    // Every contact with an overlap beyond the precision is found (checked above).
    EXPECT_GT(both, 0u) << dumped.timestep;
    ++frames;
  }
  EXPECT_EQ(frames, 8);
}

}  // namespace
}  // namespace forcescape::dem

namespace forcescape::dem {
namespace {

// The differential network of the sheared layer spans bottom to top wall (y, fixed
// boundaries, box much taller than the packing) and the periodic x direction without
// using boundary-crossing contacts; the threshold is one of the |dfn| values, at most
// the largest.
TEST(RealDumps, DifferentialNetworkPercolatesBetweenTheWalls) {
  FORCESCAPE_REQUIRE_SHARED();
  const auto nets = load(kB);
  for (std::size_t k = 0; k + 1 < nets.size(); ++k) {
    const DynamicMeasures d = dynamic_measures(nets[k], nets[k + 1]);
    EXPECT_TRUE(std::isfinite(d.percolation_tb)) << nets[k].timestep;
    EXPECT_GE(d.percolation_tb, 0);
    double maxd = 0;
    for (const auto& c : nets[k].contacts) maxd = std::max(maxd, c.fn_mag);
    for (const auto& c : nets[k + 1].contacts) maxd = std::max(maxd, c.fn_mag);
    EXPECT_LE(d.percolation_tb, 2 * maxd);
  }
}

}  // namespace
}  // namespace forcescape::dem
