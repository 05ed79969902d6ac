// Benchmark of imaging::image_measures (mean brightness and mean G^2, whole region and per
// slab: issue 16.1) on synthetic photoelastic 8-bit frames (datasets_synthetic's renderer,
// a fresh noise seed per frame), against its anchor in the same run on the same files:
// OpenCV-Python (cv2_image_measures.py: cv2.Sobel ksize 3 / 8 in float32, numpy masked
// means and bincount slabs, one OpenCV thread), the computation a lab's pipeline runs.
// Frames are decoded before the clock on both sides; each side's CPU time (user + system
// of its process) per repetition, alternating ours and the anchor's `--reps` times; prints
// the load average, the ranges of ms per frame, the ratio (anchor / ours) and the error
// (the largest relative difference of any value: float32 G^2 summed in another order).
//
// usage: bench_image_measures --script bench/imaging/cv2_image_measures.py
//            [--python /usr/bin/python3] [--size 1024] [--frames 10] [--reps 5]
//            [--slabs 8] [--axis x] [--dir DIR]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "forcescape/imaging/image_io.hpp"
#include "forcescape/imaging/image_measures.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "forcescape/synthetic/photoelastic.hpp"
#include "../common/measure.hpp"

namespace fs = std::filesystem;
using namespace forcescape;

namespace {

std::string arg(int argc, char** argv, const std::string& name, const std::string& fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (argv[i] == "--" + name) return argv[i + 1];
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string script = arg(argc, argv, "script", "");
  if (script.empty()) {
    std::fprintf(stderr, "usage: bench_image_measures --script bench/imaging/cv2_image_measures.py [--size 1024] "
                         "[--frames 10] [--reps 5] [--slabs 8] [--axis x] [--python /usr/bin/python3] [--dir DIR]\n");
    return 2;
  }
  const std::string python = arg(argc, argv, "python", "/usr/bin/python3");
  const long size = std::stol(arg(argc, argv, "size", "1024"));
  const long frames = std::stol(arg(argc, argv, "frames", "10"));
  const int reps = std::stoi(arg(argc, argv, "reps", "5"));
  const int slabs = std::stoi(arg(argc, argv, "slabs", "8"));
  const char axis = arg(argc, argv, "axis", "x")[0];
  const fs::path dir = arg(argc, argv, "dir", (fs::temp_directory_path() / "bench_image_measures").string());
  fs::create_directories(dir);

  // Frames: one packing, a fresh noise seed per frame.
  synthetic::PackingOptions po;
  po.n_particles = 400 * (size / 1024) * (size / 1024) + 100;
  po.force_model = synthetic::ForceModel::exponential;
  po.seed = 7;
  const auto packing = synthetic::disk_packing_2d(po);
  std::vector<std::string> files;
  std::vector<imaging::GreyImage> imgs;
  for (long k = 0; k < frames; ++k) {
    synthetic::PhotoelasticOptions o;
    o.width = o.height = size;
    o.noise = 2.5;
    o.seed = static_cast<std::uint64_t>(k + 1);
    const auto f = synthetic::render_photoelastic(packing, o);
    imaging::GreyImage g;
    g.width = f.width, g.height = f.height, g.u8 = f.pixels;
    std::string name = "f";
    name += std::to_string(k);
    files.push_back((dir / (name + ".png")).string());
    imaging::write_png(files.back(), g);
    imgs.push_back(imaging::read_grey_image(files.back()));
  }
  // A region as an apparatus frame has one: a ROI and a circle inside it.
  const long x0 = size / 16, y0 = size / 16, w = size - size / 8, h = size - size / 8;
  const double cx = static_cast<double>(size) / 2, cy = static_cast<double>(size) / 2, r = 0.4 * static_cast<double>(size);
  imaging::PreprocessOptions pre;
  pre.roi = imaging::Roi{x0, y0, w, h};
  pre.mask_circle = imaging::MaskCircle{cx, cy, r};
  const std::string roi = std::to_string(x0) + "," + std::to_string(y0) + "," + std::to_string(w) + "," + std::to_string(h);
  char circle[96];
  std::snprintf(circle, sizeof circle, "%.17g,%.17g,%.17g", cx, cy, r);

  std::vector<double> ours_ms, anchor_ms;
  std::vector<std::vector<double>> ours(static_cast<std::size_t>(frames)), anchor;
  double load_lo = 1e9, load_hi = 0;
  for (int rep = 0; rep < reps; ++rep) {
    const double load = bench::load_average();
    load_lo = std::min(load_lo, load), load_hi = std::max(load_hi, load);
    const double t0 = bench::process_cpu_seconds();
    for (long k = 0; k < frames; ++k) {
      const auto m = imaging::image_measures(imgs[static_cast<std::size_t>(k)], pre, slabs, axis);
      auto& v = ours[static_cast<std::size_t>(k)];
      v = {m.mean_brightness, m.mean_g2};
      v.insert(v.end(), m.slab_brightness.begin(), m.slab_brightness.end());
      v.insert(v.end(), m.slab_g2.begin(), m.slab_g2.end());
    }
    ours_ms.push_back(1e3 * (bench::process_cpu_seconds() - t0) / static_cast<double>(frames));
    // The anchor, one repetition per process (its import and decoding are outside its clock).
    std::string cmd = python + " '" + script + "' --reps 1 --roi " + roi + " --circle " + circle + " --slabs " +
                      std::to_string(slabs) + " --axis " + std::string(1, axis);
    for (const auto& f : files) cmd += " '" + f + "'";
    const fs::path out = dir / "anchor.txt";
    if (std::system((cmd + " > '" + out.string() + "'").c_str()) != 0) {
      std::fprintf(stderr, "anchor failed: %s\n", cmd.c_str());
      return 1;
    }
    std::ifstream in(out);
    std::string line;
    anchor.clear();
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string tag;
      ls >> tag;
      if (tag == "cpu") {
        int i = 0;
        double s = 0;
        ls >> i >> s;
        anchor_ms.push_back(1e3 * s / static_cast<double>(frames));
      } else if (tag == "frame") {
        int k = 0;
        ls >> k;
        std::vector<double> v;
        std::string x;
        while (ls >> x) v.push_back(std::stod(x));
        anchor.push_back(v);
      }
    }
  }
  double err = 0;
  long compared = 0;
  for (long k = 0; k < frames && static_cast<std::size_t>(k) < anchor.size(); ++k) {
    const auto& a = anchor[static_cast<std::size_t>(k)];
    const auto& o = ours[static_cast<std::size_t>(k)];
    if (a.size() != o.size()) {
      std::fprintf(stderr, "frame %ld: %zu anchor values, %zu ours\n", k, a.size(), o.size());
      return 1;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (std::isnan(a[i]) != std::isnan(o[i])) err = INFINITY;
      else if (!std::isnan(a[i]) && a[i] != 0) err = std::max(err, std::abs(o[i] - a[i]) / std::abs(a[i]));
      ++compared;
    }
  }
  const auto [olo, ohi] = std::minmax_element(ours_ms.begin(), ours_ms.end());
  const auto [alo, ahi] = std::minmax_element(anchor_ms.begin(), anchor_ms.end());
  std::printf("image_measures: %ld frames of %ldx%ld (ROI %s, circle r = %.0f, %d slabs along %c), %d reps "
              "alternated, load %.1f-%.1f\n",
              frames, size, size, roi.c_str(), r, slabs, axis, reps, load_lo, load_hi);
  std::printf("  ours (imaging::image_measures)   CPU %.2f-%.2f ms/frame\n", *olo, *ohi);
  std::printf("  anchor (OpenCV-Python cv2.Sobel) CPU %.2f-%.2f ms/frame\n", *alo, *ahi);
  std::printf("  ratio anchor/ours %.2f-%.2f (best %.2f); error: largest relative difference %.3g over %ld values\n",
              *alo / *ohi, *ahi / *olo, *alo / *olo, err, compared);
  return err < 1e-9 ? 0 : 1;
}
