// Benchmark of the DEM front end: frames/s for parse + network + static measures +
// flag persistence in dims 0 and 1, single-threaded, on text dumps in the LAMMPS
// `dump custom` / `dump local` formats (the B_shear layout, %.6g numbers as the engines
// print them) written from synthetic bidisperse packings: 2,500 disks (2D) and 5,000
// spheres (3D). Prints the time of each stage, so the parse's share is named.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "forcescape/dem/classical_measures.hpp"
#include "forcescape/dem/dump_reader.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/lammps_import.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "../common/measure.hpp"

namespace fs = forcescape;
namespace fb = forcescape::bench;

namespace {

// Thread CPU time (fb::thread_cpu_seconds): the machine this runs on is shared (other
// builds on the same cores), so wall time measures the neighbours too. Wall time is
// printed alongside.

// Writes `frames` frames; frame k is packing (k % distinct) so every frame is parsed
// and analysed in full, without making the benchmark's set-up dominate.
void write_dumps(int dim, std::int64_t n, int frames, const std::string& atoms, const std::string& contacts) {
  std::FILE* fa = std::fopen(atoms.c_str(), "wb");
  std::FILE* fc = std::fopen(contacts.c_str(), "wb");
  const int distinct = 4;
  std::vector<fs::synthetic::Packing> packs;
  for (int s = 0; s < distinct; ++s) {
    fs::synthetic::PackingOptions o;
    o.n_particles = n;
    o.seed = static_cast<std::uint64_t>(100 + s);
    packs.push_back(dim == 2 ? fs::synthetic::disk_packing_2d(o) : fs::synthetic::sphere_packing_3d(o));
  }
  for (int f = 0; f < frames; ++f) {
    const auto& p = packs[static_cast<std::size_t>(f % distinct)];
    const long ts = 1000L * f;
    const char* bb = dim == 2 ? "pp ff pp" : "pp pp pp";
    std::fprintf(fa, "ITEM: TIMESTEP\n%ld\nITEM: NUMBER OF ATOMS\n%zu\nITEM: BOX BOUNDS %s\n", ts,
                 p.particles.size(), bb);
    for (int k = 0; k < 3; ++k) std::fprintf(fa, "%-1.16e %-1.16e\n", 0.0, k < dim ? p.box[k] : 1.0);
    std::fprintf(fa, "ITEM: ATOMS id type x y z vx vy vz radius omegaz fx fy\n");
    for (std::size_t i = 0; i < p.particles.size(); ++i) {
      const auto& q = p.particles[i];
      std::fprintf(fa, "%zu %d %g %g %g %g %g 0 %g %g 0 0\n", i + 1, q.radius > 0.6 ? 2 : 1, q.x, q.y, q.z,
                   1e-3 * q.y, -1e-3 * q.x, q.radius, 1e-2 * q.x);
    }
    std::fprintf(fc, "ITEM: TIMESTEP\n%ld\nITEM: NUMBER OF ENTRIES\n%zu\nITEM: BOX BOUNDS %s\n", ts,
                 p.contacts.size(), bb);
    for (int k = 0; k < 3; ++k) std::fprintf(fc, "%-1.16e %-1.16e\n", 0.0, k < dim ? p.box[k] : 1.0);
    std::fprintf(fc, "ITEM: ENTRIES index c_cpa[1] c_cpa[2] c_cpl[1] c_cpl[2] c_cpl[3] c_cpl[4] c_cpl[5] "
                     "c_cpl[6] c_cpl[7] c_cpl[8] c_cpl[9] \n");
    std::size_t row = 0;
    for (const auto& c : p.contacts) {
      const auto& a = p.particles[static_cast<std::size_t>(c.i)];
      const auto& b = p.particles[static_cast<std::size_t>(c.j)];
      const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
      const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double fp = c.force / d, ft = 0.2 * c.force;
      std::fprintf(fc, "%zu %lld %lld %g %g %g %g %g %g %g -0 %g \n", ++row, static_cast<long long>(c.i + 1),
                   static_cast<long long>(c.j + 1), d, c.force, dx * fp, dy * fp, dz * fp, -dy / d * ft,
                   dx / d * ft, ft);
    }
  }
  std::fclose(fa);
  std::fclose(fc);
}

void run(const char* label, int dim, std::int64_t n, int frames, const std::string& dir, int repeats) {
  const std::string atoms = dir + "/bench_" + std::to_string(dim) + "d_particles.dump";
  const std::string contacts = dir + "/bench_" + std::to_string(dim) + "d_contacts.dump";
  write_dumps(dim, n, frames, atoms, contacts);
  const auto map = fs::dem::ColumnMap::parse("id1=2,id2=3,fn=5,fnx=6,fny=7,fnz=8,ftx=9,fty=10,ftz=11,ft=12");
  double bytes = static_cast<double>(std::filesystem::file_size(atoms) + std::filesystem::file_size(contacts));

  // The per-frame pipeline, each stage timed in the same pass: parse (DumpReader, the
  // columns the importer asks for), network (build_network), static measures, graph
  // view, persistence. This is what DumpPairReader::next + the CLI do per frame. Best of
  // `repeats` passes: the machine is shared, the minimum is the least disturbed one.
  auto atom_cols = [](const std::vector<std::string>& c) {
    std::vector<bool> m(c.size(), false);
    for (std::size_t k = 0; k < c.size(); ++k)
      m[k] = c[k] == "id" || c[k] == "type" || c[k] == "x" || c[k] == "y" || c[k] == "z" || c[k] == "vx" ||
             c[k] == "vy" || c[k] == "vz" || c[k] == "radius" || c[k] == "omegaz";
    return m;
  };
  auto contact_cols = [&map](const std::vector<std::string>& c) {
    std::vector<bool> m(c.size(), false);
    for (int k : map.resolve(c))
      if (k >= 0) m[static_cast<std::size_t>(k)] = true;
    return m;
  };
  double best = 1e300, wall_best = 0;
  double st[5] = {0, 0, 0, 0, 0};  // parse, network, measures, graph, persistence
  std::vector<double> totals;
  std::size_t contacts_total = 0, points = 0;
  int done = 0;
  for (int rep = 0; rep < repeats; ++rep) {
    double t[5] = {0, 0, 0, 0, 0};
    const double w0 = fb::wall_seconds();
    contacts_total = points = 0;
    done = 0;
    fs::dem::DumpReader ra(atoms), rc(contacts);
    ra.set_selector(atom_cols);
    rc.set_selector(contact_cols);
    fs::dem::DumpFrame fa, fc;
    fs::dem::ContactNetwork net;
    fs::topology::WeightedGraph g;
    fs::topology::FlagOptions fo;
    fo.dims = {0, 1};
    fs::dem::MeasureOptions mo;
    mo.mu = 0.5;
    double sink = 0;
    for (;;) {
      const double c0 = fb::thread_cpu_seconds();
      if (!ra.next(fa) || !rc.next(fc)) break;
      const double c1 = fb::thread_cpu_seconds();
      fs::dem::build_network(fa, atoms, &fc, contacts, map, {}, net);
      const double c2 = fb::thread_cpu_seconds();
      sink += fs::dem::static_measures(net, mo).pressure;
      const double c3 = fb::thread_cpu_seconds();
      fs::dem::graph_view(net, {}, g);
      const double c4 = fb::thread_cpu_seconds();
      const auto d = fs::topology::flag_persistence(g, fo);
      const double c5 = fb::thread_cpu_seconds();
      t[0] += c1 - c0, t[1] += c2 - c1, t[2] += c3 - c2, t[3] += c4 - c3, t[4] += c5 - c4;
      contacts_total += net.contacts.size();
      points += d.size();
      ++done;
    }
    if (sink == 12345.678) std::printf("-");
    const double tot = t[0] + t[1] + t[2] + t[3] + t[4];
    totals.push_back(tot);
    if (tot < best) {
      best = tot;
      std::copy(t, t + 5, st);
      wall_best = fb::wall_seconds() - w0;
    }
  }
  std::sort(totals.begin(), totals.end());
  const double ms = 1e3 / done;
  std::printf("%s: %d frames, %lld particles, %.0f contacts/frame, %.1f MB text, %.0f points/frame\n", label,
              done, static_cast<long long>(n), static_cast<double>(contacts_total) / done, bytes / 1e6,
              static_cast<double>(points) / done);
  std::printf("  best of %d: %.3f s CPU = %.1f frames/s (%.2f ms/frame; median pass %.1f frames/s); "
              "wall %.3f s = %.1f frames/s\n",
              repeats, best, done / best, best * ms, done / totals[totals.size() / 2], wall_best, done / wall_best);
  std::printf("  parse %.2f ms/frame = %.0f%% of the time (%.0f MB/s); network %.2f, static measures %.2f, "
              "graph view %.2f, persistence dims 0,1 %.2f ms/frame (%.0f%%)\n",
              st[0] * ms, 100 * st[0] / best, bytes / 1e6 / st[0], st[1] * ms, st[2] * ms, st[3] * ms, st[4] * ms,
              100 * st[4] / best);
}

}  // namespace

int main(int argc, char** argv) {
  const int f2 = argc > 1 ? std::atoi(argv[1]) : 100;
  const int f3 = argc > 2 ? std::atoi(argv[2]) : 30;
  const std::string dir = argc > 3 ? argv[3] : std::filesystem::temp_directory_path().string();
  const int repeats = argc > 4 ? std::max(1, std::atoi(argv[4])) : 5;
  run("2D 2,500 disks", 2, 2500, f2, dir, repeats);
  run("3D 5,000 spheres", 3, 5000, f3, dir, repeats);
  return 0;
}
