// The planner (plan.hpp).
#include "forcescape/pipeline/plan.hpp"

#include "dem_source.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <system_error>

#include <zlib.h>

#include "forcescape/dem/dump_reader.hpp"
#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/topology/distance_series.hpp"
#include "forcescape/io/inputs.hpp"

namespace forcescape::pipeline {

namespace {

std::string dims_text(const std::vector<int>& dims) {
  if (dims.empty()) return "none";
  std::string s;
  for (int d : dims) {
    if (!s.empty()) s += ',';
    s += std::to_string(d);
  }
  return s;
}

std::uintmax_t size_of(const std::string& path) {
  std::error_code ec;
  const auto n = std::filesystem::file_size(path, ec);
  return ec ? 0 : n;
}

std::string seconds_text(double s) {
  if (s < 1) return "< 1 s";
  std::ostringstream o;
  o.precision(s < 100 ? 2 : 3);
  o << "~" << s << " s";
  return o.str();
}

// Each stage's estimated CPU cost, from what the plan knows without decoding a frame
// (file sizes, counts) and rates measured on the development machine (2 cores, loaded):
// DEM dumps are read and their flag persistence computed at about 20 MB/s of contact
// dump; image frames at about 20 frames/s per MB of frame file (issue 13: 19.7 frames/s,
// 1 MP PNG); a W2 pair of dim-1 DEM diagrams of n points costs about
// 3 ms (n / 550)^2 CPU exact (bench_distances heatmap, docs/distances.md), and a dim-0
// or image pair about the same per point. Estimates, to see which stage dominates;
// the run's --timings give the real ones.
std::string cost_lines(const Plan& p, const RunDescription& d) {
  std::ostringstream s;
  const double frames = static_cast<double>(p.frames.size());
  const double share = p.sequence_frames > 0 ? frames / static_cast<double>(p.sequence_frames) : 0;
  double frame_s = 0, points = 0;
  std::string what;
  if (d.dem) {
    const std::string& contacts = d.dem->contacts.empty() ? d.dem->atoms : d.dem->contacts;
    const double bytes = static_cast<double>(size_of(contacts)) * share;
    frame_s = bytes / 20e6;
    // about 90 bytes a contact row; the dim-1 diagram of a 3D packing holds about 0.4
    // points per contact (A_mu0p1: 1,560 contacts, 613 points)
    points = p.sequence_frames > 0 ? 0.4 * static_cast<double>(size_of(contacts)) /
                                         (90.0 * static_cast<double>(p.sequence_frames))
                                   : 0;
    what = io::format_double(std::round(bytes / 1e5) / 10) + (d.dem->contacts.empty() ? " MB of particles" : " MB of contacts");
  } else {
    double bytes = 0;
    for (auto j : p.frames) bytes += static_cast<double>(size_of(p.files[static_cast<std::size_t>(j)]));
    frame_s = bytes / 1e6 / 20.0;
    what = io::format_double(std::round(bytes / 1e5) / 10) + " MB of frame files";
  }
  s << "  cost        frames: " << p.frames.size() << " (" << what << "), " << seconds_text(frame_s) << "\n";
  const double pair_s = points > 0 ? 0.003 * (points / 550) * (points / 550) : 0;
  auto pairs_line = [&](const char* label, double pairs, double factor = 1.0, const char* why = "") {
    s << "  cost        " << label << ": " << static_cast<std::int64_t>(pairs) << " pairs";
    if (pair_s > 0)
      s << " of ~" << static_cast<std::int64_t>(points) << " points, " << seconds_text(pairs * pair_s * factor) << " CPU"
        << why;
    s << "\n";
  };
  if (!p.w2_dims.empty())
    pairs_line("distances", std::max(0.0, frames - d.w2_stride) * static_cast<double>(p.w2_dims.size()));
  // An approximate heat map brackets most pairs of a row from their neighbour instead of
  // solving them (topology/src/wasserstein_bracket.cpp): at rel_error = 0.01 the A_mu0p1
  // map took 9.4 s against 13.9 s exact (bench_distances heatmap, docs/distances.md).
  const bool bracketed = topology::matrix_brackets_pairs(wasserstein_options(d));
  if (p.heatmap)
    pairs_line("heat map", static_cast<double>(p.heatmap_count * (p.heatmap_count - 1) / 2), bracketed ? 0.68 : 1.0,
               bracketed ? " (rel_error > 0: the pairs bracketed from their neighbours are not solved)" : "");
  if (!d.correlations.empty()) {
    const double ops = static_cast<double>(d.correlations.size()) * (2.0 * d.max_lag + 1) * frames *
                       (1.0 + d.surrogates);
    s << "  cost        correlation: " << d.correlations.size() << " pairs x " << 2 * d.max_lag + 1
      << " lags" << (d.surrogates > 0 ? " x " + std::to_string(d.surrogates + 1) + " series" : "") << ", "
      << seconds_text(ops / 2e8) << "\n";
  }
  if (!d.report.empty()) s << "  cost        report: " << seconds_text(0.02 * static_cast<double>(p.series.size())) << "\n";
  return s.str();
}

// A dry run reads no frame (issue 14.2; `run --help`: "reads file names, no frame"), so
// it reads at most about 1 MB of a dump, whatever its size (the full plan reads it all
// once, as long as the run's own reading of a 300,000-frame dump):
//  - a dump of at most 1 MB (after gzip) is counted from its ITEM: TIMESTEP headers;
//  - a larger plain file is sampled in 16 windows of 64 KB spread evenly over it; every
//    frame header in a window gives that frame's bytes (the header plus NUMBER OF
//    ATOMS|ENTRIES rows of the window's mean row length), and the count is the file's
//    size over their mean. Windows pick headers uniformly, so frames of every part of
//    the run (a contact dump grows as the packing is loaded) weigh the same;
//  - a larger gzip file, which has no cheap middle, by the headers of its first 1 MB,
//    its size scaled by that part's compression ratio.
// The timesteps go on from the first at the step between the first two seen (1 when
// no window holds two).
constexpr std::size_t kDumpWindow = 64 * 1024;
constexpr std::size_t kDumpWindows = 16;
constexpr std::size_t kDumpExact = kDumpWindow * kDumpWindows;  // 1 MB

struct DumpSample {
  std::int64_t headers = 0;           // "ITEM: TIMESTEP" lines
  std::vector<std::int64_t> steps;    // their timesteps, in order
  std::int64_t step = 0;              // between two consecutive headers of the sample
  std::vector<double> frame_bytes;    // one per header whose row count it holds
};

// Frame headers in `text`. A window other than the first starts mid-line: its first
// line is skipped; the last line is used only when complete (or `to_end`).
void scan_dump(std::string_view text, bool at_start, bool to_end, DumpSample& s) {
  struct Open {
    double header_bytes;
    std::int64_t rows;
  };
  std::vector<Open> open;  // headers of this text, their row counts
  std::size_t row_bytes = 0, row_count = 0, header_begin = 0;
  int expect = 0;  // 1: a timestep line, 2: a count line
  bool in_rows = false, have_step = false;
  std::int64_t prev_step = 0;
  std::size_t off = 0;
  if (!at_start) off = text.find('\n') == std::string_view::npos ? text.size() : text.find('\n') + 1;
  while (off < text.size()) {
    const std::size_t nl = text.find('\n', off);
    if (nl == std::string_view::npos && !to_end) break;  // cut by the window
    const std::size_t end = nl == std::string_view::npos ? text.size() : nl;
    std::string_view line = text.substr(off, end - off);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto number = [&](std::int64_t& v) {
      const auto b = line.find_first_not_of(" \t");
      return b != std::string_view::npos &&
             std::from_chars(line.data() + b, line.data() + line.size(), v).ec == std::errc();
    };
    if (line.rfind("ITEM: TIMESTEP", 0) == 0) {
      ++s.headers;
      header_begin = off;
      in_rows = false;
      expect = 1;
    } else if (expect == 1) {
      std::int64_t v = 0;
      if (number(v)) {
        if (have_step && s.step == 0 && v > prev_step) s.step = v - prev_step;
        s.steps.push_back(v);
        prev_step = v;
        have_step = true;
      } else {
        have_step = false;
      }
      expect = 0;
    } else if (line.rfind("ITEM: NUMBER OF", 0) == 0) {
      expect = 2;
    } else if (expect == 2) {
      std::int64_t n = 0;
      if (number(n) && n >= 0) open.push_back({0, n});
      expect = 0;
    } else if (line.rfind("ITEM: ATOMS", 0) == 0 || line.rfind("ITEM: ENTRIES", 0) == 0) {
      if (!open.empty() && open.back().header_bytes == 0) open.back().header_bytes = static_cast<double>(end + 1 - header_begin);
      in_rows = true;
    } else if (in_rows && nl != std::string_view::npos) {
      row_bytes += end + 1 - off;
      ++row_count;
    }
    off = end + 1;
  }
  const double mean = row_count > 0 ? static_cast<double>(row_bytes) / static_cast<double>(row_count) : 0;
  for (const auto& o : open)
    if (o.header_bytes > 0 && (mean > 0 || o.rows == 0))
      s.frame_bytes.push_back(o.header_bytes + static_cast<double>(o.rows) * mean);
}

void estimate_dump_frames(const std::string& path, Plan& p) {
  gzFile gz = gzopen(path.c_str(), "rb");
  if (!gz) throw io::InputError::at(path, io::cannot_open_reason(path, "cannot open file"));
  gzbuffer(gz, 8192);  // a small input buffer: gzoffset() then measures what the head used
  const bool plain = gzdirect(gz) != 0;
  const double size = static_cast<double>(size_of(path));
  std::string head(plain ? std::min(kDumpExact, kDumpWindow) : kDumpExact, '\0');
  if (plain && size <= static_cast<double>(kDumpExact)) head.resize(kDumpExact);
  const int got = gzread(gz, head.data(), static_cast<unsigned>(head.size()));
  const auto consumed = static_cast<double>(gzoffset(gz));
  int errnum = 0;
  const std::string gzerr = got < 0 ? gzerror(gz, &errnum) : "";
  gzclose(gz);
  if (got < 0) throw io::InputError::at(path, "cannot read the first frame's header: " + gzerr);
  const bool whole = static_cast<std::size_t>(got) < head.size();
  head.resize(static_cast<std::size_t>(got));
  DumpSample s;
  scan_dump(head, true, whole, s);
  if (s.steps.empty())
    throw io::InputError::at(path, "not a LAMMPS dump: no ITEM: TIMESTEP line followed by its timestep in " +
                                       (whole ? std::string("the file") : "its first " + std::to_string(head.size() / 1024) + " KB"));
  const std::int64_t first = s.steps.front();
  std::int64_t frames = 0;
  if (whole) {
    frames = s.headers;
  } else {
    double total = size;
    if (plain) {  // the other windows, evenly spread up to the end
      std::ifstream in(path, std::ios::binary);
      std::string w(kDumpWindow, '\0');
      for (std::size_t k = 1; k < kDumpWindows; ++k) {
        const double at = (size - static_cast<double>(kDumpWindow)) * static_cast<double>(k) /
                          static_cast<double>(kDumpWindows - 1);
        in.clear();
        in.seekg(static_cast<std::streamoff>(at));
        in.read(w.data(), static_cast<std::streamsize>(kDumpWindow));
        scan_dump(std::string_view(w.data(), static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount()))),
                  false, k + 1 == kDumpWindows, s);
      }
    } else if (consumed > 0) {
      total = size * static_cast<double>(got) / consumed;
    }
    if (s.frame_bytes.empty())
      throw io::InputError::at(path, "cannot estimate its frames: no complete frame header in the " +
                                         std::to_string((plain ? kDumpExact : head.size()) / 1024) + " KB sampled");
    double sum = 0;
    for (double b : s.frame_bytes) sum += b;
    frames = std::max<std::int64_t>(
        1, static_cast<std::int64_t>(std::llround(total / std::max(1.0, sum / static_cast<double>(s.frame_bytes.size())))));
    p.frames_estimated = true;
  }
  const std::int64_t step = s.step > 0 ? s.step : 1;
  p.timesteps.resize(static_cast<std::size_t>(frames));
  if (whole) p.timesteps.assign(s.steps.begin(), s.steps.end());
  p.timesteps.resize(static_cast<std::size_t>(frames), first);
  if (!whole)
    for (std::int64_t k = 0; k < frames; ++k) p.timesteps[static_cast<std::size_t>(k)] = first + k * step;
}

// The frames of an image sequence: the folder's numbered files or the glob's matches.
void list_image_frames(const RunDescription& d, Plan& p) {
  p.input = "frames";
  p.source = d.frames->source;
  p.files = imaging::is_glob(d.frames->source) ? imaging::expand_glob(d.frames->source)
                                               : imaging::list_frame_folder(d.frames->source);
  p.sequence_frames = static_cast<std::int64_t>(p.files.size());
  for (int dim : d.dims)
    if (dim > 1)
      throw io::InputError::at(d.file, d.line_of("compute.dims"),
                               "compute.dims: image frames have dims 0 and 1 only");
}

// The frames of a DEM source and their timesteps (a dry run's dump: estimated).
void list_dem_frames(const RunDescription& d, const PlanOptions& o, Plan& p) {
  p.input = "dem";
  // An H5MD file and PeGS2 solutions carry their contacts; a dump or CSV pair names its
  // contact file, or has its contacts detected from geometry.
  const bool contacts_inside = d.dem->format == "h5md" || d.dem->format == "pegs2";
  p.source = d.dem->atoms + (!d.dem->contacts.empty()                    ? " + " + d.dem->contacts
                             : contacts_inside && !d.dem->detect_contacts ? std::string(" (contacts in the file)")
                                                                          : std::string(" (contacts detected)"));
  if (d.dem->format == "dump" && o.dry_run) {
    estimate_dump_frames(d.dem->atoms, p);
    if (d.dem->skip_unmatched)
      p.notes.push_back("dem.skip_unmatched: the frame count is the atom file's; frames whose timestep the "
                        "contact file lacks are skipped by the run");
  } else if (d.dem->format == "dump" && !d.dem->skip_unmatched) {
    // One pass over the atom file that parses no column: the frame count and timesteps.
    dem::DumpReader r(d.dem->atoms);
    r.set_selector([](const std::vector<std::string>& cols) { return std::vector<bool>(cols.size(), false); });
    dem::DumpFrame f;
    while (r.next(f)) p.timesteps.push_back(f.timestep);
  } else {  // CSV tables and PeGS2 files, and a dump pair whose unmatched timesteps are
            // skipped (only reading both files says which frames remain): read through once
    dem::FrameSource src(dem_source_spec(*d.dem));
    dem::ContactNetwork net;
    while (src.skip(net)) p.timesteps.push_back(net.timestep);
  }
  p.sequence_frames = static_cast<std::int64_t>(p.timesteps.size());
  if (p.sequence_frames == 0) throw io::InputError::at(d.dem->atoms, "no frames");
}

// An estimate may be short of what the description selects: the run checks it.
void extend_estimate(const RunDescription& d, Plan& p) {
  const std::int64_t need = std::max(d.first, d.last) + 1;
  if (need > p.sequence_frames) {
    p.notes.push_back("[select] reaches frame " + std::to_string(need - 1) + ", past the ~" +
                      std::to_string(p.sequence_frames) + " estimated: the run checks it against the real count");
    const std::int64_t step = p.timesteps.size() >= 2 ? p.timesteps[1] - p.timesteps[0] : 1;
    while (static_cast<std::int64_t>(p.timesteps.size()) < need) p.timesteps.push_back(p.timesteps.back() + step);
    p.sequence_frames = need;
  }
}

// The selected frames and their times; returns the last frame of the selection.
std::int64_t select_frames(const RunDescription& d, Plan& p) {
  const std::int64_t last = d.last < 0 ? p.sequence_frames - 1 : d.last;
  if (d.first >= p.sequence_frames)
    throw io::InputError::at(d.file, d.line_of("select.first"),
                             "select.first = " + std::to_string(d.first) + " but the input has " +
                                 std::to_string(p.sequence_frames) + " frames");
  if (last >= p.sequence_frames)
    throw io::InputError::at(d.file, d.line_of("select.last"),
                             "select.last = " + std::to_string(last) + " but the input has " +
                                 std::to_string(p.sequence_frames) + " frames");
  const double rate = d.frames ? d.frames->rate : d.dem->rate;
  const double t0 = d.frames ? d.frames->t0 : d.dem->t0;
  const double dt = d.dem ? d.dem->dt : 0;
  // frames.timestamps (series images --timestamps): frame i at the file's i-th time.
  std::optional<imaging::FrameTimes> stamps;
  if (d.frames && !d.frames->timestamps.empty()) stamps = imaging::FrameTimes::from_file(d.frames->timestamps);
  for (std::int64_t i = d.first; i <= last; i += d.stride) {
    p.frames.push_back(i);
    p.times.push_back(stamps ? stamps->at(i)
                      : dt > 0 ? static_cast<double>(p.timesteps[static_cast<std::size_t>(i)]) * dt
                               : t0 + static_cast<double>(i) / rate);
  }
  if (stamps)
    for (std::size_t k = 1; k < p.times.size(); ++k)
      if (!(p.times[k] > p.times[k - 1]))
        throw io::InputError::at(d.frames->timestamps, "frame " + std::to_string(p.frames[k]) + " at " +
                                                           io::format_double(p.times[k]) + " s is not after frame " +
                                                           std::to_string(p.frames[k - 1]) + " at " +
                                                           io::format_double(p.times[k - 1]) +
                                                           " s: timestamps must increase");
  p.frame_spacing = p.frames.size() > 1 ? (p.times[1] - p.times[0]) : static_cast<double>(d.stride) / rate;
  if (p.frames.size() < 2 && (!d.w2_dims.empty() || !d.correlations.empty()))
    throw io::InputError::at(d.file, "the selection holds " + std::to_string(p.frames.size()) +
                                         " frame(s): distances and correlations need >= 2");
  return last;
}

// Report frames are selected-frame indices: out of range is an error, not clamped
// (report.frame) or dropped (report.diagram_frames).
void check_report_frames(const RunDescription& d, const Plan& p) {
  const auto n_sel = static_cast<std::int64_t>(p.frames.size());
  if (d.report_frame && *d.report_frame >= n_sel)
    throw io::InputError::at(d.file, d.line_of("report.frame"),
                             "report.frame = " + std::to_string(*d.report_frame) + " but the selection holds " +
                                 std::to_string(n_sel) + " frames (valid: 0.." + std::to_string(n_sel - 1) + ")");
  for (auto f : d.report_diagram_frames)
    if (f >= n_sel)
      throw io::InputError::at(d.file, d.line_of("report.diagram_frames"),
                               "report.diagram_frames: frame " + std::to_string(f) + " but the selection holds " +
                                   std::to_string(n_sel) + " frames (valid: 0.." + std::to_string(n_sel - 1) + ")");
}

// The dims stored, and computed by the engine (the heat map's and W2's dims are kept:
// they are read back).
void plan_dims(const RunDescription& d, Plan& p) {
  p.stored_dims = d.dims;
  p.w2_dims = d.w2_dims;
  std::vector<int> engine = d.dims;
  for (int dim : d.w2_dims) engine.push_back(dim);
  if (d.heatmap) {
    const auto n = static_cast<std::int64_t>(p.frames.size());
    if (d.heatmap->first >= n)
      throw io::InputError::at(d.file, d.line_of("compute.heatmap"),
                               "compute.heatmap starts at selected frame " +
                                   std::to_string(d.heatmap->first) + " but only " +
                                   std::to_string(n) + " frames are selected");
    p.heatmap = true;
    p.heatmap_first = d.heatmap->first;
    p.heatmap_count = std::min(d.heatmap->second, n - d.heatmap->first);
    if (p.heatmap_count < 2)
      throw io::InputError::at(d.file, d.line_of("compute.heatmap"),
                               "compute.heatmap window holds fewer than 2 selected frames");
    if (p.heatmap_count < d.heatmap->second)
      p.notes.push_back("heat map window clipped to " + std::to_string(p.heatmap_count) +
                        " frames (the selection ends)");
    engine.push_back(d.heatmap_dim);
    // The heat map reads its frames' diagrams back from the store: they must be kept.
    if (std::find(p.stored_dims.begin(), p.stored_dims.end(), d.heatmap_dim) == p.stored_dims.end())
      p.stored_dims.push_back(d.heatmap_dim);
  }
  for (int dim : d.w2_dims)  // W2 to the previous frame reads it back on resume
    if (std::find(p.stored_dims.begin(), p.stored_dims.end(), dim) == p.stored_dims.end())
      p.stored_dims.push_back(dim);
  std::sort(p.stored_dims.begin(), p.stored_dims.end());
  for (int dim : engine) p.engine_dims.add(dim);
}

// What the run leaves out, and the classes whose cycles it stores.
void plan_notes_and_cycles(const RunDescription& d, Plan& p, std::int64_t last) {
  if (!p.engine_dims.has(1))
    p.notes.push_back(d.dem ? "dim 1 not computed: no beta1 output asked for (no triangles)"
                            : "dim 1 not computed: no beta1 output asked for (no dual pass)");
  if (d.w2_dims.empty() && !d.heatmap) p.notes.push_back("no distances: none asked for");
  if (d.dem && !d.classical) p.notes.push_back("no classical measures: compute.classical = false");
  if (d.frames && d.frames->rescale == "global") {
    if (d.frames->rescale_range) p.global_range = d.frames->rescale_range;
    else p.global_range_pass = true;
  }
  if (d.cycles > 0) {
    if (!d.cycles_dims.empty()) {
      p.cycle_dims = d.cycles_dims;
    } else {
      for (int dim : {0, 1})
        if (std::find(p.stored_dims.begin(), p.stored_dims.end(), dim) != p.stored_dims.end()) p.cycle_dims.push_back(dim);
    }
  }
  if (d.stride > 1 || d.first > 0 || last < p.sequence_frames - 1)
    p.notes.push_back(std::to_string(p.sequence_frames - static_cast<std::int64_t>(p.frames.size())) +
                      " of " + std::to_string(p.sequence_frames) +
                      " frames outside the selection are never read");
}

}  // namespace

Plan make_plan(const RunDescription& d, const PlanOptions& o) {
  Plan p;
  if (d.frames)
    list_image_frames(d, p);
  else
    list_dem_frames(d, o, p);
  if (p.frames_estimated) extend_estimate(d, p);
  const std::int64_t last = select_frames(d, p);
  check_report_frames(d, p);
  plan_dims(d, p);
  plan_notes_and_cycles(d, p, last);
  p.classical = d.classical;
  p.series = produced_series(d);
  return p;
}

std::string format_plan(const Plan& p, const RunDescription& d) {
  std::ostringstream s;
  s << "plan for run '" << d.name << "' (" << (d.file.empty() ? "<text>" : d.file) << ")\n";
  s << "  input       " << p.input << " " << p.source << ": "
    << (p.frames_estimated ? "~" + std::to_string(p.sequence_frames) +
                                 " frames (estimated from 1 MB of samples: a dry run reads no frame)"
                           : std::to_string(p.sequence_frames) + " frames")
    << "\n";
  if (d.dem) {
    s << "  network     " << d.dem->format << " source"
      << (d.dem->detect_contacts ? ", contacts detected (" + d.dem->force_model + ", kn " + io::format_double(d.dem->kn) + ")" : "")
      << ", weight " << d.dem->weight << (d.dem->format == "pegs2" || d.dem->detect_contacts ? "" : ", columns " + d.dem->columns)
      << (d.dem->exclude_walls ? ", wall contacts excluded" : "")
      << (d.dem->cutoff > 0 ? ", contacts below " + io::format_double(d.dem->cutoff) + " dropped" : "") << "\n";
    if (d.classical) s << "  classical   " << classical_series(d).size() << " static measures per frame (mu = "
                       << io::format_double(d.dem->mu) << ")\n";
  }
  s << "  selection   " << p.frames.size() << " frames (first " << d.first << ", last "
    << (d.last < 0 ? p.sequence_frames - 1 : d.last) << ", stride " << d.stride << "), "
    << io::format_double(p.frame_spacing) << " s apart\n";
  if (d.frames) {
    const auto& f = *d.frames;
    s << "  preprocess  channel " << f.channel << ", threshold "
      << (f.threshold < 0 ? std::string("none")
                          : (f.threshold_mode == "percentile" ? "p" : "") + io::format_double(f.threshold))
      << ", rescale " << f.rescale << (p.global_range_pass ? " (one range pass over the selection)" : "")
      << (p.global_range ? " (range " + std::to_string(p.global_range->first) + ".." + std::to_string(p.global_range->second) + " given)" : "")
      << ", closing radius " << f.close_radius << ", " << f.connectivity << "-connectivity\n";
  }
  std::vector<int> eng;
  for (int dim = 0; dim <= 2; ++dim)
    if (p.engine_dims.has(dim)) eng.push_back(dim);
  s << "  persistence dims " << dims_text(eng) << " per frame; diagrams stored for dims "
    << dims_text(p.stored_dims) << "\n";
  std::string measures;
  if (d.tp) measures += " tp";
  if (d.counts) measures += " count";
  if (d.mean_lifespan) measures += " mean_lifespan";
  if (!d.bands.empty()) measures += " bands(" + std::to_string(d.bands.size()) + ")";
  s << "  measures   " << (measures.empty() ? " none" : measures) << " in dims " << dims_text(d.dims)
    << "\n";
  if (!p.w2_dims.empty())
    s << "  distances   W" << (std::isinf(d.q) ? std::string("inf") : io::format_double(d.q))
      << " to the frame " << d.w2_stride << " earlier, dims " << dims_text(p.w2_dims)
      << (d.rel_error > 0 ? ", rel. error " + io::format_double(d.rel_error) : ", exact") << "\n";
  if (p.heatmap)
    s << "  heat map    dim " << d.heatmap_dim << ", selected frames " << p.heatmap_first << ".."
      << p.heatmap_first + p.heatmap_count - 1 << " (" << p.heatmap_count * (p.heatmap_count - 1) / 2
      << " pairs)\n";
  for (const auto& sig : d.signals)
    s << "  signal      " << sig.name << " = " << sig.file << " column '" << sig.value_column << "'"
      << (sig.time_column.empty() ? " (one row per frame)" : " at times '" + sig.time_column + "'")
      << "\n";
  for (const auto& c : d.correlations)
    s << "  correlate   r(" << c.x << ", " << c.y << ") at lags -" << d.max_lag << ".." << d.max_lag
      << (d.surrogates > 0 ? ", " + std::to_string(d.surrogates) + " surrogates" : "") << "\n";
  if (!d.events_velocity.empty()) {
    s << "  events      slips from '" << d.events_velocity << "', averages over [-"
      << d.events_before << ", " << d.events_after << "] frames of";
    for (const auto& e : d.events_series) s << " " << e;
    s << "\n";
  }
  s << "  store       " << d.store << " (flushed every " << d.chunk << " frames; resumable)\n";
  if (!d.report.empty()) s << "  report      " << d.report << "\n";
  for (const auto& n : p.notes) s << "  skipped     " << n << "\n";
  s << cost_lines(p, d);
  return s.str();
}

}  // namespace forcescape::pipeline
