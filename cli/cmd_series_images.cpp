// forcescape series images: per-frame total persistence (and W2) of an image sequence
// (library imaging/image_series.hpp). Needs OpenCV: in the full binary (forcescape-cv)
// only; `series` alone and `series dem` are in cmd_series.cpp / cmd_series_dem.cpp.
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "args.hpp"
#include "commands.hpp"
#include "frame_loop.hpp"
#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/imaging/image_series.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/log.hpp"

namespace forcescape::cli {

imaging::PreprocessOptions parse_preprocess_options(const Args& a);  // cmd_preprocess.cpp
imaging::ChannelMix parse_channel_option(const Args& a);             // cmd_preprocess.cpp

namespace {

constexpr const char* kImagesHelp = R"(usage: forcescape series images FRAMES --out F [options]

Streams every frame of a photoelastic sequence through the preprocessing of
`forcescape preprocess` (same options and defaults) and superlevel cubical persistence,
and writes one CSV row per frame, in frame order:
  frame,file,tp0,tp1,n0,n1[,w2_0,w2_1],mean_lifespan0,mean_lifespan1,width,height[,time]
  [,mean_brightness,mean_g2[,mean_brightness_s0..,mean_g2_s0..]]
tp = total persistence (sum of lifespans, essential classes included), n = number of
generators, w2 = W2 distance (q = 2, L-inf ground metric, exact) to the previous frame
(empty on the first row). Frames are never all held in memory.

FRAMES: a folder of frames (ordered by the numbers in their names: f2 before f10), a
quoted glob ("run3/img_*.tif"), a multi-page TIFF, or a video file. Several file names
(an unquoted glob the shell expanded) are ordered the same way.

options:
  --channel C          luminance (default) | red | green | blue | a mix like green-red/2
  --threshold T        90 (default), pNN / NN% (percentile of each frame), or none
  --rescale MODE       frame (default) | global (one range for the whole sequence: a first
                       pass finds it, or give --rescale-range) | none
  --rescale-range L,H  the grey range for --rescale global
  --close-radius R     closing radius (default 2; 0 = none)
  --roi X,Y,W,H        crop;   --mask FILE   keep non-zero pixels;   --downscale K
  --mask-circle X,Y,R  keep the pixels (centres, frame pixels) within R of (X, Y)
  --mask-polygon X1,Y1,X2,Y2,...  keep the pixels inside the polygon (edges included)
                       masked pixels are outside the complex (never enter), not dark
  --common-crop        frames of slightly different sizes (hand-cropped shots): crop every
                       frame to the smallest width and height, from its top-left corner
  --gradient           use the squared-gradient field G^2 as the filtration
  --image-measures     add mean_brightness,mean_g2 after the other columns: the mean grey
                       level and the mean G^2 (3x3 Sobel / 8, the squared-gradient force
                       proxy) of each frame as read (channel mix only), over the ROI and
                       the masks; empty when no pixel is kept
  --slabs N            with --image-measures: also per slab k (N equal strips of the
                       region, a pixel in the slab of its centre, as `measures --slabs`)
                       mean_brightness_s0..s{N-1},mean_g2_s0..s{N-1}
  --slab-axis x|y      the strips along x (columns, s0 at the left) or y (rows, s0 at
                       the top; default)
  --dims 0,1           homology dimensions (default 0,1)
  --connectivity 8|4   8 (default: pixels as top cells) or 4 (pixels as vertices)
  --w2                 add W2 to the previous frame
  --threads N          worker threads (default: all cores); output identical for any N
  --skip-bad           warn about and skip unreadable or wrong-size frames (default: stop
                       with an error naming the frame; rows before it are kept)
  --previews N         save N evenly spaced frames, raw and processed, as PNG (default 3;
                       0 = none) into --preview-dir (default: <F without .csv>_previews)
  --rate HZ            add time = frame / HZ;   --timestamps FILE   add time from a file
  --max-frames N       only the first N frames
  --timings            print the time spent per stage on stderr
)";

// The options of the series (preprocessing, engine, threads, slabs, previews, times),
// checked in the order they are listed; out_path: --out, beside which previews go.
imaging::ImageSeriesOptions parse_series_options(const Args& a, const std::string& out_path) {
  imaging::ImageSeriesOptions o;
  o.pre = parse_preprocess_options(a);
  o.gradient_squared = a.flag("gradient");
  o.cubical.dims = {};
  for (int d : parse_int_list(a.get_or("dims", "0,1"), "--dims")) {
    if (d < 0 || d > 1) throw UsageError("--dims: images have dims 0 and 1 only");
    o.cubical.dims.add(d);
  }
  const std::string conn = a.get_or("connectivity", "8");
  if (conn == "8") o.cubical.connectivity = topology::Connectivity::top_cells;
  else if (conn == "4") o.cubical.connectivity = topology::Connectivity::vertices;
  else throw UsageError("--connectivity must be 8 or 4");
  o.w2 = a.flag("w2");
  const long long threads = a.get_int("threads", 0);
  if (threads < 0 || threads > 1024) throw UsageError("--threads must be in 0..1024");
  o.threads = static_cast<int>(threads);
  o.skip_bad = a.flag("skip-bad");
  o.common_crop = a.flag("common-crop");
  o.image_measures = a.flag("image-measures");
  const long long slabs = a.get_int("slabs", 0);
  if (slabs < 0 || slabs > 10000) throw UsageError("--slabs must be in 0..10000");
  if (a.has("slabs") && !o.image_measures) throw UsageError("--slabs needs --image-measures");
  o.slabs = static_cast<int>(slabs);
  const std::string axis = a.get_or("slab-axis", "y");
  if (axis != "x" && axis != "y") throw UsageError("--slab-axis must be x or y");
  if (a.has("slab-axis") && !a.has("slabs")) throw UsageError("--slab-axis needs --slabs N");
  o.slab_axis = axis[0];
  const long long previews = a.get_int("previews", 3);
  if (previews < 0 || previews > 100000) throw UsageError("--previews must be >= 0");
  o.previews = static_cast<int>(previews);
  if (o.previews == 0 && a.has("preview-dir")) throw UsageError("--preview-dir with --previews 0: no previews");
  if (o.previews > 0) {
    std::filesystem::path p(out_path);
    o.preview_dir = a.get_or("preview-dir",
                             (p.parent_path() / (p.stem().string() + "_previews")).string());
  }
  if (a.has("rate") && a.has("timestamps"))
    throw UsageError("give --rate or --timestamps, not both");
  if (a.has("rate")) {
    const double hz = a.get_double("rate", 0);
    if (!(hz > 0)) throw UsageError("--rate must be > 0");
    o.times = imaging::FrameTimes::from_rate(hz);
  }
  if (auto ts = a.get("timestamps")) o.times = imaging::FrameTimes::from_file(*ts);
  o.max_frames = a.get_int("max-frames", -1);
  if (a.has("max-frames") && o.max_frames < 0) throw UsageError("--max-frames must be >= 0");
  return o;
}

// FRAMES: one folder, glob, TIFF or video; several positionals: a glob the shell
// expanded (unquoted), ordered by number as well.
std::unique_ptr<imaging::FrameSource> open_series_input(const Args& a) {
  std::unique_ptr<imaging::FrameSource> src;
  if (a.positional().size() == 1) {
    src = imaging::open_frames(a.positional()[0], parse_channel_option(a));
  } else {
    std::vector<std::string> files = a.positional();
    std::sort(files.begin(), files.end(), [](const std::string& x, const std::string& y) {
      return imaging::natural_less(x, y);
    });
    src = imaging::open_file_list(std::move(files), parse_channel_option(a), "file list");
  }
  return src;
}

// What the run did, and with --timings where the time went.
void log_summary(const imaging::SeriesSummary& s, bool timings) {
  const double fps = s.wall_seconds > 0 ? static_cast<double>(s.frames) / s.wall_seconds : 0;
  char line[256];
  std::snprintf(line, sizeof line, "%lld frames (%lld skipped) in %.2f s, %.1f frames/s, %d threads",
                static_cast<long long>(s.frames), static_cast<long long>(s.skipped),
                s.wall_seconds, fps, s.threads);
  io::log_info(line);
  if (timings) {
    // Where the time went: each stage's CPU time per frame (the thread's own), what of
    // the process's CPU during the run is outside them (the calling thread's
    // bookkeeping, locks, the allocator), the workers' waiting, and the whole command's
    // CPU (start-up and the output's fsync included).
    const double n = s.frames > 0 ? static_cast<double>(s.frames) : 1;
    const auto& t = s.stage;
    const double staged = t.decode + t.preprocess + t.persistence + t.distance + t.previews + t.write;
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    const double process_cpu = static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
                               1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
    std::snprintf(line, sizeof line,
                  "CPU time per frame: decode %.2f ms, preprocess %.2f ms, persistence %.2f ms, "
                  "W2 %.2f ms, previews %.2f ms, write %.3f ms, other %.2f ms; total %.2f ms",
                  1e3 * t.decode / n, 1e3 * t.preprocess / n, 1e3 * t.persistence / n,
                  1e3 * t.distance / n, 1e3 * t.previews / n, 1e3 * t.write / n,
                  1e3 * std::max(0.0, s.cpu_seconds - staged) / n, 1e3 * s.cpu_seconds / n);
    io::log_info(line);
    const double worker_wall = s.wall_seconds * static_cast<double>(s.threads);
    std::snprintf(line, sizeof line,
                  "waiting: workers idle %.0f ms of %.0f ms (%.1f%%); the run used %.2f cores; "
                  "the whole command %.0f ms CPU",
                  1e3 * t.idle, 1e3 * worker_wall, worker_wall > 0 ? 100 * t.idle / worker_wall : 0.0,
                  s.wall_seconds > 0 ? s.cpu_seconds / s.wall_seconds : 0.0, 1e3 * process_cpu);
    io::log_info(line);
  }
}

}  // namespace

int cmd_series_images(const Argv& argv) {
  Args a(argv,
         {"out", "channel", "threshold", "rescale", "rescale-range", "close-radius", "roi", "mask",
          "mask-circle", "mask-polygon", "downscale", "dims", "connectivity", "threads", "previews", "preview-dir", "rate",
          "timestamps", "max-frames", "slabs", "slab-axis"},
         {"w2", "skip-bad", "gradient", "timings", "common-crop", "image-measures"});
  if (a.help()) {
    std::fputs(kImagesHelp, stdout);
    return 0;
  }
  if (a.positional().empty()) throw UsageError("expected FRAMES (see --help)");
  const auto out_path = a.get("out");
  if (!out_path) throw UsageError("--out F is required");

  const imaging::ImageSeriesOptions o = parse_series_options(a, *out_path);
  const int image_slabs = o.image_measures ? o.slabs : -1;  // the CSV's image-measure columns
  std::unique_ptr<imaging::FrameSource> src = open_series_input(a);
  io::OutputFile out(*out_path);
  const bool with_time = o.times.has_value();
  imaging::write_series_header(out.stream(), o.w2, with_time, image_slabs);
  imaging::SeriesSummary s;
  // The flag is checked as each row arrives (once per frame): throwing from the sink
  // stops the series (its workers finish the frames in flight and are joined).
  struct Interrupted {};
  const std::atomic<bool>* stop = io::install_interrupt_handler();
  std::int64_t rows = 0;
  try {
    keep_rows_on_error(out, [&] {
      try {
        s = imaging::run_image_series(*src, o, [&](const imaging::FrameRow& r) {
          if (*stop) throw Interrupted{};
          imaging::write_series_row(out.stream(), r, o.w2, with_time, image_slabs);
          ++rows;
        });
      } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
      }
    });
  } catch (const Interrupted&) {
    out.commit();
    return report_interrupt("series", rows, out);
  }
  out.commit();
  imaging::report_preprocess_warnings(src->description());  // once per run (issue 14.3)
  log_summary(s, a.flag("timings"));
  if (o.previews > 0) io::log_info("previews in " + o.preview_dir);
  return 0;
}

}  // namespace forcescape::cli
