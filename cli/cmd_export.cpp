// forcescape export STORE --out DIR: a run's HDF5 store as CSV files.
#include <cstdio>

#include "args.hpp"
#include "commands.hpp"
#include "forcescape/pipeline/export.hpp"

namespace forcescape::cli {
namespace {

constexpr const char* kHelp = R"(usage: forcescape export STORE --out DIR

Writes the contents of a run's store as CSV files in DIR (created): series.csv (one row
per frame: every per-frame series and signal), diagrams.csv (every frame's points, diagram
CSV with a frame column; an image's locations as `diagram image` gives them, birth_x,
birth_y, death_x, death_y; a DEM point's as the index of its contact in the frame's
network, birth_cell, death_cell), heatmap_dimD.csv, correlation_X__Y.csv and correlations.csv,
events.csv, aligned_NAME.csv, inputs.csv (checksums), run.toml and plan.txt. Lists the
files written on stdout.
)";

}  // namespace

int cmd_export(const Argv& argv) {
  Args a(argv, {"out"}, {});
  if (a.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (a.positional().size() != 1) throw UsageError("expected one STORE (see --help)");
  if (!a.has("out")) throw UsageError("--out DIR is required");
  for (const auto& f : pipeline::export_store_csv(a.positional()[0], *a.get("out")))
    std::printf("%s\n", f.c_str());
  return 0;
}

}  // namespace forcescape::cli
