// Run time against error for the knobs that trade accuracy for speed (issue 8, part 1):
// spatial downscale of frames, a persistence cutoff epsilon (with its bounds checked),
// the approximate-distance error parameter, a force cutoff on contacts, float vs double
// input. Writes the Markdown tables of docs/performance.md to stdout; the error of each
// row is measured against the exact result on the same input. Inputs: the real PeGS
// Step09 frames (../shared/data/photoelastic/pegs2_step09, when present) and seeded
// synthetic frames and packings (datasets_synthetic).
//
// Usage: bench_performance_tables [shared-data-dir]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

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

using namespace forcescape;
namespace fs = std::filesystem;

namespace {

// Median wall time of `reps` calls, in milliseconds.
double time_ms(const std::function<void()>& f, int reps = 3) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

topology::Diagram cubical(const imaging::GreyImage& g) {
  topology::CubicalOptions o;
  o.dims = {0, 1};
  o.threads = 1;
  if (g.bits == 8)
    return topology::cubical_persistence(topology::GridView<std::uint8_t>{g.u8.data(), g.width, g.height, 1}, o);
  return topology::cubical_persistence(topology::GridView<std::uint16_t>{g.u16.data(), g.width, g.height, 1}, o);
}

double rel(double a, double ref) { return ref == 0 ? std::fabs(a) : std::fabs(a - ref) / std::fabs(ref); }

struct Input {
  std::string name;
  imaging::GreyImage img;
};

std::vector<Input> frames(const std::string& data) {
  std::vector<Input> out;
  const fs::path dir = fs::path(data) / "photoelastic" / "pegs2_step09";
  if (fs::is_directory(dir)) {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".jpg") files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) out.push_back({fs::path(f).filename().string(), imaging::read_grey_image(f)});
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
    out.push_back({"synthetic-" + std::to_string(seed), g});
  }
  return out;
}

// Consecutive frames of one sequence (real frames with real, synthetic with synthetic).
std::vector<std::pair<std::size_t, std::size_t>> pairs(const std::vector<Input>& in, std::size_t per_group) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::size_t real = 0, syn = 0;
  for (std::size_t k = 0; k + 1 < in.size(); ++k) {
    const bool a = in[k].name.rfind("synthetic", 0) == 0, b = in[k + 1].name.rfind("synthetic", 0) == 0;
    if (a != b) continue;
    std::size_t& n = a ? syn : real;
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

void downscale_table(const std::vector<Input>& in) {
  std::printf("## Spatial downscale of frames\n\n");
  std::printf("Preprocessing as the thesis (threshold 90, per-frame rescale, closing R = 2), then an\n"
              "integer area-mean downscale, then cubical persistence (dims 0, 1; one thread). Error:\n"
              "relative error of TP0, TP1 and of the W2 series between consecutive frames (dim 1)\n"
              "against the full-resolution result on the same frames (mean over frames / pairs).\n\n");
  std::printf("| input | factor | size | time / frame (ms) | TP0 rel. error | TP1 rel. error | W2_1 series rel. error |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (bool real : {true, false}) {
    std::vector<const Input*> seq;
    for (const auto& i : in)
      if ((i.name.rfind("synthetic", 0) != 0) == real) seq.push_back(&i);
    if (seq.size() < 2) continue;
    std::vector<topology::Diagram> full;
    for (int factor : {1, 2, 4, 8}) {
      imaging::PreprocessOptions pre;
      pre.downscale = factor;
      std::vector<topology::Diagram> ds;
      double ms = 0;
      std::int64_t w = 0, h = 0;
      for (const auto* f : seq) {
        topology::Diagram d;
        ms += time_ms([&] {
          auto p = imaging::preprocess(f->img, pre);
          w = p.width;
          h = p.height;
          d = cubical(p);
        });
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
      std::printf("| %s (%zu frames) | %d | %lldx%lld | %.1f | %.3g | %.3g | %.3g |\n",
                  real ? "PeGS Step09" : "synthetic 640x640", seq.size(), factor,
                  static_cast<long long>(w), static_cast<long long>(h), ms / n, e0 / n, e1 / n, ew / (n - 1));
    }
  }
  std::printf("\n");
}

void cutoff_table(const std::vector<Input>& in) {
  std::printf("## Persistence cutoff epsilon (drop points of lifespan < eps)\n\n");
  std::printf("Bounds (checked on every row): dropping points of lifespan < eps changes TP_d by the sum\n"
              "of the dropped lifespans, <= eps * dropped; matching every dropped point to the diagonal\n"
              "gives W_q(D, D_eps) <= (sum (L_i/2)^q)^(1/q) <= (eps/2) * dropped^(1/q); for a pair of\n"
              "frames |W_q(A_eps, B_eps) - W_q(A, B)| <= W_q(A, A_eps) + W_q(B, B_eps) (triangle\n"
              "inequality). Time: exact W2 between consecutive frames (A, B) after the cutoff.\n\n");
  std::printf("| input | dim | eps (grey levels) | points kept (A) | dTP (A) / bound | W2(A, A_eps) / bound | W2 pair time (ms) | W2 pair rel. error | bounds hold |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  std::vector<topology::Diagram> ds;
  std::vector<std::string> names;
  for (const auto& f : in) {
    ds.push_back(cubical(imaging::preprocess(f.img, {})));
    names.push_back(f.name);
  }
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
      std::printf("| %s -> %s | %d | %g | %zu of %zu | %.4g / %.4g | %.4g / %.4g | %.2f | %.3g | %s |\n",
                  names[k].c_str(), names[k1].c_str(), dim, eps, Ae.count(dim), A.count(dim), dtp, tp_bound, wa,
                  w_bound, ms, rel(approx, exact), ok ? "yes" : "**NO**");
    }
  }
  std::printf("\n");
}

void approx_table(const std::vector<Input>& in) {
  std::printf("## Approximate distance (--rel-error)\n\n");
  std::printf("W2 (dim 0 and dim 1) between consecutive frames; error = (value - exact) / exact, the\n"
              "guarantee is value <= (1 + rel_error) * exact.\n\n");
  std::printf("| input | dim | points | rel_error | time (ms) | actual rel. error | guarantee holds |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (auto [k, k1] : pairs(in, 2)) {
    auto A = cubical(imaging::preprocess(in[k].img, {})), B = cubical(imaging::preprocess(in[k1].img, {}));
    for (int dim : {0, 1}) {
      const double exact = w2(A, B, dim);
      for (double e : {0.0, 1e-4, 1e-3, 1e-2, 1e-1}) {
        double v = 0;
        const double ms = time_ms([&] { v = w2(A, B, dim, e); });
        std::printf("| %s -> %s | %d | %zu + %zu | %g | %.2f | %.3g | %s |\n", in[k].name.c_str(),
                    in[k1].name.c_str(), dim, A.count(dim), B.count(dim), e, ms, (v - exact) / exact,
                    v <= (1 + e) * exact * (1 + 1e-12) && v >= exact * (1 - 1e-12) ? "yes" : "**NO**");
      }
    }
  }
  std::printf("\n");
}

// One force-cutoff block: rows for c = 0 (the exact reference) and the cutoffs.
void force_cutoff_rows(const std::string& name, const topology::WeightedGraph& g) {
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
    std::printf("| %s | 0,1 | %g | %zu of %zu | %.1f | %.3g | %.3g | %.3g | %s |\n", name.c_str(), c,
                h.edges.size(), g.edges.size(), ms,
                rel(topology::total_persistence(d, 0), topology::total_persistence(full, 0)),
                rel(topology::total_persistence(d, 1), topology::total_persistence(full, 1)),
                c > 0 ? bn / cut : 0.0, ok ? "yes" : "**NO**");
  }
}

void force_cutoff_table(const std::string& data) {
  std::printf("## Force cutoff on contacts\n\n");
  std::printf("Contact graphs weighted by the normal force: the first frame of the real LIGGGHTS dump\n"
              "pair A_mu0 (../shared/data/dem, 3D, when present) and seeded 2D bidisperse packings\n"
              "(datasets_synthetic, 2500 disks). Contacts with force < c * mean force are dropped (the\n"
              "floor of the filtration is then c * mean). Each point (b, d) becomes (b, max(d, c)) or\n"
              "vanishes when b < c, so |dTP_d| <= c * n_d and the bottleneck distance to the full\n"
              "diagram is <= c (checked on every row).\n\n");
  std::printf("| input | dims | c (x mean force) | contacts kept | time (ms) | TP0 rel. error | TP1 rel. error | bottleneck_1 / c | bounds hold |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  const fs::path a = fs::path(data) / "dem" / "A_mu0" / "A_mu0_particles.dump";
  const fs::path c = fs::path(data) / "dem" / "A_mu0" / "A_mu0_contacts.dump";
  if (fs::exists(a) && fs::exists(c)) {
    dem::DumpPairReader r(a.string(), c.string(),
                          dem::ColumnMap::parse("id1=1,id2=2,fnx=7,fny=8,fnz=9,ftx=10,fty=11,ftz=12"));
    dem::ContactNetwork net;
    if (r.next(net)) {
      topology::WeightedGraph g;
      dem::graph_view(net, {}, g);
      force_cutoff_rows("A_mu0 timestep " + std::to_string(net.timestep), g);
    }
  }
  for (std::uint64_t seed : {1, 2}) {
    synthetic::PackingOptions po;
    po.seed = seed;
    force_cutoff_rows("synthetic 2D seed " + std::to_string(seed),
                      synthetic::contact_graph(synthetic::disk_packing_2d(po)));
  }
  std::printf("\n");
}

void float_table(const std::vector<Input>& in) {
  std::printf("## Float against double input\n\n");
  std::printf("The squared-gradient field G^2 of each preprocessed frame (imaging::gradient_squared,\n"
              "float) scaled by 1/3 in double (not representable exactly), given to the cubical engine\n"
              "as double and rounded to float. Error of the float run against the double run.\n\n");
  std::printf("| input | time double (ms) | time float (ms) | TP0 rel. error | TP1 rel. error | W2_1(float, double) / TP1 |\n");
  std::printf("|---|---|---|---|---|---|\n");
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
    std::printf("| %s | %.1f | %.1f | %.3g | %.3g | %.3g |\n", in[k].name.c_str(), td, tf,
                rel(topology::total_persistence(df, 0), topology::total_persistence(dd, 0)),
                rel(topology::total_persistence(df, 1), tp1), w2(df, dd, 1) / tp1);
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  const std::string data = argc > 1 ? argv[1] : "../shared/data";
  auto in = frames(data);
  std::printf("<!-- generated by scripts/performance.sh (bench/performance/performance_tables.cpp); do not edit -->\n");
  std::printf("# Run time against error\n\n");
  std::printf("Every table: the knob, the time, and the error against the exact result on the same\n"
              "input. Times are medians of 3 runs on the machine that ran the script (shared, loaded:\n"
              "compare rows of one table, not absolute numbers across runs). Inputs: %zu frames.\n\n", in.size());
  downscale_table(in);
  cutoff_table(in);
  approx_table(in);
  force_cutoff_table(data);
  float_table(in);
  return 0;
}
