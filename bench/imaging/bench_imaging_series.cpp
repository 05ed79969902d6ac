// Benchmark of the streamed image series (imaging/image_series.hpp): synthetic
// photoelastic frames (datasets_synthetic's renderer, one packing, a fresh noise seed
// per frame) are written as 8-bit PNGs, then read back through the whole pipeline
// (decode, threshold 90 / frame rescale / closing R = 2, dims 0 and 1) at 1 and 2
// threads, with and without W2 to the previous frame. Prints frames/s (wall) and the
// time per frame of each stage (one thread's time, summed over threads / frames).
//
// usage: bench_imaging_series [--sizes 1024,2048] [--frames 200,50] [--threads 1,2]
//                             [--distinct 12] [--dir DIR] [--threshold 90]
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/imaging/image_series.hpp"
#include "forcescape/io/log.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "forcescape/synthetic/photoelastic.hpp"

namespace fs = std::filesystem;
using namespace forcescape;

namespace {

double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::vector<long> parse_list(const std::string& s) {
  std::vector<long> v;
  std::size_t i = 0;
  while (i < s.size()) {
    std::size_t j = s.find(',', i);
    if (j == std::string::npos) j = s.size();
    v.push_back(std::stol(s.substr(i, j - i)));
    i = j + 1;
  }
  return v;
}

// n frames of size s x s in dir (distinct renders cycled; file contents still decoded).
void make_frames(const fs::path& dir, long s, long n, long distinct) {
  fs::create_directories(dir);
  if (fs::exists(dir / (std::string("f") + std::to_string(n - 1) + ".png"))) return;
  synthetic::PackingOptions po;
  po.n_particles = 400 * (s / 1024) * (s / 1024) + 100;
  po.force_model = synthetic::ForceModel::exponential;
  po.seed = 7;
  const auto packing = synthetic::disk_packing_2d(po);
  std::vector<std::string> rendered;
  for (long k = 0; k < std::min(n, distinct); ++k) {
    synthetic::PhotoelasticOptions o;
    o.width = o.height = s;
    o.seed = static_cast<std::uint64_t>(k + 1);
    const auto f = synthetic::render_photoelastic(packing, o);
    imaging::GreyImage g;
    g.width = f.width;
    g.height = f.height;
    g.u8 = f.pixels;
    const std::string p = (dir / (std::string("f") + std::to_string(k) + ".png")).string();
    imaging::write_png(p, g);
    rendered.push_back(p);
  }
  for (long k = static_cast<long>(rendered.size()); k < n; ++k)
    fs::copy_file(rendered[static_cast<std::size_t>(k) % rendered.size()],
                  dir / (std::string("f") + std::to_string(k) + ".png"), fs::copy_options::overwrite_existing);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<long> sizes{1024, 2048}, frames{200, 50}, threads{1, 2};
  long distinct = 12;
  std::string threshold = "90";
  fs::path base = fs::temp_directory_path() / "forcescape_bench_imaging";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--sizes") sizes = parse_list(v);
    else if (k == "--frames") frames = parse_list(v);
    else if (k == "--threads") threads = parse_list(v);
    else if (k == "--distinct") distinct = std::stol(v);
    else if (k == "--dir") base = v;
    else if (k == "--threshold") threshold = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  io::set_log_level(io::LogLevel::warn);
  // cores: CPU time the process got / wall time (how much of the machine it had);
  // free-core rate: threads / (CPU time per frame), the rate with the cores to itself.
  std::printf("%-6s %-7s %-4s %9s %6s %10s %9s %11s %12s %8s\n", "size", "threads", "w2",
              "frames/s", "cores", "free-core", "decode", "preprocess", "persistence", "W2");
  std::printf("%-6s %-7s %-4s %9s %6s %10s %9s %11s %12s %8s\n", "", "", "", "(wall)", "got",
              "frames/s", "ms/frame", "ms/frame", "ms/frame", "ms/frame");
  for (std::size_t si = 0; si < sizes.size(); ++si) {
    const long s = sizes[si];
    const long n = frames[std::min(si, frames.size() - 1)];
    const fs::path dir = base / ("png_" + std::to_string(s));
    make_frames(dir, s, n, distinct);
    auto src = imaging::open_frames(dir.string(), imaging::ChannelMix{});
    for (long t : threads)
      for (bool w2 : {false, true}) {
        imaging::ImageSeriesOptions o;
        o.pre.threshold = imaging::Threshold::parse(threshold);
        o.threads = static_cast<int>(t);
        o.w2 = w2;
        o.progress = false;
        o.max_frames = n;
        std::int64_t rows = 0;
        const double cpu0 = process_cpu_seconds();
        const auto sum = imaging::run_image_series(*src, o, [&](const imaging::FrameRow&) { ++rows; });
        const double cpu = process_cpu_seconds() - cpu0;
        const double f = static_cast<double>(sum.frames);
        std::printf("%-6ld %-7ld %-4s %9.1f %6.2f %10.1f %9.2f %11.2f %12.2f %8.2f\n", s, t,
                    w2 ? "yes" : "no", f / sum.wall_seconds, cpu / sum.wall_seconds,
                    static_cast<double>(t) * f / cpu, 1e3 * sum.stage.decode / f,
                    1e3 * sum.stage.preprocess / f, 1e3 * sum.stage.persistence / f,
                    1e3 * sum.stage.distance / f);
        std::fflush(stdout);
      }
  }
  return 0;
}
