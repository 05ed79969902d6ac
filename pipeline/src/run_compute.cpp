// One frame's computation in `forcescape run` (run_compute.hpp).
#include "run_compute.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <thread>
#include <tuple>

#include "forcescape/common/out_of_memory.hpp"
#include "forcescape/imaging/image_measures.hpp"
#include "forcescape/io/budget.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/topology/change_map.hpp"
#include "forcescape/topology/flag_persistence.hpp"
#include "forcescape/topology/measures.hpp"
#include "forcescape/topology/tracks.hpp"

namespace forcescape::pipeline::run_detail {

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::InputError::at(path, "cannot open");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(in.tellg());
  in.seekg(0);
  std::vector<std::uint8_t> out(size);
  if (size > 0 && !in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(size)))
    throw io::InputError::at(path, "read failed");
  return out;
}

std::uint32_t crc_of(const std::vector<std::uint8_t>& b) { return journal::crc32_of(b.data(), b.size()); }

std::vector<double> frame_measures(const RunDescription& d, const topology::Diagram& whole) {
  // [compute] min_lifespan / essentials: the measures see only the points kept (a copy,
  // made only when asked for).
  std::optional<topology::Diagram> kept;
  if (d.min_lifespan > 0 || !d.measure_essentials) {
    kept = whole;
    std::erase_if(kept->points, [&](const topology::PersistencePoint& p) {
      return (!d.measure_essentials && p.essential) || !(p.birth - p.death > d.min_lifespan);
    });
  }
  const topology::Diagram& dg = kept ? *kept : whole;
  std::vector<double> out;
  const auto columns = frame_series_columns(d);  // as produced_series() names them
  for (int dim : d.dims) {
    for (const auto* c : columns) out.push_back(c->of_frame(dg, dim));
    if (!d.bands.empty()) {
      auto b = topology::by_birth_band(dg, dim, d.bands, d.band_ref);
      for (std::size_t i = 0; i < d.bands.size(); ++i) {
        out.push_back(b.tp[i]);
        out.push_back(static_cast<double>(b.count[i]));
      }
    }
  }
  return out;
}

namespace {

journal::Preview preview_of(const imaging::GreyImage& g) {
  journal::Preview p;
  p.width = g.width;
  p.height = g.height;
  p.pixels = g.bits == 8 ? g.u8 : imaging::to_8bit(g).u8;
  return p;
}

// [compute] cycles (docs/representatives.md): the k most persistent classes of each stored
// dim 0 and 1, indices into the canonical diagram, ascending (so by dim, then point).
std::vector<std::size_t> cycle_selection(const topology::Diagram& d, const std::vector<int>& stored, int k) {
  std::vector<std::size_t> out;
  for (int dim : {0, 1})
    if (std::find(stored.begin(), stored.end(), dim) != stored.end())
      for (std::size_t i : topology::most_persistent(d, dim, static_cast<std::size_t>(k))) out.push_back(i);
  std::sort(out.begin(), out.end());
  return out;
}
std::int64_t index_in_dim(const topology::Diagram& d, std::size_t i) {
  std::int64_t n = 0;
  for (std::size_t j = 0; j < i; ++j) n += d.points[j].dim == d.points[i].dim;
  return n;
}
journal::Cycle image_cycle(const topology::Diagram& d, const topology::ImageRepresentative& r) {
  journal::Cycle c;
  c.dim = d.points[r.point].dim;
  c.point = index_in_dim(d, r.point);
  const std::int64_t nx = d.shape[0];
  if (c.dim == 0)  // the cluster as runs along x: (x, y, length), a blob costs its height, not its area
    for (std::size_t k = 0; k < r.pixels.size();) {
      std::size_t e = k + 1;
      while (e < r.pixels.size() && r.pixels[e] == r.pixels[e - 1] + 1 && r.pixels[e] % nx != 0) ++e;
      c.cells.insert(c.cells.end(), {r.pixels[k] % nx, r.pixels[k] / nx, static_cast<std::int64_t>(e - k)});
      k = e;
    }
  for (const auto& e : r.edges) c.cells.insert(c.cells.end(), {e.x, e.y, std::int64_t{e.axis}});
  return c;
}
journal::Cycle graph_cycle(const topology::WeightedGraph& g, const topology::Diagram& d,
                           const topology::GraphRepresentative& r) {
  journal::Cycle c;
  c.dim = d.points[r.point].dim;
  c.point = index_in_dim(d, r.point);
  std::vector<std::pair<std::int64_t, std::int64_t>> pairs;
  for (std::size_t e : r.contacts)
    pairs.emplace_back(std::min(g.edges[e].u, g.edges[e].v), std::max(g.edges[e].u, g.edges[e].v));
  std::sort(pairs.begin(), pairs.end());
  for (const auto& [u, v] : pairs) c.cells.insert(c.cells.end(), {u, v});
  for (std::int64_t u : r.particles) c.cells.insert(c.cells.end(), {u, std::int64_t{-1}});
  return c;
}
}  // namespace

FrameComputer::FrameComputer(const RunDescription& d, const Plan& p, int threads,
                             std::function<std::string(std::int64_t)> file_of)
    : d_(d), p_(p), threads_(threads), file_of_(std::move(file_of)), wopt_(wasserstein_options(d)) {
  preview_ = std::min<std::int64_t>(d.report_frame.value_or(p.work_frames() / 2), p.work_frames() - 1);
  if (d.dem) {
    flag_.dims = p.engine_dims;
    flag_.floor = d.floor;  // compute.floor
    return;
  }
  const auto& f = *d.frames;
  mix_ = imaging::ChannelMix::parse(f.channel);
  if (f.threshold < 0) {
    pre_.threshold.kind = imaging::Threshold::Kind::none;
  } else {
    pre_.threshold.kind = f.threshold_mode == "percentile" ? imaging::Threshold::Kind::percentile
                                                           : imaging::Threshold::Kind::absolute;
    pre_.threshold.value = f.threshold;
  }
  pre_.rescale = imaging::parse_rescale(f.rescale);
  pre_.close_radius = f.close_radius;
  if (!f.roi.empty()) pre_.roi = imaging::Roi::parse(f.roi);
  pre_.downscale = f.downscale;
  if (!f.mask.empty()) pre_.mask = imaging::read_mask(f.mask);  // read once
  if (!f.mask_circle.empty()) pre_.mask_circle = imaging::MaskCircle::parse(f.mask_circle);
  if (!f.mask_polygon.empty()) pre_.mask_polygon = imaging::MaskPolygon::parse(f.mask_polygon);
  if (f.common_crop) {
    // The smallest width and height of the frame files (PNG: from the header), by the one
    // pass `series images --common-crop` makes (imaging::common_crop, issue 15). Strict: an
    // unreadable frame is refused here, before anything is written; with frames.skip_bad
    // it is left out (skipped when it is computed, and said then).
    auto files = imaging::open_file_list(p.files, mix_, "frames");
    const auto crop = imaging::common_crop(*files, -1, threads_, /*strict=*/!f.skip_bad);
    pre_.crop_width = crop.width, pre_.crop_height = crop.height;
  }
  cub_.dims = p.engine_dims;
  cub_.floor = d.floor;  // compute.floor
  cub_.connectivity = f.connectivity == 8 ? topology::Connectivity::top_cells
                                          : topology::Connectivity::vertices;
}

void FrameComputer::distance(const topology::Diagram& before, FrameWork& w, std::size_t k,
                             const topology::WeightedGraph* ga) const {
  if (d_.change_maps || d_.tracks)
    matched(before, w, k, ga);
  else
    w.w2[k] = topology::series_column(topology::SeriesMeasure::w2).of_pair(before, w.diagram, p_.w2_dims[k], wopt_);
}

void FrameComputer::image(std::int64_t j, FrameWork& w) const {
  try {
    image_unnamed(j, w);
  } catch (const io::BudgetError&) {
    throw;
  } catch (const io::InputError& e) {  // a decoder's "FILE: what" gets the frame: "FILE: frame K: what"
    const std::string prefix = file_of(j) + ": ", m = e.what();
    if (m.rfind(prefix, 0) != 0 || m.compare(prefix.size(), 6, "frame ") == 0) throw;
    throw io::InputError(prefix + "frame " + std::to_string(p_.frames[static_cast<std::size_t>(j)]) + ": " +
                         m.substr(prefix.size()));
  } catch (const std::bad_alloc& e) {
    rethrow_naming(file_of(j) + ": frame " + std::to_string(p_.frames[static_cast<std::size_t>(j)]), e);
  }
}
void FrameComputer::network(FrameWork& w) const {
  try {
    network_unnamed(w);
  } catch (const std::bad_alloc& e) {
    rethrow_naming((d_.dem->contacts.empty() ? d_.dem->atoms : d_.dem->contacts) + ": timestep " +
                       std::to_string(w.timestep),
                   e);
  }
}

// Frame j's read, decode and preprocessing, then its persistence (image_persistence),
// its image measures and, for the preview frame, the preview.
void FrameComputer::image_unnamed(std::int64_t j, FrameWork& w) const {
  const std::string path = file_of(j);
  double t = thread_cpu_seconds();
  auto bytes = read_bytes(path);
  w.crc = crc_of(bytes);
  w.bytes = static_cast<std::int64_t>(bytes.size());
  w.t.read += cpu_since(t);
  t = thread_cpu_seconds();
  auto single = mix_.single();
  imaging::GreyImage raw = single ? imaging::decode_grey_image(bytes, path, *single)
                                  : imaging::read_grey_image(path, mix_);
  w.t.decode += cpu_since(t);
  t = thread_cpu_seconds();
  imaging::GreyImage proc;
  imaging::PreprocessInfo info;  // the kept pixels, when masked
  const bool masked = pre_.masked();
  try {
    proc = imaging::preprocess(raw, pre_, masked ? &info : nullptr);
  } catch (const std::invalid_argument& e) {
    throw io::InputError::at(path, std::string("frame ") + std::to_string(p_.frames[static_cast<std::size_t>(j)]) + ": " + e.what());
  }
  // preprocess.gradient (series images --gradient): the filtration is G^2 of the processed frame
  imaging::FloatImage g2;
  if (d_.frames->gradient) g2 = imaging::gradient_squared(proc);
  w.t.preprocess += cpu_since(t);
  w.width = proc.width;
  w.height = proc.height;
  // Every worker may hold a complex at once: the budget is for all of them.
  io::check_memory_budget(path, "the cubical complexes of " + std::to_string(proc.width) + "x" +
                                    std::to_string(proc.height) + " pixels on " + std::to_string(threads_) +
                                    " threads",
                          io::estimate_cubical_bytes(static_cast<std::uint64_t>(proc.width * proc.height),
                                                     p_.engine_dims.has(1)) *
                              threads_);
  image_persistence(j, path, proc, g2, info, masked, w);
  if (d_.image_measures) {  // image work: timed with the preprocessing
    t = thread_cpu_seconds();
    image_measures(raw, path, p_.frames[static_cast<std::size_t>(j)], w.measures);
    w.t.preprocess += cpu_since(t);
  }
  if (j == preview_) {
    w.raw = preview_of(raw);
    w.processed = preview_of(proc);
  }
}

// The processed frame's cubical persistence (of G^2 with preprocess.gradient; masked
// pixels outside the complex) and its representative cycles, timed as persistence.
void FrameComputer::image_persistence(std::int64_t j, const std::string& path, const imaging::GreyImage& proc,
                                      const imaging::FloatImage& g2, const imaging::PreprocessInfo& info, bool masked,
                                      FrameWork& w) const {
  double t = thread_cpu_seconds();
  const topology::GridView<float> g2_grid{g2.data.data(), g2.width, g2.height, 1};
  // Masked pixels are outside the complex (imaging/apparatus.hpp), as in `series images`.
  std::optional<imaging::MaskedFiltration> mf;
  try {
    if (masked && d_.frames->gradient)
      mf.emplace(g2, info.kept, cub_);
    else if (masked)
      mf.emplace(proc, info.kept, cub_);
  } catch (const std::invalid_argument& e) {
    throw io::InputError::at(path, std::string("frame ") + std::to_string(p_.frames[static_cast<std::size_t>(j)]) + ": " + e.what());
  }
  if (mf)
    w.diagram = mf->diagram();
  else if (d_.frames->gradient)
    w.diagram = topology::cubical_persistence(g2_grid, cub_);
  else if (proc.bits == 8)
    w.diagram = topology::cubical_persistence(
        topology::GridView<std::uint8_t>{proc.u8.data(), proc.width, proc.height, 1}, cub_);
  else
    w.diagram = topology::cubical_persistence(
        topology::GridView<std::uint16_t>{proc.u16.data(), proc.width, proc.height, 1}, cub_);
  w.diagram.canonicalize();
  w.measures = frame_measures(d_, w.diagram);
  if (d_.cycles > 0) {
    const auto pts = cycle_selection(w.diagram, p_.cycle_dims, d_.cycles);
    const auto reps =
        mf ? masked_representatives(*mf, w.diagram, pts)
        : d_.frames->gradient ? topology::image_representatives(g2_grid, w.diagram, cub_, pts)
        : proc.bits == 8
            ? topology::image_representatives(topology::GridView<std::uint8_t>{proc.u8.data(), proc.width, proc.height, 1},
                                              w.diagram, cub_, pts)
            : topology::image_representatives(
                  topology::GridView<std::uint16_t>{proc.u16.data(), proc.width, proc.height, 1}, w.diagram, cub_, pts);
    for (const auto& r : reps) w.cycles.push_back(image_cycle(w.diagram, r));
  }
  w.t.persistence += cpu_since(t);
}

void FrameComputer::network_unnamed(FrameWork& w) const {
  io::check_flag_budget((d_.dem->contacts.empty() ? d_.dem->atoms : d_.dem->contacts) + ": timestep " +
                            std::to_string(w.timestep),
                        w.graph, p_.engine_dims.has(2) ? 2 : p_.engine_dims.has(1) ? 1 : 0);
  double t = thread_cpu_seconds();
  w.diagram = topology::flag_persistence(w.graph, flag_);
  w.diagram.canonicalize();
  w.measures = frame_measures(d_, w.diagram);
  w.measures.insert(w.measures.end(), w.classical.begin(), w.classical.end());
  if (d_.cycles > 0) {
    const auto reps = topology::graph_representatives(w.graph, w.diagram, flag_,
                                                      cycle_selection(w.diagram, p_.cycle_dims, d_.cycles));
    for (const auto& r : reps) w.cycles.push_back(graph_cycle(w.graph, w.diagram, r));
  }
  if (!d_.change_maps) w.graph = {};  // a change map names the contacts of this frame and the next
  w.t.persistence += cpu_since(t);
}

// The measures photoelastic labs already trust, beside the topology: mean brightness and
// mean G^2 of the frame as read, over the ROI and the mask, and per slab
// (imaging/image_measures.hpp, as `series images --image-measures`: Sobel/8 stencil).
// Appended to the frame's measures as produced_series() names them: mean_brightness,
// mean_g2, then mean_brightness_s<k> for k < compute.slabs, then mean_g2_s<k>.
void FrameComputer::image_measures(const imaging::GreyImage& raw, const std::string& path, std::int64_t frame,
                                 std::vector<double>& out) const {
  imaging::ImageMeasures m;
  try {
    m = imaging::image_measures(raw, pre_, d_.slabs, d_.slab_axis == 0 ? 'x' : 'y');
  } catch (const std::invalid_argument& e) {
    throw io::InputError::at(path, "frame " + std::to_string(frame) + ": " + e.what());
  }
  out.push_back(m.mean_brightness);
  out.push_back(m.mean_g2);
  out.insert(out.end(), m.slab_brightness.begin(), m.slab_brightness.end());
  out.insert(out.end(), m.slab_g2.begin(), m.slab_g2.end());
}

// Representatives of points `pts` of `canon` (the canonical order of mf's diagram),
// through mf's own point order and back; a point is known by its dim and cells.
std::vector<topology::ImageRepresentative> FrameComputer::masked_representatives(const imaging::MaskedFiltration& mf,
                                                                         const topology::Diagram& canon,
                                                                         const std::vector<std::size_t>& pts) {
  std::map<std::tuple<int, std::int64_t, std::int64_t>, std::size_t> at;
  const auto& own = mf.diagram().points;
  for (std::size_t k = 0; k < own.size(); ++k) at[{own[k].dim, own[k].birth_cell, own[k].death_cell}] = k;
  std::vector<std::size_t> mine;
  std::map<std::size_t, std::size_t> back;
  for (std::size_t i : pts) {
    const auto& q = canon.points[i];
    const auto it = at.find({q.dim, q.birth_cell, q.death_cell});
    if (it == at.end()) throw std::logic_error("masked representatives: a point of the diagram is not the engine's");
    mine.push_back(it->second);
    back[it->second] = i;
  }
  auto reps = mf.representatives(mine);
  for (auto& r : reps) r.point = back.at(r.point);
  return reps;
}

// Out of memory anywhere in a frame's work is one line naming the frame (issue 14): what
// was being built when the engine says so (common::OutOfMemory), else just that.
void FrameComputer::rethrow_naming(const std::string& where, const std::bad_alloc& e) {
  const bool said = dynamic_cast<const common::OutOfMemory*>(&e) != nullptr;
  throw common::OutOfMemory(where + ": " + (said ? std::string(e.what()) : std::string("out of memory")));
}

// W_q and where it lies: the optimal matching's costs on the pixels where its points are
// born and die (topology/change_map.hpp), in full and by blocks. The distance is the same
// number as without the map (the same solve), and the map's mass is checked against it.
// Tracks: each point's matched point in the frame before (topology/tracks.hpp).
void FrameComputer::matched(const topology::Diagram& before, FrameWork& w, std::size_t k,
                            const topology::WeightedGraph* ga) const {
  const int dim = p_.w2_dims[k];
  const auto m = topology::wasserstein_matching(before, w.diagram, dim, wopt_);
  w.w2[k] = m.distance.value;
  if (d_.tracks) w.previous[k] = topology::matched_predecessors(m, w.diagram.count(dim));
  if (!d_.change_maps) return;
  if (d_.dem) {
    dem_change_map(before, w, k, m, *ga);
    return;
  }
  const auto map = topology::image_change_map(before, w.diagram, dim, m);
  if (!(std::abs(map.mass() - m.total_cost) <= 1e-9 * std::max(1.0, std::abs(m.total_cost))))
    throw std::logic_error("change map of dim " + std::to_string(dim) + ": its mass " +
                           io::format_double(map.mass()) + " is not the matching's cost " +
                           io::format_double(m.total_cost));
  const auto ras = topology::coarse_raster(map, d_.change_block);
  auto& c = w.changes[k];
  c.x.clear();
  c.y.clear();
  c.cost.clear();
  for (const auto& px : map.pixels) {
    c.x.push_back(px.x);
    c.y.push_back(px.y);
    c.cost.push_back(px.cost);
  }
  c.nx = ras.nx;
  c.ny = ras.ny;
  c.raster = ras.cost;
}


// DEM: the matching's cost on the contacts where its points are born and die, summed by
// particle pair over the two frames, and split between each contact's two particles
// (topology/change_map.hpp). ga: the earlier frame's force network, w.graph this one's.
void FrameComputer::dem_change_map(const topology::Diagram& before, FrameWork& w, std::size_t k,
                                 const topology::WassersteinMatching& m, const topology::WeightedGraph& ga) const {
  const int dim = p_.w2_dims[k];
  const auto map = topology::graph_change_map(before, w.diagram, dim, m);
  if (!(std::abs(map.mass() - m.total_cost) <= 1e-9 * std::max(1.0, std::abs(m.total_cost))))
    throw std::logic_error("change map of dim " + std::to_string(dim) + ": its mass " +
                           io::format_double(map.mass()) + " is not the matching's cost " +
                           io::format_double(m.total_cost));
  auto& c = w.changes[k];
  c = {};
  for (const auto& pc : topology::contact_pair_costs(map, ga, w.graph)) {
    c.x.push_back(pc.u);
    c.y.push_back(pc.v);
    c.cost.push_back(pc.cost);
  }
  for (const auto& [id, cost] : topology::particle_costs(map, ga, w.graph)) {
    c.particle.push_back(id);
    c.particle_cost.push_back(cost);
  }
}

}  // namespace forcescape::pipeline::run_detail
