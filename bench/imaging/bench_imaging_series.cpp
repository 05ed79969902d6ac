// Benchmark of the streamed image series (imaging/image_series.hpp) on synthetic
// photoelastic frames (datasets_synthetic's renderer, one packing, a fresh noise seed
// per frame, `--noise` grey levels of Gaussian sensor noise), written as 8-bit PNGs.
//
// Two modes.
//
// End to end (`--cli BIN`, issue 13 item 3): runs the whole command
//   BIN series images DIR --threshold none --rescale none --close-radius 0 --w2
//       --threads T --timings --out F
// (raw frames: no threshold, rescale or closing; previews as by default) and, in the
// same run on the same files, the anchor `--baseline BIN0` (today's binary, commit
// a4f1e1a), alternating the two `--reps` times. Each run is a child process: wall time
// (fork to exit), its CPU time (user + system from wait4, the re-executed forcescape-cv
// included) and the load average before it. Prints per run and then the ranges: wall
// frames/s, CPU ms per frame, the free-core rate (threads x frames / CPU time: what the
// wall rate would be with the cores to itself and nothing serial), the ratio to the
// anchor, and the error (bytes in which the two CSVs differ: 0 = identical output). The
// `--timings` lines of the last run of BIN are echoed.
//
// In process (no `--cli`): the old per-stage table, through the library, at 1 and 2
// threads with and without W2 (threshold 90, frame rescale, closing R = 2 unless
// `--threshold` and `--raw` say otherwise).
//
// usage: bench_imaging_series --cli build/cli/forcescape
//            --baseline /work/baseline-a4f1e1a/build/cli/forcescape
//            [--size 1024] [--frames 40] [--noise 2.5] [--threads 2] [--reps 5]
//            [--dir DIR] [--extra "--previews 0"] [--cli-extra ARGS] [--baseline-name NAME]
//   --cli-extra: arguments for BIN's runs only, so an option's cost is measured against
//   the same command without it (--baseline BIN itself); with an option that must not
//   change the answer (a mask keeping every pixel: issue 16.4's masked path) the error
//   line still checks that.
//        bench_imaging_series [--sizes 1024,2048] [--frames 200,50] [--threads 1,2]
//            [--distinct 12] [--dir DIR] [--threshold 90] [--raw] [--noise 2.5]
#include <fcntl.h>
#include <sys/resource.h>  // wait4
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/imaging/image_series.hpp"
#include "forcescape/io/log.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "forcescape/synthetic/photoelastic.hpp"
#include "../common/measure.hpp"

namespace fs = std::filesystem;
using namespace forcescape;
namespace fb = forcescape::bench;

namespace {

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

std::vector<std::string> split_words(const std::string& s) {
  std::istringstream in(s);
  return {std::istream_iterator<std::string>(in), std::istream_iterator<std::string>()};
}

// n frames of size s x s in dir (distinct renders cycled; file contents still decoded).
// A stamp file records what was rendered, so a folder made with other settings is
// remade rather than reused.
void make_frames(const fs::path& dir, long s, long n, long distinct, double noise) {
  fs::create_directories(dir);
  const std::string stamp = "size " + std::to_string(s) + " frames " + std::to_string(n) +
                            " distinct " + std::to_string(distinct) + " noise " +
                            std::to_string(noise) + "\n";
  {
    std::ifstream in(dir / "STAMP");
    std::string have((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (have == stamp) return;
  }
  fs::remove(dir / "STAMP");
  synthetic::PackingOptions po;
  po.n_particles = 400 * (s / 1024) * (s / 1024) + 100;
  po.force_model = synthetic::ForceModel::exponential;
  po.seed = 7;
  const auto packing = synthetic::disk_packing_2d(po);
  std::vector<std::string> rendered;
  for (long k = 0; k < std::min(n, distinct); ++k) {
    synthetic::PhotoelasticOptions o;
    o.width = o.height = s;
    o.noise = noise;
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
  std::ofstream(dir / "STAMP") << stamp;
}

struct ChildRun {
  double wall = 0, cpu = 0, load = 0;
  int status = -1;
};

// Runs argv as a child with stdout and stderr into `log`; wall time and its CPU time.
ChildRun run_child(const std::vector<std::string>& argv, const fs::path& log) {
  ChildRun r;
  r.load = fb::load_average();
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) return r;
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    execv(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  rusage u{};
  wait4(pid, &status, 0, &u);
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu = fb::cpu_seconds(u);
  r.status = status;
  return r;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Bytes in which a and b differ (the longer one's tail counts).
std::size_t bytes_differing(const std::string& a, const std::string& b) {
  std::size_t d = std::max(a.size(), b.size()) - std::min(a.size(), b.size());
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) d += a[i] != b[i];
  return d;
}

struct Range {
  double lo = 1e300, hi = -1e300;
  void add(double x) { lo = std::min(lo, x), hi = std::max(hi, x); }
};

int end_to_end(const std::string& cli, const std::string& baseline, const fs::path& dir, long n,
               long threads, long reps, const std::vector<std::string>& extra,
               const std::vector<std::string>& cli_extra, const std::string& anchor, const fs::path& work) {
  fs::create_directories(work);
  auto command = [&](const std::string& bin, const fs::path& out, bool current) {
    std::vector<std::string> v{bin, "series", "images", dir.string(), "--threshold", "none",
                               "--rescale", "none", "--close-radius", "0", "--w2", "--threads",
                               std::to_string(threads), "--timings", "--out", out.string()};
    v.insert(v.end(), extra.begin(), extra.end());
    if (current) v.insert(v.end(), cli_extra.begin(), cli_extra.end());
    return v;
  };
  std::printf("end to end: %ld frames in %s, %ld threads, %ld reps, alternating; CPU = user + sys\n", n,
              dir.c_str(), threads, reps);
  std::printf("%-4s %-9s %6s %9s %9s %12s %10s %7s\n", "rep", "binary", "load", "wall s", "frames/s",
              "CPU ms/frame", "free-core", "status");
  Range fps[2], cpu[2], free_core[2], ratio_wall, ratio_cpu;
  std::size_t worst_diff = 0;
  std::string timings;
  for (long rep = 0; rep < reps; ++rep) {
    ChildRun run[2];
    for (int b = 0; b < 2; ++b) {
      const std::string& bin = b == 0 ? baseline : cli;
      if (bin.empty()) continue;
      const fs::path out = work / (b == 0 ? "baseline.csv" : "current.csv");
      const fs::path log = work / (b == 0 ? "baseline.log" : "current.log");
      run[b] = run_child(command(bin, out, b == 1), log);
      const double f = static_cast<double>(n) / run[b].wall;
      const double c = 1e3 * run[b].cpu / static_cast<double>(n);
      const double fc = static_cast<double>(threads) * 1e3 / c;
      std::printf("%-4ld %-9s %6.2f %9.3f %9.1f %12.2f %10.1f %7d\n", rep, b == 0 ? anchor.c_str() : "current",
                  run[b].load, run[b].wall, f, c, fc, run[b].status);
      std::fflush(stdout);
      if (run[b].status != 0) {
        std::fprintf(stderr, "%s failed; its output:\n%s", bin.c_str(), read_file(log).c_str());
        return 1;
      }
      fps[b].add(f);
      cpu[b].add(c);
      free_core[b].add(fc);
      if (b == 1) {
        std::istringstream in(read_file(log));
        for (std::string line; std::getline(in, line);)
          if (line.find("per frame") != std::string::npos || line.find("frames/s") != std::string::npos ||
              line.find("waiting:") != std::string::npos)
            timings += (timings.empty() ? "" : "\n") + line;
        if (rep + 1 < reps) timings.clear();
      }
    }
    if (!baseline.empty()) {
      ratio_wall.add(run[0].wall / run[1].wall);
      ratio_cpu.add(run[0].cpu / run[1].cpu);
      worst_diff = std::max(worst_diff, bytes_differing(read_file(work / "baseline.csv"),
                                                        read_file(work / "current.csv")));
    }
  }
  std::printf("current: %.1f-%.1f frames/s wall, %.2f-%.2f CPU ms/frame, free-core %.1f-%.1f frames/s\n",
              fps[1].lo, fps[1].hi, cpu[1].lo, cpu[1].hi, free_core[1].lo, free_core[1].hi);
  if (!baseline.empty()) {
    std::printf("%s: %.1f-%.1f frames/s wall, %.2f-%.2f CPU ms/frame, free-core %.1f-%.1f frames/s\n",
                anchor.c_str(), fps[0].lo, fps[0].hi, cpu[0].lo, cpu[0].hi, free_core[0].lo, free_core[0].hi);
    std::printf("ratio (%s time / current time): wall %.2f-%.2f, CPU %.2f-%.2f\n", anchor.c_str(), ratio_wall.lo,
                ratio_wall.hi, ratio_cpu.lo, ratio_cpu.hi);
    std::printf("error: %zu bytes of the CSVs differ (0 = identical output)\n", worst_diff);
  }
  std::printf("last run's own lines:\n%s\n", timings.c_str());
  return worst_diff == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<long> sizes{1024, 2048}, frames{200, 50}, threads{1, 2};
  long distinct = 12, reps = 5;
  double noise = 2.5;
  bool raw = false, frames_given = false, distinct_given = false, threads_given = false;
  std::string threshold = "90", cli, baseline, extra, cli_extra, anchor = "a4f1e1a";
  fs::path base = fs::temp_directory_path() / "forcescape_bench_imaging";
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--raw") {
      raw = true;
      continue;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "option %s needs a value\n", k.c_str());
      return 2;
    }
    const std::string v = argv[++i];
    if (k == "--sizes" || k == "--size") sizes = parse_list(v);
    else if (k == "--frames") frames = parse_list(v), frames_given = true;
    else if (k == "--threads") threads = parse_list(v), threads_given = true;
    else if (k == "--distinct") distinct = std::stol(v), distinct_given = true;
    else if (k == "--dir") base = v;
    else if (k == "--threshold") threshold = v;
    else if (k == "--noise") noise = std::stod(v);
    else if (k == "--cli") cli = v;
    else if (k == "--baseline") baseline = v;
    else if (k == "--reps") reps = std::stol(v);
    else if (k == "--extra") extra = v;
    else if (k == "--cli-extra") cli_extra = v;
    else if (k == "--baseline-name") anchor = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  io::set_log_level(io::LogLevel::warn);
  if (!cli.empty()) {
    const long s = sizes.front();
    const long n = frames_given ? frames.front() : 40;
    const long t = threads_given ? threads.front() : 2;
    if (!distinct_given) distinct = n;
    char name[96];
    std::snprintf(name, sizeof name, "png_%ld_n%ld_d%ld_noise%g", s, n, distinct, noise);
    const fs::path dir = base / name;
    make_frames(dir, s, n, distinct, noise);
    return end_to_end(cli, baseline, dir, n, t, reps, split_words(extra), split_words(cli_extra), anchor,
                      base / "e2e");
  }
  // cores: CPU time the process got / wall time (how much of the machine it had);
  // free-core rate: threads / (CPU time per frame), the rate with the cores to itself.
  std::printf("%-6s %-7s %-4s %9s %6s %10s %9s %11s %12s %8s\n", "size", "threads", "w2",
              "frames/s", "cores", "free-core", "decode", "preprocess", "persistence", "W2");
  std::printf("%-6s %-7s %-4s %9s %6s %10s %9s %11s %12s %8s\n", "", "", "", "(wall)", "got",
              "frames/s", "ms/frame", "ms/frame", "ms/frame", "ms/frame");
  for (std::size_t si = 0; si < sizes.size(); ++si) {
    const long s = sizes[si];
    const long n = frames[std::min(si, frames.size() - 1)];
    char name[96];
    std::snprintf(name, sizeof name, "png_%ld_n%ld_d%ld_noise%g", s, n, distinct, noise);
    const fs::path dir = base / name;
    make_frames(dir, s, n, distinct, noise);
    auto src = imaging::open_frames(dir.string(), imaging::ChannelMix{});
    for (long t : threads)
      for (bool w2 : {false, true}) {
        imaging::ImageSeriesOptions o;
        o.pre.threshold = imaging::Threshold::parse(raw ? "none" : threshold);
        if (raw) {
          o.pre.rescale = imaging::Rescale::none;
          o.pre.close_radius = 0;
        }
        o.threads = static_cast<int>(t);
        o.w2 = w2;
        o.progress = false;
        o.max_frames = n;
        std::int64_t rows = 0;
        const double cpu0 = fb::cpu_seconds(fb::rusage_of(RUSAGE_SELF));
        const auto sum = imaging::run_image_series(*src, o, [&](const imaging::FrameRow&) { ++rows; });
        const double cpu = fb::cpu_seconds(fb::rusage_of(RUSAGE_SELF)) - cpu0;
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
