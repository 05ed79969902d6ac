// The demo's inputs (demo.hpp).
#include "forcescape/pipeline/demo.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <algorithm>

#include "forcescape/common/parallel.hpp"
#include "forcescape/imaging/image_io.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/output_file.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "forcescape/synthetic/photoelastic.hpp"
#include "forcescape/synthetic/slider.hpp"

namespace forcescape::pipeline {

namespace fs = std::filesystem;

namespace {

constexpr const char* kDescription = R"toml(# forcescape demo: a synthetic photoelastic slider stick-slip experiment.
# Written by `forcescape demo`; run it again with `forcescape run demo.toml`.
# The format is described in docs/run-description.md.

[run]
name = "synthetic slider stick-slip (demo)"
store = "demo.h5"
report = "report.html"
chunk = 32

[frames]
source = "frames/"          # numbered PNG frames, 30 per second
channel = "luminance"
rate = 30.0

[preprocess]
threshold = 40              # grey levels below are background
rescale = "none"            # keep brightness comparable across frames
close_radius = 1

[signals.force]             # spring force of the slider
file = "slider.csv"
time = "time"
column = "force"

[signals.velocity]          # slider velocity
file = "slider.csv"
time = "time"
column = "velocity"

[compute]
dims = [0, 1]
measures = ["tp", "count", "mean_lifespan"]
w2 = [0, 1]                 # W2 to the previous frame
heatmap = [0, 90]           # pairwise W2 over the first 90 frames
heatmap_dim = 0
change_maps = true          # where: each W2's cost placed on the pixels (docs/tracks.md)
tracks = true               # which: classes followed from frame to frame
cycles = 3                  # the 3 most persistent clusters and loops of each frame, as pixels

[correlate]
pairs = ["force:tp0", "force:tp1", "velocity:w2_0", "velocity:w2_1"]
max_lag = 30
surrogates = 99

[events]
velocity = "velocity"
before = 20
after = 8
series = ["force", "tp0", "tp1", "w2_0"]
)toml";

}  // namespace

DemoInputs write_demo_inputs(const std::string& dir, const DemoOptions& o) {
  DemoInputs out;
  out.dir = dir;
  out.frames_dir = (fs::path(dir) / "frames").string();
  out.signals_csv = (fs::path(dir) / "slider.csv").string();
  out.description = (fs::path(dir) / "demo.toml").string();
  fs::create_directories(out.frames_dir);

  synthetic::SliderOptions so;
  so.samples = o.frames;
  so.rate = 30;
  so.lead = o.lead;
  so.seed = o.seed;
  const auto rec = synthetic::slider_stick_slip(so);
  out.slip_starts = rec.slip_starts;
  out.lead = o.lead;

  synthetic::PackingOptions po;
  po.n_particles = o.particles;
  po.seed = o.seed;
  const auto packing = synthetic::disk_packing_2d(po);

  synthetic::SliderFrameOptions fo;
  fo.render.width = fo.render.height = o.size;
  fo.seed = o.seed;

  // Old frames from a larger demo would otherwise join the sequence.
  for (const auto& e : fs::directory_iterator(out.frames_dir))
    if (e.path().extension() == ".png" && e.path().filename().string().rfind("frame_", 0) == 0)
      fs::remove(e.path());

  common::parallel_for(static_cast<std::size_t>(std::max<std::int64_t>(o.frames, 0)), o.threads,
                       [&](std::size_t t) {
                         auto f = synthetic::slider_frame(packing, rec, static_cast<std::int64_t>(t), fo);
                         imaging::GreyImage g;
                         g.width = f.width;
                         g.height = f.height;
                         g.bits = 8;
                         g.u8 = std::move(f.pixels);
                         char name[32];
                         std::snprintf(name, sizeof name, "frame_%04lld.png", static_cast<long long>(t));
                         imaging::write_png((fs::path(out.frames_dir) / name).string(), g);
                       });

  {
    io::OutputFile f(out.signals_csv);
    auto& csv = f.stream();
    csv << "time,force,velocity,position,activity\n";
    for (std::size_t k = 0; k < rec.time.size(); ++k)
      csv << io::format_double(rec.time[k]) << ',' << io::format_double(rec.force[k]) << ','
          << io::format_double(rec.velocity[k]) << ',' << io::format_double(rec.position[k]) << ','
          << io::format_double(rec.activity[k]) << '\n';
    f.commit();
  }
  {
    io::OutputFile toml(out.description);
    toml.write(kDescription);
    toml.commit();
  }
  return out;
}

}  // namespace forcescape::pipeline
