// Run time against error for the knobs that trade accuracy for speed (issue 8, part 1):
// spatial downscale of frames, a persistence cutoff epsilon (with its bounds checked),
// the approximate-distance error parameter, a force cutoff on contacts, float vs double
// input. Writes the Markdown of docs/performance.md to stdout and one SVG plot per knob to
// the figure directory; the error of each row is measured against the exact result on the
// same input, and the anchor (GUDHI, Hera, POT) is timed on the same input in the same run
// where one exists (anchors.hpp). Inputs: the real PeGS Step09 frames
// (../shared/data/photoelastic/pegs2_step09) and LIGGGHTS dump A_mu0 (../shared/data/dem)
// when present, and seeded synthetic frames, fields and packings.
//
// Usage: bench_performance_tables [shared-data-dir] [figure-dir] [figure-link-prefix]
//        (defaults ../shared/data, docs/performance, performance/)

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "../common/measure.hpp"
#include "anchors.hpp"
#include "distance_test_util.hpp"  // tests/distances: the smoothed-noise frame pairs of bench_distances
#include "forcescape/dem/column_map.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/lammps_import.hpp"
#include "forcescape/imaging/image_io.hpp"
#include "forcescape/imaging/preprocess.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "forcescape/synthetic/photoelastic.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "forcescape/topology/measures.hpp"
#include "forcescape/topology/wasserstein.hpp"
#include "forcescape/plot/svg_chart.hpp"

using namespace forcescape;
using perf::time_ms;
namespace fs = std::filesystem;

namespace {

std::string g_fig_dir = "docs/performance", g_fig_link = "performance/";

topology::Diagram cubical(const imaging::GreyImage& g) {
  topology::CubicalOptions o;
  o.dims = {0, 1};
  o.threads = 1;
  if (g.bits == 8)
    return topology::cubical_persistence(topology::GridView<std::uint8_t>{g.u8.data(), g.width, g.height, 1}, o);
  return topology::cubical_persistence(topology::GridView<std::uint16_t>{g.u16.data(), g.width, g.height, 1}, o);
}

std::vector<double> as_double(const imaging::GreyImage& g) {
  std::vector<double> v(static_cast<std::size_t>(g.size()));
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = g.bits == 8 ? g.u8[i] : g.u16[i];
  return v;
}

double rel(double a, double ref) { return ref == 0 ? std::fabs(a) : std::fabs(a - ref) / std::fabs(ref); }

// Short number for table cells.
std::string num(double v, const char* f = "%.3g") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
// Milliseconds with 3 significant digits (at least one decimal below 100 ms).
std::string ms_cell(double ms) {
  if (ms >= 100) return num(ms, "%.0f");
  if (ms >= 10) return num(ms, "%.1f");
  if (ms >= 1) return num(ms, "%.2f");
  return num(ms, "%.3f");
}
std::string ratio_cell(double r) { return r >= 10 ? num(r, "%.0fx") : num(r, "%.1fx"); }

// Range of the anchor / forcescape time ratios of a table, for its summary line.
struct Ratios {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  double worst_diff = 0;  // largest disagreement (distance anchors)
  std::size_t n = 0, disagree = 0;
  void add(double r) {
    if (!std::isfinite(r)) return;
    lo = std::min(lo, r), hi = std::max(hi, r), ++n;
  }
  std::string range() const { return n == 0 ? "-" : ratio_cell(lo) + " .. " + ratio_cell(hi); }
};

// Writes the chart and the Markdown image link with its caption.
void figure(const plot::Chart& c, const std::string& name, const std::string& caption) {
  double floor = 0;
  plot::write_svg(c, g_fig_dir + "/" + name + ".svg", &floor);
  std::printf("![%s](%s%s.svg)\n\n", c.title.c_str(), g_fig_link.c_str(), name.c_str());
  std::printf("*Figure: %s", caption.c_str());
  if (floor > 0)
    std::printf(" Errors that are exactly 0 cannot sit on the log axis: they are drawn as hollow "
                "markers on the dotted line at %s.", num(floor, "%.0e").c_str());
  std::printf("*\n\n");
}

struct Input {
  std::string name;
  imaging::GreyImage img;
  bool real = false;
};

std::vector<Input> frames(const std::string& data) {
  std::vector<Input> out;
  const fs::path dir = fs::path(data) / "photoelastic" / "pegs2_step09";
  if (fs::is_directory(dir)) {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".jpg") files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) out.push_back({fs::path(f).filename().string(), imaging::read_grey_image(f), true});
  }
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    synthetic::PackingOptions po;
    po.n_particles = 600;
    po.seed = 7;  // one packing, four noise realisations: a slowly changing "sequence"
    synthetic::PhotoelasticOptions fo;
    fo.width = 640;
    fo.height = 640;
    fo.seed = seed;
    auto fr = synthetic::render_photoelastic(synthetic::disk_packing_2d(po), fo);
    imaging::GreyImage g;
    g.width = fr.width;
    g.height = fr.height;
    g.u8 = fr.pixels;
    out.push_back({"synthetic-" + std::to_string(seed), g, false});
  }
  return out;
}

// Consecutive frames of one sequence (real frames with real, synthetic with synthetic).
std::vector<std::pair<std::size_t, std::size_t>> pairs(const std::vector<Input>& in, std::size_t per_group) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::size_t real = 0, syn = 0;
  for (std::size_t k = 0; k + 1 < in.size(); ++k) {
    if (in[k].real != in[k + 1].real) continue;
    std::size_t& n = in[k].real ? real : syn;
    if (n++ < per_group) out.emplace_back(k, k + 1);
  }
  return out;
}

double w2(const topology::Diagram& a, const topology::Diagram& b, int dim, double rel_error = 0) {
  topology::WassersteinOptions o;
  o.rel_error = rel_error;
  return topology::wasserstein(a, b, dim, o).value;
}

topology::Diagram drop_below(const topology::Diagram& d, double eps) {
  topology::Diagram e = d;
  e.points.clear();
  for (const auto& p : d.points)
    if (p.lifespan() >= eps) e.points.push_back(p);
  return e;
}

// ------------------------------------------------------------------------ downscale
void downscale_table(const std::vector<Input>& in) {
  std::printf("## Spatial downscale of frames\n\n");
  std::printf("Preprocessing as the thesis (threshold 90, per-frame rescale, closing R = 2), then an\n"
              "integer area-mean downscale, then cubical persistence (dims 0, 1; one thread). Error:\n"
              "relative error of TP0, TP1 and of the W2 series between consecutive frames (dim 1)\n"
              "against the full-resolution result on the same frames (mean over frames / pairs).\n"
              "Anchor: GUDHI's Bitmap_cubical_complex + Persistent_cohomology (Z/2) on the same\n"
              "preprocessed, downscaled frames (build + persistence; forcescape's persistence-only time\n"
              "is the column before it); \"agrees\" = the same diagram, point for point, on every frame.\n\n");
  std::printf("| input | factor | size | time / frame (ms) | of it persistence (ms) | TP0 rel. error | TP1 rel. error | W2_1 series rel. error | anchor | anchor time / frame (ms) | anchor / forcescape persistence | anchor agrees |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  plot::Chart ch;
  ch.title = "Spatial downscale: time per frame against error";
  ch.xlabel = "CPU time per frame, preprocessing + persistence (ms)";
  ch.ylabel = "relative error vs full resolution";
  ch.logx = true;
  std::size_t colour = 0;
  Ratios ratios;
  for (bool real : {true, false}) {
    std::vector<const Input*> seq;
    for (const auto& i : in)
      if (i.real == real) seq.push_back(&i);
    if (seq.size() < 2) continue;
    const std::string label = real ? "PeGS Step09" : "synthetic 640x640";
    plot::Series s0{label + ": TP0", plot::palette(colour)}, s1{label + ": TP1", plot::palette(colour)},
        sw{label + ": W2_1 series", plot::palette(colour)};
    s0.marker = 'o', s1.marker = 's', sw.marker = '^';
    s1.dashed = true;
    std::vector<topology::Diagram> full;
    for (int factor : {1, 2, 4, 8}) {
      imaging::PreprocessOptions pre;
      pre.downscale = factor;
      std::vector<topology::Diagram> ds;
      double ms = 0, ms_pers = 0, ms_gudhi = 0;
      bool agrees = true;
      std::int64_t w = 0, h = 0;
      for (const auto* f : seq) {
        topology::Diagram d;
        ms += time_ms([&] {
          auto p = imaging::preprocess(f->img, pre);
          w = p.width;
          h = p.height;
          d = cubical(p);
        });
        const auto p = imaging::preprocess(f->img, pre);
        ms_pers += time_ms([&] { d = cubical(p); });
        const auto g = perf::gudhi_cubical(as_double(p), p.width, p.height, {0, 1}, d);
        ms_gudhi += g.ms;
        agrees = agrees && g.agrees;
        ds.push_back(std::move(d));
      }
      if (factor == 1) full = ds;
      double e0 = 0, e1 = 0, ew = 0;
      for (std::size_t k = 0; k < ds.size(); ++k) {
        e0 += rel(topology::total_persistence(ds[k], 0), topology::total_persistence(full[k], 0));
        e1 += rel(topology::total_persistence(ds[k], 1), topology::total_persistence(full[k], 1));
        if (k > 0) ew += rel(w2(ds[k - 1], ds[k], 1), w2(full[k - 1], full[k], 1));
      }
      const double n = static_cast<double>(ds.size());
      std::printf("| %s (%zu frames) | %d | %lldx%lld | %s | %s | %.3g | %.3g | %.3g | GUDHI | %s | %s | %s |\n",
                  label.c_str(), seq.size(), factor, static_cast<long long>(w), static_cast<long long>(h),
                  ms_cell(ms / n).c_str(), ms_cell(ms_pers / n).c_str(), e0 / n, e1 / n, ew / (n - 1),
                  ms_cell(ms_gudhi / n).c_str(), ratio_cell(ms_gudhi / ms_pers).c_str(), agrees ? "yes" : "**NO**");
      ratios.add(ms_gudhi / ms_pers);
      ratios.disagree += !agrees;
      for (auto* s : {&s0, &s1, &sw}) s->x.push_back(ms / n);
      s0.y.push_back(e0 / n);
      s1.y.push_back(e1 / n);
      sw.y.push_back(ew / (n - 1));
      if (factor == 1)
        ch.vlines.push_back({ms_gudhi / n, "GUDHI persistence alone at full resolution, " + label,
                             plot::palette(colour)});
    }
    ch.series.insert(ch.series.end(), {s0, s1, sw});
    ++colour;
  }
  std::printf("\nAnchor: GUDHI takes %s the time of forcescape's persistence on the same frames;\n"
              "its diagrams are %s.\n\n",
              ratios.range().c_str(), ratios.disagree ? "**not** all identical to forcescape's" : "identical to forcescape's on every frame");
  figure(ch, "downscale",
         "one point per factor (1, 2, 4, 8 from right to left), three error measures per input; the "
         "dashed vertical lines are GUDHI's time for the persistence alone at full resolution "
         "(no preprocessing), on the same frames.");
}

// ------------------------------------------------------------------------ eps cutoff
void cutoff_table(const std::vector<Input>& in) {
  std::printf("## Persistence cutoff epsilon (drop points of lifespan < eps)\n\n");
  std::printf("Bounds (checked on every row): dropping points of lifespan < eps changes TP_d by the sum\n"
              "of the dropped lifespans, <= eps * dropped; matching every dropped point to the diagonal\n"
              "gives W_q(D, D_eps) <= (sum (L_i/2)^q)^(1/q) <= (eps/2) * dropped^(1/q); for a pair of\n"
              "frames |W_q(A_eps, B_eps) - W_q(A, B)| <= W_q(A, A_eps) + W_q(B, B_eps) (triangle\n"
              "inequality). Time: exact W2 between consecutive frames (A, B) after the cutoff. Anchor:\n"
              "POT's exact W2 (ot.emd2 on gudhi.wasserstein's dense cost matrix, python3-pot 0.8.2) on\n"
              "the same cut pair (A_eps, B_eps); \"anchor vs forcescape\" = |POT - ours| / ours.\n\n");
  std::printf("| input | dim | eps (grey levels) | points kept (A) | dTP (A) / bound | W2(A, A_eps) / bound | W2 pair time (ms) | W2 pair rel. error | bounds hold | anchor | anchor time (ms) | anchor / forcescape | anchor vs forcescape |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<topology::Diagram> ds;
  for (const auto& f : in) ds.push_back(cubical(imaging::preprocess(f.img, {})));
  struct Row {
    std::string name;
    int dim;
    double eps;
    std::size_t kept, total;
    double dtp, tp_bound, wa, w_bound, ms, err, value;
    bool ok;
    std::size_t pot;
  };
  std::vector<Row> rows;
  perf::PotBatch pot;
  for (auto [k, k1] : pairs(in, 1))
    for (int dim : {0, 1}) {
      const auto& A = ds[k];
      const auto& B = ds[k1];
      const double exact = w2(A, B, dim);
      for (double eps : {0.0, 1.0, 2.0, 5.0, 10.0, 20.0}) {
        auto Ae = drop_below(A, eps), Be = drop_below(B, eps);
        std::size_t dropped = 0;
        double sq = 0;
        for (const auto& p : A.points)
          if (p.dim == dim && p.lifespan() < eps) ++dropped, sq += (p.lifespan() / 2) * (p.lifespan() / 2);
        const double dtp = std::fabs(topology::total_persistence(A, dim) - topology::total_persistence(Ae, dim));
        const double tp_bound = eps * static_cast<double>(dropped);
        const double wa = w2(A, Ae, dim), wb = w2(B, Be, dim);
        const double w_bound = std::sqrt(sq);
        double approx = 0;
        const double ms = time_ms([&] { approx = w2(Ae, Be, dim); });
        const bool ok = dtp <= tp_bound * (1 + 1e-12) + 1e-9 && wa <= w_bound * (1 + 1e-9) + 1e-12 &&
                        w_bound <= eps / 2 * std::sqrt(static_cast<double>(dropped)) + 1e-12 &&
                        std::fabs(approx - exact) <= (wa + wb) * (1 + 1e-9) + 1e-9;
        rows.push_back({in[k].name + " -> " + in[k1].name, dim, eps, Ae.count(dim), A.count(dim), dtp, tp_bound,
                        wa, w_bound, ms, rel(approx, exact), approx, ok, pot.add(Ae, Be, dim)});
      }
    }
  pot.run();
  plot::Chart ch;
  ch.title = "Persistence cutoff: W2 pair time against error";
  ch.xlabel = "CPU time of the exact W2 of the cut pair (ms)";
  ch.ylabel = "W2 pair relative error vs no cutoff";
  ch.logx = true;
  std::map<std::string, std::size_t> series;
  Ratios ratios;
  for (const auto& r : rows) {
    const auto& a = pot[r.pot];
    if (a.ok) ratios.add(a.ms / r.ms), ratios.worst_diff = std::max(ratios.worst_diff, rel(a.value, r.value));
    std::printf("| %s | %d | %g | %zu of %zu | %.4g / %.4g | %.4g / %.4g | %s | %.3g | %s | POT exact | %s | %s | %s |\n",
                r.name.c_str(), r.dim, r.eps, r.kept, r.total, r.dtp, r.tp_bound, r.wa, r.w_bound,
                ms_cell(r.ms).c_str(), r.err, r.ok ? "yes" : "**NO**", a.ok ? ms_cell(a.ms).c_str() : "-",
                a.ok ? ratio_cell(a.ms / r.ms).c_str() : "-", a.ok ? num(rel(a.value, r.value), "%.1e").c_str() : "-");
    const std::string key = r.name + ", dim " + std::to_string(r.dim);
    if (!series.count(key)) {
      series[key] = ch.series.size();
      plot::Series s{key, plot::palette(ch.series.size())};
      s.marker = r.dim == 0 ? 'o' : 's';
      s.dashed = r.dim == 1;
      ch.series.push_back(s);
    }
    auto& s = ch.series[series[key]];
    s.x.push_back(r.ms);
    s.y.push_back(r.err);
  }
  if (!pot.status().empty()) std::printf("\nPOT did not run: `%s`.\n", pot.status().c_str());
  if (ratios.n)
    std::printf("\nAnchor: POT's exact W2 takes %s the time of forcescape's on the same cut pairs (the\n"
                "small ratios are the pairs of a few points, where both are start-up costs); largest\n"
                "difference of the values %.1e relative.\n",
                ratios.range().c_str(), ratios.worst_diff);
  std::printf("\n");
  figure(ch, "eps_cutoff",
         "one point per eps (0, 1, 2, 5, 10, 20 grey levels; larger eps = fewer points = faster), one "
         "series per frame pair and dimension.");
}

// ------------------------------------------------------------------------ approximate W2
struct DistPair {
  std::string name;
  topology::Diagram a, b;
  int dim;
  bool hera = true;  // Hera at every rel_error > 0
};

void approx_table(const std::vector<Input>& in) {
  std::printf("## Approximate distance (--rel-error)\n\n");
  // The inputs: small real and synthetic pairs (as the pipeline sees them), then large noisy
  // ones (10^4 .. 5 * 10^4 points) where the approximation has something to cut.
  std::vector<DistPair> P;
  for (auto [k, k1] : pairs(in, 1)) {
    auto A = cubical(imaging::preprocess(in[k].img, {})), B = cubical(imaging::preprocess(in[k1].img, {}));
    const std::string n = in[k].name + " -> " + in[k1].name;
    P.push_back({n, A, B, 0});
    if (in[k].real) P.push_back({n, A, B, 1});
  }
  {  // raw synthetic photoelastic frames with strong sensor noise: 8-bit, many duplicate points
    synthetic::PackingOptions po;
    po.n_particles = 600;
    po.seed = 7;
    const auto pk = synthetic::disk_packing_2d(po);
    topology::Diagram d[2];
    for (int s = 0; s < 2; ++s) {
      synthetic::PhotoelasticOptions fo;
      fo.width = fo.height = 640;
      fo.seed = static_cast<std::uint64_t>(s + 1);
      fo.noise = 12;
      fo.blur_radius = 0;
      const auto fr = synthetic::render_photoelastic(pk, fo);
      topology::CubicalOptions co;
      co.dims = {0};
      co.threads = 1;
      d[s] = topology::cubical_persistence(topology::GridView<std::uint8_t>{fr.pixels.data(), fr.width, fr.height, 1}, co);
    }
    P.push_back({"noisy raw synthetic 640x640 (noise 12), seed 1 -> 2", d[0], d[1], 0, false});
  }
  for (int side : {640, 1700}) {  // bench_distances' "frames": smoothed noise, 5% change
    std::mt19937_64 rng(1);
    const auto [f0, f1] = fstest::frame_pair(rng, side, 0.05);
    topology::CubicalOptions co;
    co.dims = {0};
    co.threads = 1;
    auto a = topology::cubical_persistence(topology::GridView<float>{f0.data(), side, side, 1}, co);
    auto b = topology::cubical_persistence(topology::GridView<float>{f1.data(), side, side, 1}, co);
    P.push_back({"smoothed-noise float frames " + std::to_string(side) + "^2, 5% change", a, b, 0, side <= 640});
  }
  std::size_t max_hera = 0;
  for (const auto& p : P)
    if (p.hera) max_hera = std::max(max_hera, p.a.count(p.dim) + p.b.count(p.dim));

  std::printf("W2 between consecutive frames; error = (value - exact) / exact, the guarantee is exact <=\n"
              "value <= (1 + rel_error) * exact. The approximate mode is the exact solver stopped early:\n"
              "each certification round (see docs/distances.md) yields a feasible matching (upper bound)\n"
              "and a feasible dual (lower bound), and it stops at the first round with upper <= (1 +\n"
              "rel_error) * lower. On diagrams of a few hundred points the first round is already\n"
              "optimal (the sparse nearest-neighbour graph holds the optimal matching), so every\n"
              "rel_error returns the exact value in the exact time: the first rows. Only larger,\n"
              "noisier pairs (10^4 .. 10^5 points) need repair rounds that the approximation can skip.\n"
              "Times: CPU, median of 3 runs taken in turn over the rel_errors of a pair. Anchors: POT\n"
              "exact (rel_error 0, pairs of <= 3,000 points; |POT - ours| / ours) and Hera's auction\n"
              "(hera::wasserstein_dist, delta = rel_error; its actual error against our exact value), on\n"
              "the same pair in the same run, on the pairs of up to %zu points (A + B): Hera's time grows\n"
              "fast with the size (the 14k-point rows) and it did not finish a 50,000-point frame pair in\n"
              "1,500 s (docs/distances.md), so the larger pairs have no anchor; POT's dense matrix would\n"
              "need gigabytes beyond a few thousand points.\n\n",
              max_hera);
  std::printf("| input | dim | points (A + B) | rel_error | time (ms) | time / exact time | actual rel. error | certified (upper / lower - 1) | rounds | searches | guarantee holds | anchor | anchor time (ms) | anchor / forcescape | anchor rel. error vs exact |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  plot::Chart ch;
  ch.title = "Approximate W2: time against actual error, forcescape and Hera";
  ch.xlabel = "CPU time of one W2 (ms)";
  ch.ylabel = "actual relative error (value / exact - 1)";
  ch.logx = true;
  const std::vector<double> rel_errors{0, 1e-4, 1e-3, 1e-2, 1e-1};
  struct Row {
    std::size_t pair;
    double e, ms, v, lower, upper;
    std::size_t rounds, searches;
  };
  std::vector<Row> rows;
  std::vector<double> exact(P.size());
  perf::PotBatch pot;
  std::vector<std::ptrdiff_t> pot_idx(P.size(), -1);
  for (std::size_t i = 0; i < P.size(); ++i) {
    const auto& p = P[i];
    // Three rounds over the rel_errors (interleaved, so that a change of the machine's load
    // hits every rel_error alike), then the median per rel_error.
    std::vector<std::vector<double>> t(rel_errors.size());
    std::vector<topology::DistanceResult> res(rel_errors.size());
    std::vector<topology::WassersteinStats> st(rel_errors.size());
    for (int rep = 0; rep < 3; ++rep)
      for (std::size_t j = 0; j < rel_errors.size(); ++j) {
        topology::WassersteinOptions o;
        o.rel_error = rel_errors[j];
        const double t0 = forcescape::bench::process_cpu_seconds();
        res[j] = topology::wasserstein(p.a, p.b, p.dim, o);
        t[j].push_back(1e3 * (forcescape::bench::process_cpu_seconds() - t0));
        st[j] = topology::last_wasserstein_stats();
      }
    for (std::size_t j = 0; j < rel_errors.size(); ++j) {
      std::sort(t[j].begin(), t[j].end());
      rows.push_back({i, rel_errors[j], t[j][1], res[j].value, res[j].lower, res[j].upper, st[j].rounds, st[j].searches});
    }
    exact[i] = res[0].value;
    if (p.a.count(p.dim) + p.b.count(p.dim) <= 3000) pot_idx[i] = static_cast<std::ptrdiff_t>(pot.add(p.a, p.b, p.dim));
  }
  pot.run();
  std::vector<plot::Series> ours(P.size()), hera(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) {
    ours[i] = {"forcescape: " + P[i].name + " (dim " + std::to_string(P[i].dim) + ")", plot::palette(i)};
    hera[i] = {"Hera: same pair", plot::palette(i)};
    hera[i].dashed = true;
    hera[i].marker = '^';
  }
  double exact_ms = 0;
  Ratios hera_ratios;
  double worst_ratio = 0;  // max over rows of actual error / rel_error
  double best_saving = 0;  // 1 - min time / exact time
  std::vector<std::string> best(P.size());
  std::vector<double> best_ms(P.size(), std::numeric_limits<double>::infinity());
  for (const auto& r : rows) {
    const auto& p = P[r.pair];
    const double ex = exact[r.pair];
    if (r.e == 0) exact_ms = r.ms;
    const double err = ex > 0 ? r.v / ex - 1 : 0;
    const bool ok = r.v <= (1 + r.e) * ex * (1 + 1e-12) && r.v >= ex * (1 - 1e-12) && r.lower <= ex * (1 + 1e-12) &&
                    r.upper <= (1 + r.e) * r.lower * (1 + 1e-12) + 1e-300;
    std::string anchor = "-", ams = "-", aratio = "-", aerr = "-";
    const std::size_t npts = p.a.count(p.dim) + p.b.count(p.dim);
    if (r.e == 0 && pot_idx[r.pair] < 0) {
      anchor = "- (POT not run: " + std::to_string((npts + 500) / 1000) + "k points)";
    } else if (r.e == 0) {
      const auto& a = pot[static_cast<std::size_t>(pot_idx[r.pair])];
      anchor = "POT exact";
      if (a.ok) ams = ms_cell(a.ms), aratio = ratio_cell(a.ms / r.ms), aerr = num(rel(a.value, ex), "%.1e");
      else ams = a.note.empty() ? "not run" : a.note;
    } else if (r.e > 0 && p.hera) {
      const auto a = perf::hera_w2(p.a, p.b, p.dim, r.e, 300);
      anchor = "Hera delta " + num(r.e, "%g");
      if (a.ok) {
        ams = ms_cell(a.ms), aratio = ratio_cell(a.ms / r.ms), aerr = num(ex > 0 ? a.value / ex - 1 : 0, "%.2e");
        hera_ratios.add(a.ms / r.ms);
        hera[r.pair].x.push_back(a.ms);
        hera[r.pair].y.push_back(ex > 0 ? a.value / ex - 1 : 0);
      } else {
        ams = a.note;
      }
    } else if (r.e > 0) {
      anchor = "- (Hera not run: " + std::to_string((npts + 500) / 1000) + "k points)";
    }
    std::printf("| %s | %d | %zu + %zu | %g | %s | %.2f | %.3g | %.3g | %zu | %zu | %s | %s | %s | %s | %s |\n",
                p.name.c_str(), p.dim, p.a.count(p.dim), p.b.count(p.dim), r.e, ms_cell(r.ms).c_str(),
                r.ms / exact_ms, err, r.lower > 0 ? r.upper / r.lower - 1 : 0.0, r.rounds, r.searches,
                ok ? "yes" : "**NO**",
                anchor.c_str(), ams.c_str(), aratio.c_str(), aerr.c_str());
    ours[r.pair].x.push_back(r.ms);
    ours[r.pair].y.push_back(err);
    if (r.e > 0) {
      worst_ratio = std::max(worst_ratio, err / r.e);
      if (npts > 10000) best_saving = std::max(best_saving, 1 - r.ms / exact_ms);
      if (r.ms < best_ms[r.pair]) {
        best_ms[r.pair] = r.ms;
        char b[256];
        std::snprintf(b, sizeof b, "rel_error %g: %s ms, %.2fx the exact %s ms, actual error %.2g", r.e,
                      ms_cell(r.ms).c_str(), r.ms / exact_ms, ms_cell(exact_ms).c_str(), err);
        best[r.pair] = b;
      }
    }
  }
  if (!pot.status().empty()) std::printf("\nPOT did not run: `%s`.\n", pot.status().c_str());
  std::printf("\nReading it: the fastest approximate run of each large pair (> 10^4 points):\n\n");
  for (std::size_t i = 0; i < P.size(); ++i)
    if (P[i].a.count(P[i].dim) + P[i].b.count(P[i].dim) > 10000)
      std::printf("- %s: %s.\n", P[i].name.c_str(), best[i].c_str());
  std::printf("\nThe actual error is at most %.2g times the requested rel_error (the certified bound, the\n"
              "column before the rounds, is what is guaranteed). The saving is the skipped certification\n"
              "rounds and their shortest-path searches (\"searches\": a count of work, free of the machine's\n"
              "noise), at most %.0f%% of the exact time on the large pairs here: most of the time is the\n"
              "first solve, which the approximate mode does exactly as the exact one (differences of ~10%%\n"
              "between rows with the same rounds and searches are the noise of the loaded machine). Hera at\n"
              "the same delta takes %s forcescape's time on the same pairs.\n",
              worst_ratio, 100 * best_saving, hera_ratios.range().c_str());
  std::printf("\n");
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (P[i].a.count(P[i].dim) + P[i].b.count(P[i].dim) < 200) continue;  // dim-1 toy pair: nothing to see
    ch.series.push_back(ours[i]);
    if (!hera[i].x.empty()) ch.series.push_back(hera[i]);
  }
  figure(ch, "approx_distance",
         "one point per rel_error (0, 1e-4, 1e-3, 1e-2, 1e-1) and pair; forcescape solid with circles, "
         "Hera (delta = the same rel_error) dashed with triangles in the colour of its pair. Pairs "
         "under 200 points are left out of the plot (see the table).");
}

// ------------------------------------------------------------------------ force cutoff
struct ForceCut {
  std::string name;
  std::vector<double> c, ms, e0, e1, gudhi_ms;
};

// One force-cutoff block: rows for c = 0 (the exact reference) and the cutoffs.
Ratios g_force_ratios;

ForceCut force_cutoff_rows(const std::string& name, const topology::WeightedGraph& g, bool three_d) {
  ForceCut out{name, {}, {}, {}, {}, {}};
  double mean = 0;
  for (const auto& e : g.edges) mean += e.weight;
  mean /= static_cast<double>(g.edges.size());
  topology::FlagOptions fo;
  fo.dims = {0, 1};
  topology::Diagram full;
  for (double c : {0.0, 0.1, 0.25, 0.5, 1.0}) {
    topology::WeightedGraph h;
    for (const auto& e : g.edges)
      if (e.weight >= c * mean) h.edges.push_back(e);
    topology::FlagOptions o = fo;
    o.floor = c * mean;
    topology::Diagram d;
    const double ms = time_ms([&] { d = topology::flag_persistence(h, o); });
    if (c == 0) full = d;
    const double cut = c * mean;
    const double d0 = std::fabs(topology::total_persistence(d, 0) - topology::total_persistence(full, 0));
    const double d1 = std::fabs(topology::total_persistence(d, 1) - topology::total_persistence(full, 1));
    const double bn = topology::bottleneck(full, d, 1).value;
    const bool ok = d0 <= cut * static_cast<double>(full.count(0)) * (1 + 1e-9) + 1e-300 &&
                    d1 <= cut * static_cast<double>(full.count(1)) * (1 + 1e-9) + 1e-300 &&
                    bn <= cut * (1 + 1e-9) + 1e-300;
    const auto a = perf::gudhi_flag(h, {0, 1}, o.floor, d);
    const double e0 = rel(topology::total_persistence(d, 0), topology::total_persistence(full, 0));
    const double e1 = rel(topology::total_persistence(d, 1), topology::total_persistence(full, 1));
    std::printf("| %s | %s | %g | %zu of %zu | %s | %.3g | %.3g | %.3g | %s | GUDHI | %s | %s | %s |\n", name.c_str(),
                three_d ? "3D" : "2D", c, h.edges.size(), g.edges.size(), ms_cell(ms).c_str(), e0, e1,
                c > 0 ? bn / cut : 0.0, ok ? "yes" : "**NO**", ms_cell(a.ms).c_str(), ratio_cell(a.ms / ms).c_str(),
                a.agrees ? "yes" : "**NO**");
    g_force_ratios.add(a.ms / ms);
    g_force_ratios.disagree += !a.agrees;
    out.c.push_back(c), out.ms.push_back(ms), out.e0.push_back(e0), out.e1.push_back(e1), out.gudhi_ms.push_back(a.ms);
  }
  return out;
}

void force_cutoff_table(const std::string& data) {
  std::printf("## Force cutoff on contacts\n\n");
  std::printf("Contact graphs weighted by the normal force: the first frame of the real LIGGGHTS dump\n"
              "pair A_mu0 (../shared/data/dem, 3D, when present) and seeded 2D bidisperse packings\n"
              "(datasets_synthetic, 2500 disks). Contacts with force < c * mean force are dropped (the\n"
              "floor of the filtration is then c * mean). Each point (b, d) becomes (b, max(d, c)) or\n"
              "vanishes when b < c, so |dTP_d| <= c * n_d and the bottleneck distance to the full\n"
              "diagram is <= c (checked on every row). Anchor: GUDHI's Simplex_tree (insert vertices and\n"
              "edges, expansion to triangles) + Persistent_cohomology (Z/2) on the same cut graph with\n"
              "the same floor; \"agrees\" = the same diagram (dims 0, 1), point for point.\n\n");
  std::printf("| input | graph | c (x mean force) | contacts kept | time (ms) | TP0 rel. error | TP1 rel. error | bottleneck_1 / c | bounds hold | anchor | anchor time (ms) | anchor / forcescape | anchor agrees |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<ForceCut> cuts;
  const fs::path a = fs::path(data) / "dem" / "A_mu0" / "A_mu0_particles.dump";
  const fs::path c = fs::path(data) / "dem" / "A_mu0" / "A_mu0_contacts.dump";
  if (fs::exists(a) && fs::exists(c)) {
    dem::DumpPairReader r(a.string(), c.string(),
                          dem::ColumnMap::parse("id1=1,id2=2,fnx=7,fny=8,fnz=9,ftx=10,fty=11,ftz=12"));
    dem::ContactNetwork net;
    if (r.next(net)) {
      topology::WeightedGraph g;
      dem::graph_view(net, {}, g);
      cuts.push_back(force_cutoff_rows("A_mu0 timestep " + std::to_string(net.timestep), g, true));
    }
  }
  for (std::uint64_t seed : {1, 2}) {
    synthetic::PackingOptions po;
    po.seed = seed;
    cuts.push_back(force_cutoff_rows("synthetic 2D seed " + std::to_string(seed),
                                     synthetic::contact_graph(synthetic::disk_packing_2d(po)), false));
  }
  std::printf("\nAnchor: GUDHI takes %s the time of forcescape on the same cut graphs; its diagrams are\n"
              "%s.\n\n",
              g_force_ratios.range().c_str(),
              g_force_ratios.disagree ? "**not** all identical to forcescape's" : "identical to forcescape's on every row");
  plot::Chart ch;
  ch.title = "Force cutoff: time against error";
  ch.xlabel = "CPU time of the flag persistence of the cut graph (ms)";
  ch.ylabel = "relative error of TP vs no cutoff";
  ch.logx = true;
  for (std::size_t i = 0; i < cuts.size(); ++i) {
    plot::Series s0{cuts[i].name + ": TP0", plot::palette(i)}, s1{cuts[i].name + ": TP1", plot::palette(i)};
    s0.x = s1.x = cuts[i].ms;
    s0.y = cuts[i].e0;
    s1.y = cuts[i].e1;
    s1.dashed = true;
    s1.marker = 's';
    ch.series.push_back(s0);
    ch.series.push_back(s1);
  }
  figure(ch, "force_cutoff",
         "one point per cutoff c (0, 0.1, 0.25, 0.5, 1 x mean force; larger c = fewer contacts = "
         "faster), TP0 solid with circles, TP1 dashed with squares.");
}

// ------------------------------------------------------------------------ float vs double
void float_table(const std::vector<Input>& in) {
  std::printf("## Float against double input\n\n");
  std::printf("The squared-gradient field G^2 of each preprocessed frame (imaging::gradient_squared,\n"
              "float) scaled by 1/3 in double (not representable exactly), given to the cubical engine\n"
              "as double and rounded to float (one thread). Error of the float run against the double\n"
              "run. Anchor: GUDHI's Bitmap_cubical_complex on the same double field (GUDHI 3.7.1's\n"
              "Bitmap stores doubles); \"agrees\" = GUDHI's diagram equals the forcescape double\n"
              "diagram point for point.\n\n");
  std::printf("| input | size | time double (ms) | time float (ms) | TP0 rel. error | TP1 rel. error | W2_1(float, double) / TP1 | anchor | anchor time (ms) | anchor / forcescape double | anchor agrees |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  plot::Chart ch;
  ch.title = "Float against double input: time against error";
  ch.xlabel = "CPU time of the cubical persistence (ms)";
  ch.ylabel = "W2_1(float, double) / TP1(double)";
  Ratios ratios;
  for (std::size_t k = 0; k < in.size(); k += 2) {
    auto g = imaging::gradient_squared(imaging::preprocess(in[k].img, {}));
    std::vector<double> d(g.data.size());
    for (std::size_t i = 0; i < d.size(); ++i) d[i] = static_cast<double>(g.data[i]) / 3.0;
    std::vector<float> f(d.begin(), d.end());
    topology::CubicalOptions o;
    o.threads = 1;
    topology::Diagram dd, df;
    const double td = time_ms([&] { dd = topology::cubical_persistence(topology::GridView<double>{d.data(), g.width, g.height, 1}, o); });
    const double tf = time_ms([&] { df = topology::cubical_persistence(topology::GridView<float>{f.data(), g.width, g.height, 1}, o); });
    const double tp1 = topology::total_persistence(dd, 1);
    const double ew = w2(df, dd, 1) / tp1;
    const auto a = perf::gudhi_cubical(d, g.width, g.height, {0, 1}, dd);
    std::printf("| %s | %lldx%lld | %s | %s | %.3g | %.3g | %.3g | GUDHI (double) | %s | %s | %s |\n", in[k].name.c_str(),
                static_cast<long long>(g.width), static_cast<long long>(g.height), ms_cell(td).c_str(),
                ms_cell(tf).c_str(), rel(topology::total_persistence(df, 0), topology::total_persistence(dd, 0)),
                rel(topology::total_persistence(df, 1), tp1), ew, ms_cell(a.ms).c_str(),
                ratio_cell(a.ms / td).c_str(), a.agrees ? "yes" : "**NO**");
    ratios.add(a.ms / td);
    ratios.disagree += !a.agrees;
    plot::Series s{in[k].name, plot::palette(k / 2)};
    s.x = {td, tf};
    s.y = {0, ew};
    ch.series.push_back(s);
  }
  std::printf("\nAnchor: GUDHI takes %s the time of forcescape's double run on the same fields; its\n"
              "diagrams are %s.\n\n",
              ratios.range().c_str(), ratios.disagree ? "**not** all identical to forcescape's" : "identical to forcescape's double diagrams");
  figure(ch, "float_double",
         "two points per frame: the double run (error 0 by definition) and the float run; the gain of "
         "float is small because the engine's cost is the sort and the union-find, not the value width.");
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // preprocessing on one thread: CPU time = compute time
  std::vector<std::string> pos;
  std::string only;  // --only TABLE: one table (downscale, cutoff, approx, force, float), for development
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--only" && i + 1 < argc) only = argv[++i];
    else pos.emplace_back(argv[i]);
  }
  const std::string data = pos.size() > 0 ? pos[0] : "../shared/data";
  if (pos.size() > 1) g_fig_dir = pos[1];
  if (pos.size() > 2) g_fig_link = pos[2];
  auto want = [&](const char* t) { return only.empty() || only == t; };
  auto in = frames(data);
  std::size_t real = 0;
  for (const auto& i : in) real += i.real;
  std::printf("<!-- generated by scripts/performance.sh (bench/performance/performance_tables.cpp); do not edit -->\n");
  std::printf("# Run time against error\n\n");
  std::printf("Every table: the knob, the time, and the error against the exact result on the same\n"
              "input, then the anchor (GUDHI 3.7.1, Hera, POT 0.8.2) timed on the same input in the same\n"
              "run where one exists; every table has a plot of time against error below it. Times are\n"
              "CPU time of the computing process (user + system, CLOCK_PROCESS_CPUTIME_ID), the median\n"
              "of 3 runs when a run takes under 1 s: the machine is shared by several engineers and wall\n"
              "time there measures the neighbours. Everything timed runs on one thread (forcescape with\n"
              "threads = 1, OpenCV set to one thread, GUDHI without TBB, Hera, POT's network simplex).\n"
              "The anchors' times exclude their start-up (Python import, building the input lists).\n"
              "Inputs: %zu real frames (PeGS Step09, ../shared/data) and %zu synthetic ones, the real\n"
              "LIGGGHTS dump A_mu0, synthetic packings and noise fields.\n\n"
              "Which rows have an anchor: downscale, force cutoff and float vs double, GUDHI on every row\n"
              "(with a point-for-point check of its diagram); the persistence cutoff, POT's exact W2 on\n"
              "every row; the approximate distance, POT on the exact rows of the pairs up to 3,000\n"
              "points and Hera at delta = rel_error on the approximate rows of the pairs up to 14,000\n"
              "points, none on the 76k- and 100k-point pairs (Hera and POT do not finish there in\n"
              "reasonable time or memory).\n\n",
              real, in.size() - real);
  if (want("downscale")) downscale_table(in);
  if (want("cutoff")) cutoff_table(in);
  if (want("approx")) approx_table(in);
  if (want("force")) force_cutoff_table(data);
  if (want("float")) float_table(in);
  namespace fb = forcescape::bench;
  std::printf("CPU time of this benchmark: %.0f s in the benchmark process, %.0f s in its children\n"
              "(Hera children, the POT Python process).\n",
              fb::cpu_seconds(fb::rusage_of(RUSAGE_SELF)), fb::cpu_seconds(fb::rusage_of(RUSAGE_CHILDREN)));
  return 0;
}
