// forcescape measures dem: the classical DEM measures, one CSV row per frame of a
// LAMMPS/LIGGGHTS dump pair (docs/cli.md, "The command contract"). The first seven columns are the contract's;
// the rest are the other measures of docs/dem.md (empty field = undefined).
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>

#include "args.hpp"
#include "commands.hpp"
#include "dem_options.hpp"
#include "frame_loop.hpp"
#include "forcescape/dem/classical_measures.hpp"
#include "forcescape/dem/contact_detection.hpp"
#include "forcescape/dem/csv_import.hpp"
#include "forcescape/dem/pegs2_import.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/measure_table.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "forcescape/topology/measures.hpp"
#include "forcescape/dem/lammps_import.hpp"
#include "forcescape/dem/source_options.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/io/interrupt.hpp"
#include "forcescape/io/output_file.hpp"
#include "forcescape/io/log.hpp"

namespace forcescape::cli {
namespace {

constexpr const char* kHelp = R"(usage:
  forcescape measures dem --atoms A --contacts C --columns MAP [--mu MU] [--out F]
  forcescape measures csv --particles P --contacts C --columns MAP [--particle-columns M]
                          [--frame-column frame] [--mu MU] [--out F]
  forcescape measures pegs2 --positions particle_positions.txt --adjacency Adjacency_list.txt
  forcescape measures h5md --h5md run.h5 [--h5md-group G] [--h5md-contacts NAME] [--columns MAP]

Classical measures of every frame of a LAMMPS/LIGGGHTS dump pair: A a `dump custom` atom
file (columns by name: id type x y z radius vx vy vz omegax omegay omegaz mass, any
order), C a `dump local` contact file; plain or .gz; frames matched by timestep.

--columns MAP says which contact column holds what (names as in ITEM: ENTRIES, or
1-based positions): id1,id2 and fn (signed) or fnx,fny[,fnz], or the total force on id1
fx,fy[,fz] (split along the centre line); optional ft or ftx,fty[,ftz], overlap, area.
  LIGGGHTS pair/gran/local dumped from c_pgl[7]:
    id1=1,id2=2,fnx=7,fny=8,fnz=9,ftx=10,fty=11,ftz=12,overlap=14
  LAMMPS pair/local dist force fx fy fz p1 p2 p3 p4 after index patom1 patom2:
    id1=2,id2=3,fn=5,fnx=6,fny=7,fnz=8,ftx=9,fty=10,ftz=11,ft=12

Columns: timestep,n_particles,n_contacts,mean_fn,mean_ft,mean_ft_over_fn,coordination
  (means of force magnitudes over contacts; Ft/Fn over contacts with Fn != 0;
  coordination = 2 contacts / all atoms), then median_ft_over_fn, n_tensile (Fn < 0),
  sliding_fraction (|Ft| >= mu |Fn| (1 - 1e-3); empty when mu = 0), mobile_ratio,
  n_wall_contacts, z_grains ((2 M_gg + M_gw) / grains, with walls), n_rattlers, c_star,
  ke_trans, ke_rot, pe_grav, pe_elastic, stress_xx..stress_yz (virial, contact part,
  compressive positive), pressure, pressure_kinetic, volume_fraction, speed_mean,
  speed_std, and against the next frame of the file: broken_ratio, mean_fn_broken,
  percolation_lr, percolation_tb (largest threshold at which the differential force
  network |fn(t+dt) - fn(t)| spans x faces / y faces). With --slabs N: per slab k
  slab<k>_n_particles, slab<k>_n_contacts, slab<k>_mean_fn, slab<k>_coordination, and
  with --slab-tp slab<k>_tp0, slab<k>_tp1 (total persistence of the slab's contact
  network, weight = normal force) divided by the slab's particle count.

options:
  --mu MU               friction coefficient for sliding contacts (default 0: undefined)
  --wall-types LIST     particle types that are walls, e.g. 3,4
  --wall-ids LIST       particle ids that are walls
  --density RHO         mass density when the dump has no mass column (default 1;
                        2D: a sphere's mass, as LAMMPS gives disks)
  --gravity GX,GY[,GZ]  for the gravitational potential energy (default none)
  --kn K [--hertz]      elastic energy from overlaps, linear or Hertzian
  --rattler-contacts K  a rattler has fewer than K contacts (default 2)
  --dimension 2|3       default: 2 when every z is equal
  --slabs N --slab-axis x|y|z   regional measures (default axis y)
  --skip-unmatched      skip frames whose timestep the other file lacks
  --detect-contacts     no contact file: contacts from positions and radii (CGAL
                        kd-tree, periodic-aware), normal forces from overlaps:
  --force-model linear|hertz  --kn K  --gamma-n G   (docs/dem.md, Force models; from one
                        snapshot there is no tangential history, so Ft = 0)
  --out F               write the CSV to F (default stdout)

csv: in-house codes' tables (header line; plain or .gz). Rows with the same value in the
  --frame-column (default "frame") form a frame; without it the file is one frame.
  Particle columns by the standard names above; --particle-columns id=pid,x=px,... maps
  them to other header names. The box is the particles' bounding box (not periodic).
h5md: an H5MD 1.1 file (docs/dem.md, H5MD): the particles group G (default: the only one
  under /particles), its box, position, id, species, velocity, mass, radius|diameter; the
  contact pairs /connectivity/NAME (default contacts: rows of the group, [T][M][2]) and
  their quantities /observables/NAME/Q ([T][M] gives column Q, [T][M][D] columns Qx,Qy,Qz).
  Without --columns the quantities map by their names (fn or fnx.., ft or ftx.., fx..,
  overlap, area); --detect-contacts instead reads positions and radii only.
pegs2: PeGS2 force solutions; each disk-disk contact (listed from both sides) is merged
  (mean normal, mean |tangential|); wall contacts (id2 = -1) count as wall contacts.
)";

// The input kind: the first word (dem = a dump pair).
dem::SourceKind parse_kind(const std::string& kind) {
  if (kind != "dem" && kind != "csv" && kind != "pegs2" && kind != "h5md")
    throw UsageError("unknown input kind '" + kind + "' (dem, csv, pegs2 or h5md)");
  return kind == "dem" ? dem::SourceKind::dump
         : kind == "csv" ? dem::SourceKind::csv
         : kind == "h5md" ? dem::SourceKind::h5md : dem::SourceKind::pegs2;
}

// The measures' own options (the mass, gravity, elastic energy, slabs), checked in the
// order they are listed.
struct SlabChoice {
  int slabs = 0, axis = 1;
};

dem::MeasureOptions parse_measure_options(const Args& a, const dem::SourceSpec& spec, SlabChoice& sc) {
  auto& [slabs, axis] = sc;
  dem::MeasureOptions mo;
  try {
    if (auto g = a.get("gravity")) mo.gravity = dem::parse_vec3(*g, "gravity");
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  mo.mu = a.get_double("mu", 0);
  if (!(mo.mu >= 0)) throw UsageError("--mu must be >= 0");
  mo.density = a.get_double("density", 1);
  // With detection the elastic energy uses the detection's own stiffness and model
  // (it used to drop --kn: no elastic energy at all).
  mo.kn = a.get_double("kn", 0);
  mo.hertz = a.flag("hertz") || (spec.detect && spec.detect->model == dem::ForceModel::hertz);
  mo.rattler_contacts = static_cast<int>(a.get_int("rattler-contacts", 2));
  slabs = static_cast<int>(a.get_int("slabs", 0));
  if (slabs < 0 || slabs > 10000) throw UsageError("--slabs must be in 0..10000");
  const std::string ax = a.get_or("slab-axis", "y");
  if (ax == "x") axis = 0;
  else if (ax == "y") axis = 1;
  else if (ax == "z") axis = 2;
  else throw UsageError("--slab-axis must be x, y or z");
  if (a.has("slab-axis") && slabs == 0) throw UsageError("--slab-axis needs --slabs N");
  if (a.flag("hertz") && !a.has("kn")) throw UsageError("--hertz needs --kn K (elastic energy)");
  if (mo.rattler_contacts < 1) throw UsageError("--rattler-contacts must be >= 1");
  return mo;
}

// The CSV header: timestep, the measure table's columns, the slabs' columns.
std::string measures_header(int slabs, bool slab_tp) {
  std::string head = "timestep";
  for (const auto& c : dem::measure_columns()) {
    head += ',';
    head += c.name;
  }
  for (int k = 0; k < slabs; ++k) {
    const std::string s = ",slab" + std::to_string(k) + "_";
    head += s + "n_particles" + s + "n_contacts" + s + "mean_fn" + s + "coordination";
    if (slab_tp) head += s + "tp0" + s + "tp1";
  }
  return head + "\n";
}

// One frame's row (nxt: the next frame, for the measures against it; null at the end).
void append_measures_row(std::string& row, const dem::ContactNetwork& frame, const dem::ContactNetwork* nxt,
                         const dem::MeasureOptions& mo, const SlabChoice& sc, bool slab_tp,
                         topology::WeightedGraph& slab_graph) {
  const auto& [slabs, axis] = sc;
  const dem::ContactNetwork* cur = &frame;
  const bool more = nxt != nullptr;
  const dem::StaticMeasures m = dem::static_measures(*cur, mo);
  dem::DynamicMeasures d;
  if (more) d = dem::dynamic_measures(*cur, *nxt);
  row.clear();
  auto add = [&row](const std::string& s) {
    row += ',';
    row += s;
  };
  row += std::to_string(cur->timestep);
  for (const auto& c : dem::measure_columns()) {
    row += ',';
    dem::append_measure_field(row, c, c.value(m, d));
  }
  if (slabs > 0) {
    const dem::SlabMeasures s = dem::slab_measures(*cur, axis, slabs);
    for (int k = 0; k < slabs; ++k) {
      const auto b = static_cast<std::size_t>(k);
      add(std::to_string(s.n_particles[b]));
      add(std::to_string(s.n_contacts[b]));
      add(io::format_finite_or_empty(s.mean_fn[b]));
      add(io::format_finite_or_empty(s.coordination[b]));
      if (slab_tp) {
        dem::graph_view(*cur, {}, s.contacts[b], slab_graph);
        const topology::Diagram dg = topology::flag_persistence(slab_graph);
        const double np = static_cast<double>(s.n_particles[b]);
        add(io::format_finite_or_empty(s.n_particles[b] ? topology::total_persistence(dg, 0) / np : dem::kNaN));
        add(io::format_finite_or_empty(s.n_particles[b] ? topology::total_persistence(dg, 1) / np : dem::kNaN));
      }
    }
  }
  row += '\n';
}


}  // namespace

int cmd_measures(const Argv& argv) {
  if (const auto rc = group_help(argv, kHelp)) return *rc;
  const std::string kind = argv[0];
  const dem::SourceKind source_kind = parse_kind(kind);
  // The source's options, the measures' own, and (but for PeGS2, which has no radii or
  // stiffness to use them) the mass, gravity and elastic-energy options.
  OptionTable opts{{"mu", "out", "rattler-contacts", "slabs", "slab-axis"}, {"slab-tp"}};
  opts.add(source_options(source_kind));
  if (source_kind != dem::SourceKind::pegs2) opts.add({{"density", "gravity", "kn"}, {"hertz"}});
  const std::set<std::string>& valued = opts.valued;
  const std::set<std::string>& flags = opts.flags;
  Args a(Argv(argv.begin() + 1, argv.end()), valued, flags);
  if (a.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (!a.positional().empty()) throw UsageError("unexpected argument '" + a.positional()[0] + "'");
  const bool detect = a.flag("detect-contacts");
  dem::SourceSpec spec = parse_source_spec(a, source_kind);
  // --kn and --density mean something without detection too (elastic energy, mass).
  refuse_without_detect(a, detect, {"force-model", "gamma-n"});
  if (detect)
    io::log_warn("measures dem: contacts detected from geometry; normal forces from overlaps "
                 "(tangential forces need the contact history and are 0)");
  SlabChoice sc;
  const dem::MeasureOptions mo = parse_measure_options(a, spec, sc);
  const int slabs = sc.slabs;
  const bool slab_tp = a.flag("slab-tp");
  if (slab_tp && slabs == 0) throw UsageError("--slab-tp needs --slabs N");  // before any file is opened

  // The frames, one network at a time, whatever the input kind.
  dem::FrameSource source(std::move(spec));
  io::OutputFile out(a.get_or("out", "-"));
  topology::WeightedGraph slab_graph;
  out.write(measures_header(slabs, slab_tp));

  auto cur = std::make_unique<dem::ContactNetwork>();
  auto nxt = std::make_unique<dem::ContactNetwork>();
  io::Progress progress("measures dem", -1);
  auto next = [&](dem::ContactNetwork& net) { return source.next(net); };
  const std::atomic<bool>* stop = io::install_interrupt_handler();
  std::int64_t rows = 0;
  std::string row;
  keep_rows_on_error(out, [&] {
    bool have = next(*cur);
    while (have && !*stop) {
      const bool more = next(*nxt);
      append_measures_row(row, *cur, more ? nxt.get() : nullptr, mo, sc, slab_tp, slab_graph);
      out.write(row);
      ++rows;
      progress.tick();
      std::swap(cur, nxt);
      have = more;
    }
  });
  progress.finish();
  out.commit();
  if (*stop) return report_interrupt("measures", rows, out);
  if (source.frames() == 0) throw io::InputError::at(source.spec().particles, "no frames");
  return 0;
}

}  // namespace forcescape::cli
