// forcescape series dem: per-frame total persistence and point counts (and the W2
// distance to the previous frame) for every frame of a LAMMPS/LIGGGHTS dump pair
// (docs/cli.md, "The command contract"): timestep,tp0,tp1,n0,n1[,w2_0,w2_1]. Streams: two diagrams in memory.
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "args.hpp"
#include "forcescape/common/out_of_memory.hpp"
#include "commands.hpp"
#include "dem_options.hpp"
#include "frame_loop.hpp"
#include "forcescape/dem/contact_detection.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/lammps_import.hpp"
#include "forcescape/dem/source_options.hpp"
#include "forcescape/io/budget.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/io/log.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "forcescape/topology/measures.hpp"
#include "forcescape/topology/wasserstein.hpp"

namespace forcescape::cli {
namespace {

// Out of memory inside a frame names the dump file and the timestep (issue 14.1, as the
// run's budget refusal does): "<contacts>: timestep N: out of memory building ...".
// Building the message may itself fail for lack of memory: then the original goes on.
[[noreturn]] void rethrow_in_frame(const std::bad_alloc& e, const std::string& where) {
  std::string m;
  try {
    m = where + ": " + (dynamic_cast<const common::OutOfMemory*>(&e) != nullptr ? e.what() : "out of memory");
  } catch (const std::bad_alloc&) {
    throw;
  }
  throw common::OutOfMemory(std::move(m));
}

constexpr const char* kHelp = R"(usage:
  forcescape series dem --atoms A --contacts C --columns MAP [--weight normal]
                        [--dims 0,1] [--w2] --out F
  forcescape series dem --h5md run.h5 [--h5md-group G] [--h5md-contacts NAME] [--columns MAP] ... --out F

For every frame of a LAMMPS/LIGGGHTS dump pair (frames matched by timestep), or of an
H5MD file (as in `forcescape measures h5md`; --columns optional there), the
flag-complex persistence diagram of the contact network (weights as in
`forcescape diagram dem`), summarised as one CSV row:
  timestep, tp<d> (total persistence = sum of lifespans, essential classes included, per
  dimension d of --dims), n<d> (number of points), and with --w2 the W2 distance
  (Wasserstein q = 2, L-infinity ground metric) of each dimension's diagram to the
  previous frame's, w2_<d> (empty on the first row).

options: --weight, --dims, --wall-types, --wall-ids, --exclude-walls, --cutoff, --floor,
  --skip-unmatched, --detect-contacts as in `forcescape diagram dem`; --out F (required; - for stdout).
)";

// The columns of topology::series_columns() this command writes, in its order: tp<d>,
// n<d>, and with --w2 w2_<d> (no mean lifespan: the command contract, docs/cli.md).
std::vector<const topology::SeriesColumn*> series_dem_columns(bool w2) {
  std::vector<const topology::SeriesColumn*> out;
  for (const auto& c : topology::series_columns())
    if (c.measure != topology::SeriesMeasure::mean_lifespan && (w2 || !c.pairwise())) out.push_back(&c);
  return out;
}

// The CSV header: timestep, tp<d>, n<d>[, w2_<d>].
std::string series_dem_header(const std::vector<int>& dims, bool w2) {
  std::string line = "timestep";
  for (const auto* c : series_dem_columns(w2))
    for (int d : dims) line += ',' + c->name(d);
  line += '\n';
  return line;
}

// What every frame's row is computed with.
struct RowSetup {
  const dem::GraphViewOptions& gv;
  const topology::FlagOptions& fo;
  const std::vector<int>& dims;
  bool w2;
  const std::string& contacts;  // the file named in a frame's errors
};

// One frame's row: the graph, its budget, its diagram, the distance to the previous one
// (has_prev: there is one).
void frame_row(const RowSetup& rs, const dem::ContactNetwork& net, bool has_prev, topology::WeightedGraph& g,
               const topology::Diagram& prev, topology::Diagram& cur, std::string& line) {
  const auto& [gv, fo, dims, w2, contacts] = rs;
  try {
    dem::graph_view(net, gv, g);
  } catch (const std::invalid_argument& e) {
    throw io::InputError::at(contacts, "timestep " + std::to_string(net.timestep) + ": " + e.what());
  }
  // Every frame's complex against the memory budget, naming the frame (issue 14.2,
  // 14.5: the series built it unchecked, where `diagram dem` refused it).
  io::check_flag_budget(contacts + ": timestep " + std::to_string(net.timestep), g, fo.dims.max_dim());
  cur = topology::flag_persistence(g, fo);
  line = std::to_string(net.timestep);
  for (const auto* c : series_dem_columns(w2))
    for (int d : dims) {
      line += ',';
      if (c->pairwise() && !has_prev) continue;  // no W2 on the first row
      const double v = c->pairwise() ? c->of_pair(prev, cur, d, {}) : c->of_frame(cur, d);
      line += c->integer ? std::to_string(static_cast<std::int64_t>(v)) : io::format_finite_or_empty(v);
    }
  line += '\n';
}


}  // namespace

int cmd_series_dem(const Argv& argv) {
  const auto parsed = dem_graph_args(argv, OptionTable{{"out"}, {"w2"}}, kHelp);
  if (!parsed) return 0;  // --help
  const Args& a = *parsed;
  if (!a.has("out")) throw UsageError("--out is required");
  auto [spec, go] = dem_graph_input(a);
  const dem::GraphViewOptions& gv = go.view;
  const topology::FlagOptions& fo = go.flag;
  const std::vector<int>& dims = go.dims;
  const bool w2 = a.flag("w2");
  const std::string outp = *a.get("out");
  dem::FrameSource reader(std::move(spec));
  const std::string& contacts = reader.network_file();
  const RowSetup rs{gv, fo, dims, w2, contacts};
  io::OutputFile out(outp);
  std::string line = series_dem_header(dims, w2);
  out.write(line);

  dem::ContactNetwork net;
  topology::WeightedGraph g;
  topology::Diagram prev, cur;
  io::Progress progress("series dem", -1);
  const std::atomic<bool>* stop = io::install_interrupt_handler();
  std::int64_t rows = 0;
  keep_rows_on_error(out, [&] {
    std::int64_t last_step = 0;  // net may be half-filled by a failed read
    while (!*stop) {
      try {
        if (!reader.next(net)) break;
      } catch (const std::bad_alloc& e) {
        rethrow_in_frame(e, contacts + (rows == 0 ? std::string(": the first frame")
                                                  : ": the frame after timestep " + std::to_string(last_step)));
      }
      last_step = net.timestep;
      try {
        frame_row(rs, net, reader.frames() > 1, g, prev, cur, line);
        out.write(line);
      } catch (const std::bad_alloc& e) {
        rethrow_in_frame(e, contacts + ": timestep " + std::to_string(net.timestep));
      }
      ++rows;
      std::swap(prev, cur);
      progress.tick();
    }
  });
  progress.finish();
  out.commit();
  if (*stop) return report_interrupt("series", rows, out);
  if (reader.frames() == 0) throw io::InputError::at(reader.spec().particles, "no frames");
  return 0;
}

}  // namespace forcescape::cli
