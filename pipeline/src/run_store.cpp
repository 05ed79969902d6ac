// The run's HDF5 store as the run writes it (run_store.hpp, docs/store.md).
#include "run_store.hpp"

#include <algorithm>
#include <limits>
#include <span>
#include <utility>

#include "forcescape/io/error.hpp"
#include "forcescape/pipeline/mpi.hpp"
#include "forcescape/pipeline/store_layout.hpp"

namespace forcescape::pipeline::run_detail {

StoreWriter::StoreWriter(const RunDescription& d, const Plan& p, std::vector<std::string> measure_names,
                         std::function<std::string(std::int64_t)> file_of, std::function<int(std::int64_t)> block_of)
    : d_(d), p_(p), measure_names_(std::move(measure_names)), file_of_(std::move(file_of)),
      block_of_(std::move(block_of)), skip_bad_(d.frames && d.frames->skip_bad) {}

void StoreWriter::refuse(const std::string& why) const {
  throw io::InputError::at(d_.store, why + "; run with --restart to discard it, or choose another store path");
}

// A new store's provenance: the format, the version, the description and the plan.
void StoreWriter::write_provenance(Store& s) const {
  s.set_attr("/", "format", kStoreFormat);
  s.set_attr("/", "format_version", kStoreFormatVersion);
  s.set_attr("/", "forcescape_version", version_text());
  s.set_attr("/", "ranks", std::int64_t{mpi::world().size});  // MPI ranks that computed the frames
  s.set_attr("/", "complete", std::int64_t{0});
  s.write_string("/run/description", d_.text);
  s.write_string("/run/plan", format_plan(p_, d_));
  s.set_attr("/run", "name", d_.name);
  s.set_attr("/run", "description_file", d_.file);
  s.set_attr("/run", "input", p_.input);
  s.set_attr("/run", "source", p_.source);
  s.set_attr("/run", "sequence_frames", p_.sequence_frames);
  s.set_attr("/run", "frame_spacing", p_.frame_spacing);
  std::vector<std::int64_t> eng;
  for (int dim = 0; dim <= 2; ++dim)
    if (p_.engine_dims.has(dim)) eng.push_back(dim);
  s.write<std::int64_t>("/run/engine_dims", eng);
}

// The per-frame rows of /frames (and a DEM run's inputs, frames.skip_bad's lists).
void StoreWriter::create_frame_rows(Store& s, const journal::Header& h, std::uint64_t chunk) const {
  s.create_extendable<std::int64_t>("/frames/index", chunk);
  s.create_extendable<double>("/frames/time", chunk);
  if (d_.dem) {
    s.create_extendable<std::int64_t>("/frames/timestep", chunk);
    for (const auto& in : h.inputs) {
      if (in.role != "atoms" && in.role != "contacts") continue;
      const std::string g = "/inputs/dem/" + in.role;
      s.create_group(g);
      s.set_attr(g, "file", in.file);
      s.set_attr(g, "crc32", static_cast<std::int64_t>(in.crc));
      s.set_attr(g, "bytes", in.bytes);
    }
    s.set_attr("/inputs/dem", "format", d_.dem->format);
    if (d_.dem->detect_contacts) s.set_attr("/inputs/dem", "contact_source", "detected (" + d_.dem->force_model + ")");
    s.set_attr("/inputs/dem", "columns", d_.dem->columns);
    s.set_attr("/inputs/dem", "weight", d_.dem->weight);
  } else {
    std::uint64_t width = 1;  // the longest frame path of the selection
    for (std::int64_t j = 0; j < p_.work_frames(); ++j) width = std::max<std::uint64_t>(width, file_of(j).size());
    s.create_extendable_strings("/frames/file", width, chunk);
    s.create_extendable<std::uint32_t>("/frames/crc32", chunk);
    s.create_extendable<std::int64_t>("/frames/bytes", chunk);
    if (skip_bad_) {  // frames.skip_bad: 1 per skipped frame; the skipped frames and why
      s.create_extendable<std::uint8_t>("/frames/skipped", chunk);
      s.create_extendable<std::int64_t>("/skipped/frame");
      s.create_extendable_strings("/skipped/reason", kSkippedReasonBytes);
      s.set_attr("/skipped", "count", std::int64_t{0});
    }
  }
  s.set_attr("/frames", "frames_done", std::int64_t{0});
  s.set_attr("/frames", "frames_total", p_.work_frames());
}

// Each stored dim's diagram points with their offsets, each measure's and W2's series.
void StoreWriter::create_diagrams_and_series(Store& s, std::uint64_t chunk) const {
  for (int dim : p_.stored_dims) {
    const std::string g = diagram_group(dim);
    s.create_extendable<double>(g + "/birth");
    s.create_extendable<double>(g + "/death");
    s.create_extendable<std::uint8_t>(g + "/essential");
    s.create_extendable<std::int64_t>(g + "/birth_cell");
    s.create_extendable<std::int64_t>(g + "/death_cell");
    s.create_extendable<std::int64_t>(g + "/offsets", chunk);
    const std::int64_t zero = 0;
    s.append<std::int64_t>(g + "/offsets", std::span(&zero, 1));
  }
  for (const auto& m : measure_names_) s.create_extendable<double>("/series/" + m, chunk);
  for (int dim : p_.w2_dims) {
    s.create_extendable<double>("/series/w2_" + std::to_string(dim), chunk);
    s.set_attr("/series/w2_" + std::to_string(dim), "stride", std::int64_t{d_.w2_stride});
    s.set_attr("/series/w2_" + std::to_string(dim), "q", d_.q);
  }
}

// [compute] change_maps: per w2 dim, the matching's pixels (or contacts) and costs.
void StoreWriter::create_change_maps(Store& s, std::uint64_t chunk) const {
  for (int dim : p_.w2_dims) {
    const std::string g = change_group(dim);
    s.create_extendable<std::int64_t>(g + map_x());
    s.create_extendable<std::int64_t>(g + map_y());
    s.create_extendable<double>(g + "/cost");
    s.create_extendable<std::int64_t>(g + "/offsets", chunk);
    const std::int64_t zero = 0;
    s.append<std::int64_t>(g + "/offsets", std::span(&zero, 1));
    if (d_.dem) {  // by particle too
      s.create_extendable<std::int64_t>(g + "/particle");
      s.create_extendable<double>(g + "/particle_cost");
      s.create_extendable<std::int64_t>(g + "/particle_offsets", chunk);
      s.append<std::int64_t>(g + "/particle_offsets", std::span(&zero, 1));
    } else {
      s.create_extendable<double>(g + "/raster");
      s.set_attr(g, "block", std::int64_t{d_.change_block});
    }
    s.set_attr(g, "q", d_.q);
  }
}

// [compute] tracks: per w2 dim, each point's track and the track summaries.
void StoreWriter::create_tracks(Store& s) {
  chains_.clear();
  ended_.clear();
  if (d_.tracks)
    for (int dim : p_.w2_dims) {
      const std::string g = track_group(dim);
      for (const char* c : {"/previous", "/track", "/id", "/first", "/last", "/peak_frame", "/peak_birth_cell",
                            "/peak_death_cell"})
        s.create_extendable<std::int64_t>(g + c);
      s.create_extendable<double>(g + "/peak_birth");
      s.create_extendable<double>(g + "/peak_death");
      s.set_attr(g, "q", d_.q);
      chains_.emplace_back(dim);
      ended_.emplace_back();
    }
}

// [compute] cycles: per cycle dim, the cells of each frame's classes.
void StoreWriter::create_cycles(Store& s, std::uint64_t chunk) const {
  for (int dim : p_.cycle_dims) {
    const std::string g = cycle_group(dim);
    for (const auto& c : cycle_columns(d_.dem.has_value(), dim)) s.create_extendable<std::int64_t>(g + "/" + c);
    s.create_extendable<std::int64_t>(g + "/offsets", chunk);
    const std::int64_t zero = 0;
    s.append<std::int64_t>(g + "/offsets", std::span(&zero, 1));
    s.set_attr(g, "classes", std::int64_t{d_.cycles});
  }
}

// The signals as resampled on the frames' times, and their input files.
void StoreWriter::write_signals(Store& s, const std::vector<Signal>& signals) const {
  for (const auto& sig : signals) {
    s.write<double>("/signals/" + sig.name, sig.values);
    s.set_attr("/signals/" + sig.name, "column", sig.column);
    s.set_attr("/signals/" + sig.name, "time_column", sig.time_column);
    if (!sig.units.empty()) s.set_attr("/signals/" + sig.name, "units", sig.units);
    const std::string in = "/inputs/signals/" + sig.name;
    s.create_group(in);
    s.set_attr(in, "file", sig.file);
    s.set_attr(in, "crc32", static_cast<std::int64_t>(sig.crc));
    s.set_attr(in, "bytes", sig.bytes);
  }
}

Store StoreWriter::create(const std::string& path, const journal::Header& h, const std::vector<Signal>& signals,
                        Store::Mode mode) {
  Store s(path, mode);
  last_offset_.clear();
  h5_done_ = 0;
  pending_.clear();
  size_stored_ = false;
  raster_cells_ = 0;
  frames_skipped_ = 0;
  write_provenance(s);

  const auto chunk = static_cast<std::uint64_t>(std::max(d_.chunk, 64));
  create_frame_rows(s, h, chunk);
  create_diagrams_and_series(s, chunk);
  if (d_.change_maps) create_change_maps(s, chunk);
  create_tracks(s);
  if (d_.cycles > 0) create_cycles(s, chunk);
  write_signals(s, signals);
  if (h.global_range) {
    s.set_attr("/run", "global_lo", h.global_range->first);
    s.set_attr("/run", "global_hi", h.global_range->second);
  }
  s.flush();
  return s;
}

// Frames reach the HDF5 file in whole chunks of `chunk` frames (the last one may be
// short), whatever the journal's records were: the same calls give the same bytes.
void StoreWriter::to_store(Store& s, std::vector<FrameWork>&& frames) {
  for (auto& f : frames) pending_.push_back(std::move(f));
  flush(s, false);
}

void StoreWriter::flush(Store& s, bool all) {
  while (!pending_.empty() && (all || static_cast<std::int64_t>(pending_.size()) >= d_.chunk)) {
    const std::int64_t n = std::min<std::int64_t>(d_.chunk, static_cast<std::int64_t>(pending_.size()));
    if (!size_stored_) {  // from the first frame computed (frames.skip_bad: the first not skipped)
      std::size_t f = 0;
      while (f + 1 < pending_.size() && !pending_[f].bad_reason.empty()) ++f;
      // Skipped frames alone so far: their change maps need the size (their raster is
      // NaN over it), so they wait for a computed frame, unless this is the last flush.
      if (!pending_[f].bad_reason.empty() && d_.change_maps && !all) return;
      if (pending_[f].bad_reason.empty() || h5_done_ == 0) {
        s.set_attr("/frames", "width", pending_[f].width);
        s.set_attr("/frames", "height", pending_[f].height);
        for (std::size_t k = 0; !d_.dem && k < pending_[f].changes.size(); ++k) {
          const std::string g = change_group(p_.w2_dims[k]);
          s.set_attr(g, "nx", pending_[f].changes[k].nx);
          s.set_attr(g, "ny", pending_[f].changes[k].ny);
          raster_cells_ = pending_[f].changes[k].nx * pending_[f].changes[k].ny;
        }
        size_stored_ = pending_[f].bad_reason.empty();
      }
    }
    s.set_owner(block_of(h5_done_) % mpi::world().size == mpi::world().rank);  // parallel: block B's rows by rank B mod N
    append(s, h5_done_, n, pending_);
    s.set_owner(mpi::world().rank == 0);
    s.set_attr("/frames", "frames_done", h5_done_ + n);
    s.flush();
    journal::crash_point("store: chunk flushed");
    pending_.erase(pending_.begin(), pending_.begin() + n);
    h5_done_ += n;
  }
}

void StoreWriter::finish_tracks(Store& store) {
  for (std::size_t k = 0; k < chains_.size(); ++k) {  // every frame is stored: the live tracks end
    for (auto& t : chains_[k].finish()) ended_[k].push_back(t);
    append_tracks(store, p_.w2_dims[k], ended_[k]);
    ended_[k].clear();
  }
}

std::map<std::int64_t, std::string> StoreWriter::skipped_frames(const Store& old) const {
  std::map<std::int64_t, std::string> skipped;
  if (!old.exists("/skipped/frame")) return skipped;
  const auto at = old.read<std::int64_t>("/skipped/frame");
  const auto why = old.read_strings("/skipped/reason");
  for (std::size_t k = 0; k < at.size() && k < why.size(); ++k) skipped[at[k]] = why[k];
  if (!skipped.empty() && !skip_bad_) refuse("the store has skipped frames, and frames.skip_bad is not set");
  return skipped;
}

// Stored frame j's change maps (one per w2 dim), into w.
void StoreWriter::load_change_maps(const Store& old, std::int64_t j, FrameWork& w) const {
  for (int dim : p_.w2_dims) {
    const std::string g = change_group(dim);
    journal::ChangeMap c;
    const auto off = old.read_range<std::int64_t>(g + "/offsets", static_cast<std::uint64_t>(j), 2);
    const auto a = static_cast<std::uint64_t>(off[0]), cnt = static_cast<std::uint64_t>(off[1] - off[0]);
    c.x = old.read_range<std::int64_t>(g + map_x(), a, cnt);
    c.y = old.read_range<std::int64_t>(g + map_y(), a, cnt);
    c.cost = old.read_range<double>(g + "/cost", a, cnt);
    if (d_.dem) {
      const auto po = old.read_range<std::int64_t>(g + "/particle_offsets", static_cast<std::uint64_t>(j), 2);
      const auto pa = static_cast<std::uint64_t>(po[0]), pn = static_cast<std::uint64_t>(po[1] - po[0]);
      c.particle = old.read_range<std::int64_t>(g + "/particle", pa, pn);
      c.particle_cost = old.read_range<double>(g + "/particle_cost", pa, pn);
      w.changes.push_back(std::move(c));
      continue;
    }
    if (!w.bad_reason.empty()) {  // skipped: an empty map (append() writes its NaN raster)
      w.changes.push_back(std::move(c));
      continue;
    }
    c.nx = old.attr_int(g, "nx");
    c.ny = old.attr_int(g, "ny");
    const auto cells = static_cast<std::uint64_t>(c.nx * c.ny);
    c.raster = old.read_range<double>(g + "/raster", static_cast<std::uint64_t>(j) * cells, cells);
    w.changes.push_back(std::move(c));
  }
}

// Stored frame j's representative cycles, into w.
void StoreWriter::load_cycles(const Store& old, std::int64_t j, FrameWork& w) const {
  for (int dim : p_.cycle_dims) {
    const std::string g = cycle_group(dim);
    const auto names = cycle_columns(d_.dem.has_value(), dim);
    const auto off = old.read_range<std::int64_t>(g + "/offsets", static_cast<std::uint64_t>(j), 2);
    const auto a = static_cast<std::uint64_t>(off[0]), cnt = static_cast<std::uint64_t>(off[1] - off[0]);
    std::vector<std::vector<std::int64_t>> cols;
    for (const auto& c : names) cols.push_back(old.read_range<std::int64_t>(g + "/" + c, a, cnt));
    for (std::size_t r = 0; r < cnt; ++r) {
      if (r == 0 || cols[0][r] != cols[0][r - 1]) w.cycles.push_back(journal::Cycle{dim, cols[0][r], {}});
      for (std::size_t m = 1; m < names.size(); ++m) w.cycles.back().cells.push_back(cols[m][r]);
    }
  }
}

// The store's preview frame (raw and processed), into w.
void StoreWriter::load_preview(const Store& old, FrameWork& w) const {
  for (auto [name, img] : {std::pair{"raw", &w.raw}, std::pair{"processed", &w.processed}}) {
    const std::string ds = std::string("/previews/") + name;
    const auto shape = old.shape(ds);
    journal::Preview g;
    g.height = static_cast<std::int64_t>(shape[0]);
    g.width = static_cast<std::int64_t>(shape[1]);
    g.pixels = old.read<std::uint8_t>(ds);
    *img = std::move(g);
  }
}

// Stored frames j0..j0+n-1 of a complete store, as the run computed them.
std::vector<FrameWork> StoreWriter::load_chunk(const Store& old, std::int64_t j0, std::int64_t n,
                                               const std::map<std::int64_t, std::string>& skipped) const {
  std::vector<FrameWork> work(static_cast<std::size_t>(n));
  const auto first = static_cast<std::uint64_t>(j0), count = static_cast<std::uint64_t>(n);
  std::vector<std::uint32_t> crc;
  std::vector<std::int64_t> bytes, steps;
  if (d_.dem) {
    steps = old.read_range<std::int64_t>("/frames/timestep", first, count);
  } else {
    crc = old.read_range<std::uint32_t>("/frames/crc32", first, count);
    bytes = old.read_range<std::int64_t>("/frames/bytes", first, count);
  }
  std::vector<std::vector<double>> measures, w2;
  for (const auto& m : measure_names_) measures.push_back(old.read_range<double>("/series/" + m, first, count));
  for (int dim : p_.w2_dims)
    w2.push_back(old.read_range<double>("/series/w2_" + std::to_string(dim), first, count));
  const std::int64_t width = old.has_attr("/frames", "width") ? old.attr_int("/frames", "width") : 0;
  const std::int64_t height = old.has_attr("/frames", "height") ? old.attr_int("/frames", "height") : 0;
  const std::int64_t preview = old.exists("/previews") ? old.attr_int("/previews", "frame") : -1;
  std::vector<std::vector<std::int64_t>> prev_off, prev_rows;  // tracks: one read per chunk and dim
  if (d_.tracks)
    for (int dim : p_.w2_dims) {
      prev_off.push_back(old.read_range<std::int64_t>(diagram_group(dim) + "/offsets", first, count + 1));
      prev_rows.push_back(old.read_range<std::int64_t>(track_group(dim) + "/previous",
                                                       static_cast<std::uint64_t>(prev_off.back().front()),
                                                       static_cast<std::uint64_t>(prev_off.back().back() -
                                                                                  prev_off.back().front())));
    }
  for (std::int64_t i = 0; i < n; ++i) {
    auto& w = work[static_cast<std::size_t>(i)];
    const auto k = static_cast<std::size_t>(i);
    if (d_.dem) {
      w.timestep = steps[k];
    } else {
      w.crc = crc[k];
      w.bytes = bytes[k];
    }
    w.width = width;
    w.height = height;
    if (const auto it = skipped.find(j0 + i); it != skipped.end()) {
      w.bad_reason = it->second;
      w.width = w.height = 0;
    }
    w.diagram = read_frame_diagram(old, j0 + i, p_.stored_dims);
    for (const auto& m : measures) w.measures.push_back(m[k]);
    for (const auto& v : w2) w.w2.push_back(v[k]);
    if (d_.change_maps) load_change_maps(old, j0 + i, w);
    if (d_.cycles > 0) load_cycles(old, j0 + i, w);
    for (std::size_t d = 0; d < prev_off.size(); ++d) {  // tracks: this frame's rows of the chunk's read
      const auto a = prev_off[d][k] - prev_off[d][0], b = prev_off[d][k + 1] - prev_off[d][0];
      w.previous.emplace_back(prev_rows[d].begin() + a, prev_rows[d].begin() + b);
    }
    if (j0 + i == preview) load_preview(old, w);
  }
  return work;
}

// Track summaries, in the order they end (docs/tracks.md).
void StoreWriter::append_tracks(Store& s, int dim, const std::vector<topology::TrackSummary>& ts) {
  const std::string g = track_group(dim);
  std::vector<std::int64_t> id, first, last, pf, pbc, pdc;
  std::vector<double> pb, pd;
  for (const auto& t : ts) {
    id.push_back(t.id);
    first.push_back(t.first);
    last.push_back(t.last);
    pf.push_back(t.peak_frame);
    pb.push_back(t.peak_birth);
    pd.push_back(t.peak_death);
    pbc.push_back(t.peak_birth_cell);
    pdc.push_back(t.peak_death_cell);
  }
  s.append<std::int64_t>(g + "/id", id);
  s.append<std::int64_t>(g + "/first", first);
  s.append<std::int64_t>(g + "/last", last);
  s.append<std::int64_t>(g + "/peak_frame", pf);
  s.append<double>(g + "/peak_birth", pb);
  s.append<double>(g + "/peak_death", pd);
  s.append<std::int64_t>(g + "/peak_birth_cell", pbc);
  s.append<std::int64_t>(g + "/peak_death_cell", pdc);
}

// /frames' rows: index, time and the timestep (DEM) or the file, CRC and size (images).
void StoreWriter::append_frame_rows(Store& s, std::int64_t j0, std::int64_t n, const std::vector<FrameWork>& work) {
  std::vector<std::int64_t> index, bytes;
  std::vector<double> time;
  std::vector<std::string> files;
  std::vector<std::uint32_t> crc;
  for (std::int64_t i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(j0 + i);
    index.push_back(p_.frames[j]);
    time.push_back(p_.times[j]);
    if (!d_.dem) files.push_back(file_of(j0 + i));
    crc.push_back(work[static_cast<std::size_t>(i)].crc);
    bytes.push_back(work[static_cast<std::size_t>(i)].bytes);
  }
  s.append<std::int64_t>("/frames/index", index);
  s.append<double>("/frames/time", time);
  if (d_.dem) {
    std::vector<std::int64_t> ts;
    for (std::int64_t i = 0; i < n; ++i) ts.push_back(work[static_cast<std::size_t>(i)].timestep);
    s.append<std::int64_t>("/frames/timestep", ts);
  } else {
    s.append_strings("/frames/file", files);
    s.append<std::uint32_t>("/frames/crc32", crc);
    s.append<std::int64_t>("/frames/bytes", bytes);
    if (skip_bad_) append_skipped(s, j0, n, work);
  }
}

// frames.skip_bad: the skipped flags, and the skipped frames with why.
void StoreWriter::append_skipped(Store& s, std::int64_t j0, std::int64_t n, const std::vector<FrameWork>& work) {
  std::vector<std::uint8_t> flag;
  std::vector<std::int64_t> at;
  std::vector<std::string> why;
  for (std::int64_t i = 0; i < n; ++i) {
    const auto& r = work[static_cast<std::size_t>(i)].bad_reason;
    flag.push_back(r.empty() ? 0 : 1);
    if (r.empty()) continue;
    at.push_back(j0 + i);
    why.push_back(r);
  }
  s.append<std::uint8_t>("/frames/skipped", flag);
  if (!at.empty()) {
    s.append<std::int64_t>("/skipped/frame", at);
    s.append_strings("/skipped/reason", why);
    frames_skipped_ += static_cast<std::int64_t>(at.size());
    s.set_attr("/skipped", "count", frames_skipped_);
  }
}

// Each stored dim's points and offsets.
void StoreWriter::append_diagrams(Store& s, std::int64_t n, const std::vector<FrameWork>& work) {
  for (int dim : p_.stored_dims) {
    const std::string g = diagram_group(dim);
    auto& last = last_offset_[g + "/offsets"];
    std::vector<double> birth, death;
    std::vector<std::uint8_t> ess;
    std::vector<std::int64_t> bc, dc, off;
    for (std::int64_t i = 0; i < n; ++i) {
      for (const auto& pt : work[static_cast<std::size_t>(i)].diagram.points) {
        if (pt.dim != dim) continue;
        birth.push_back(pt.birth);
        death.push_back(pt.death);
        ess.push_back(pt.essential ? 1 : 0);
        bc.push_back(pt.birth_cell);
        dc.push_back(pt.death_cell);
      }
      off.push_back(last + static_cast<std::int64_t>(birth.size()));
    }
    s.append<double>(g + "/birth", birth);
    s.append<double>(g + "/death", death);
    s.append<std::uint8_t>(g + "/essential", ess);
    s.append<std::int64_t>(g + "/birth_cell", bc);
    s.append<std::int64_t>(g + "/death_cell", dc);
    s.append<std::int64_t>(g + "/offsets", off);
    last += static_cast<std::int64_t>(birth.size());
  }
}

// One value per frame of every measure and W2 series.
void StoreWriter::append_series(Store& s, std::int64_t j0, std::int64_t n, const std::vector<FrameWork>& work) const {
  for (std::int64_t i = 0; i < n; ++i)  // one value per measure name, in its order
    if (work[static_cast<std::size_t>(i)].measures.size() != measure_names_.size())
      throw std::logic_error("frame " + std::to_string(j0 + i) + ": " +
                             std::to_string(work[static_cast<std::size_t>(i)].measures.size()) +
                             " measures for " + std::to_string(measure_names_.size()) + " names");
  for (std::size_t m = 0; m < measure_names_.size(); ++m) {
    std::vector<double> v;
    for (std::int64_t i = 0; i < n; ++i) v.push_back(work[static_cast<std::size_t>(i)].measures[m]);
    s.append<double>("/series/" + measure_names_[m], v);
  }
  for (std::size_t k = 0; k < p_.w2_dims.size(); ++k) {
    std::vector<double> v;
    for (std::int64_t i = 0; i < n; ++i) v.push_back(work[static_cast<std::size_t>(i)].w2[k]);
    s.append<double>("/series/w2_" + std::to_string(p_.w2_dims[k]), v);
  }
}

// One row per cell: the class's point, then the cell's columns.
void StoreWriter::append_cycles(Store& s, std::int64_t n, const std::vector<FrameWork>& work) {
  for (int dim : p_.cycle_dims) {
    const std::string g = cycle_group(dim);
    const auto names = cycle_columns(d_.dem.has_value(), dim);
    const std::size_t stride = names.size() - 1;
    std::vector<std::vector<std::int64_t>> cols(names.size());
    std::vector<std::int64_t> off;
    auto& last = last_offset_[g + "/offsets"];
    for (std::int64_t i = 0; i < n; ++i) {
      for (const auto& c : work[static_cast<std::size_t>(i)].cycles) {
        if (c.dim != dim) continue;
        for (std::size_t k = 0; k + stride <= c.cells.size(); k += stride) {
          cols[0].push_back(c.point);
          for (std::size_t m = 0; m < stride; ++m) cols[m + 1].push_back(c.cells[k + m]);
        }
      }
      off.push_back(last + static_cast<std::int64_t>(cols[0].size()));
    }
    for (std::size_t m = 0; m < names.size(); ++m) s.append<std::int64_t>(g + "/" + names[m], cols[m]);
    s.append<std::int64_t>(g + "/offsets", off);
    last += static_cast<std::int64_t>(cols[0].size());
  }
}

// Each w2 dim's change maps: the matching's pixels (contacts and particles) and costs.
void StoreWriter::append_change_maps(Store& s, std::int64_t n, const std::vector<FrameWork>& work) {
  for (std::size_t k = 0; k < p_.w2_dims.size(); ++k) {
    const std::string g = change_group(p_.w2_dims[k]);
    std::vector<std::int64_t> x, y, off, part, poff;
    std::vector<double> cost, raster, pcost;
    auto& last = last_offset_[g + "/offsets"];
    auto& plast = last_offset_[g + "/particle_offsets"];
    for (std::int64_t i = 0; i < n; ++i) {
      const auto& c = work[static_cast<std::size_t>(i)].changes[k];
      x.insert(x.end(), c.x.begin(), c.x.end());
      y.insert(y.end(), c.y.begin(), c.y.end());
      cost.insert(cost.end(), c.cost.begin(), c.cost.end());
      if (!work[static_cast<std::size_t>(i)].bad_reason.empty() && !d_.dem)  // skipped: NaN over the frame's blocks
        raster.insert(raster.end(), static_cast<std::size_t>(raster_cells_), std::numeric_limits<double>::quiet_NaN());
      else
        raster.insert(raster.end(), c.raster.begin(), c.raster.end());
      off.push_back(last + static_cast<std::int64_t>(cost.size()));
      part.insert(part.end(), c.particle.begin(), c.particle.end());
      pcost.insert(pcost.end(), c.particle_cost.begin(), c.particle_cost.end());
      poff.push_back(plast + static_cast<std::int64_t>(pcost.size()));
    }
    s.append<std::int64_t>(g + map_x(), x);
    s.append<std::int64_t>(g + map_y(), y);
    s.append<double>(g + "/cost", cost);
    s.append<std::int64_t>(g + "/offsets", off);
    last += static_cast<std::int64_t>(cost.size());
    plast += static_cast<std::int64_t>(pcost.size());
    if (d_.dem) {
      s.append<std::int64_t>(g + "/particle", part);
      s.append<double>(g + "/particle_cost", pcost);
      s.append<std::int64_t>(g + "/particle_offsets", poff);
    } else {
      s.append<double>(g + "/raster", raster);
    }
  }
}

// Each point's track and previous point, fed to the chains in frame order.
void StoreWriter::append_track_rows(Store& s, std::int64_t j0, std::int64_t n, const std::vector<FrameWork>& work) {
  for (std::size_t k = 0; k < chains_.size(); ++k) {  // in frame order: ids are a sequential scan
    const int dim = p_.w2_dims[k];
    std::vector<std::int64_t> prev, ids;
    auto& ended = ended_[k];
    for (std::int64_t i = 0; i < n; ++i) {
      const auto& w = work[static_cast<std::size_t>(i)];
      const auto pts = w.diagram.of_dim(dim);
      const auto got = chains_[k].step(j0 + i, pts, w.previous[k]);
      ids.insert(ids.end(), got.begin(), got.end());
      prev.insert(prev.end(), w.previous[k].begin(), w.previous[k].end());
      for (auto& t : chains_[k].take_ended()) ended.push_back(t);
    }
    s.append<std::int64_t>(track_group(dim) + "/previous", prev);
    s.append<std::int64_t>(track_group(dim) + "/track", ids);
    // Summaries go out in batches (8 small appends a chunk doubled a small-frame run's
    // store time); the batches depend on the frames only, so every run writes them alike.
    if (ended.size() >= kTrackBatch) {
      append_tracks(s, dim, ended);
      ended.clear();
    }
  }
}

// The preview frame's raw and processed images, when this chunk has it.
void StoreWriter::append_preview(Store& s, std::int64_t j0, std::int64_t n, const std::vector<FrameWork>& work) {
  for (std::int64_t i = 0; i < n; ++i) {
    auto& w = work[static_cast<std::size_t>(i)];
    if (!w.raw) continue;
    s.write<std::uint8_t>("/previews/raw", w.raw->pixels,
                          {static_cast<std::uint64_t>(w.raw->height), static_cast<std::uint64_t>(w.raw->width)});
    s.write<std::uint8_t>("/previews/processed", w.processed->pixels,
                          {static_cast<std::uint64_t>(w.processed->height),
                           static_cast<std::uint64_t>(w.processed->width)});
    s.set_attr("/previews", "frame", j0 + i);
    s.set_attr("/previews", "file", file_of(j0 + i));
  }
}

// One chunk of frames, dataset group by dataset group (the same calls in the same order
// for the same frames: the same bytes).
void StoreWriter::append(Store& s, std::int64_t j0, std::int64_t n, std::vector<FrameWork>& work) {
  if (n == 0) return;
  append_frame_rows(s, j0, n, work);
  append_diagrams(s, n, work);
  append_series(s, j0, n, work);
  if (d_.cycles > 0) append_cycles(s, n, work);
  if (d_.change_maps) append_change_maps(s, n, work);
  append_track_rows(s, j0, n, work);
  append_preview(s, j0, n, work);
}
}  // namespace forcescape::pipeline::run_detail
