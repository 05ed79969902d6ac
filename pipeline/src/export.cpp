// CSV export of a store (export.hpp).
#include "forcescape/pipeline/export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "analysis.hpp"
#include "forcescape/correlate/correlation_table.hpp"
#include "forcescape/correlate/slip_events.hpp"
#include "forcescape/io/diagram_csv.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/io/output_file.hpp"
#include "forcescape/pipeline/store.hpp"
#include "forcescape/pipeline/store_layout.hpp"

namespace forcescape::pipeline {

namespace fs = std::filesystem;

namespace {


// One exported file: written aside (io::OutputFile) and committed, then listed in
// `written`, by close() at the end of its block; an error on the way leaves the previous
// file of that name.
class CsvFile {
 public:
  CsvFile(const fs::path& dir, const std::string& name, std::vector<std::string>& written)
      : file_((dir / name).string()), written_(written) {}
  std::ostream& out() { return file_.stream(); }
  void close() {
    file_.commit();
    written_.push_back(file_.path());
  }

 private:
  io::OutputFile file_;
  std::vector<std::string>& written_;
};

std::string safe(const std::string& s) {  // file-name safe
  std::string o;
  for (char c : s) o += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') ? c : '_';
  return o;
}

// What every exported file reads: the store, the folder, the files written so far and
// the number of stored frames.
struct Export {
  Store& s;
  const fs::path& dir;
  std::vector<std::string>& written;
  std::int64_t n;
  std::uint64_t un;
};

// series.csv: one row per frame, every series and signal.
void export_series(const Export& ex) {
  auto& [s, dir, written, n, un] = ex;
  CsvFile f(dir, "series.csv", written);
  auto index = s.read_range<std::int64_t>("/frames/index", 0, un);
  auto time = s.read_range<double>("/frames/time", 0, un);
  const bool images = s.exists("/frames/file");
  std::vector<std::string> files;
  std::vector<std::int64_t> steps;
  if (images) files = s.read_strings("/frames/file");
  else steps = s.read_range<std::int64_t>("/frames/timestep", 0, un);
  std::vector<std::string> names = series_names(s);
  for (const auto& g : signal_names(s)) names.push_back(g);
  std::vector<std::vector<double>> cols;
  for (const auto& name : names) cols.push_back(read_series(s, name));
  auto& o = f.out();
  o << "frame,index,time," << (images ? "file" : "timestep");
  for (const auto& name : names) o << ',' << name;
  o << '\n';
  for (std::int64_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    o << k << ',' << index[i] << ',' << io::format_or_empty(time[i]) << ',';
    if (images) o << fs::path(files[i]).filename().string();
    else o << steps[i];
    for (const auto& c : cols) o << ',' << (i < c.size() ? io::format_or_empty(c[i]) : "");
    o << '\n';
  }
  f.close();
}

// diagrams.csv: every stored point of every frame, as `diagram` writes a diagram plus the
// frame column: an image's cells as pixel columns birth_x,birth_y,death_x,death_y (those
// of `diagram image`, io::grid_location_columns); a DEM frame's as the contact's index in
// the frame's network (birth_cell, death_cell: the store keeps no particle ids).
void export_diagrams(const Export& ex) {
  auto& [s, dir, written, n, un] = ex;
  CsvFile f(dir, "diagrams.csv", written);
  auto& o = f.out();
  const bool pixels = s.exists("/frames/file") && s.has_attr("/frames", "width");
  topology::Diagram shape;  // the frames' grid: the locations' columns are io's
  if (pixels) shape.shape = {s.attr_int("/frames", "width"), s.attr_int("/frames", "height"), 1};
  const io::LocationColumns loc = io::grid_location_columns(shape);
  o << "dim,birth,death,essential,frame";
  for (const auto& c : pixels ? loc.header : std::vector<std::string>{"birth_cell", "death_cell"}) o << ',' << c;
  o << '\n';
  topology::PersistencePoint pt;  // a row's two cells, as io's columns take them
  std::int64_t xy[io::LocationColumns::kMaxInts];
  auto put_cells = [&](std::int64_t birth_cell, std::int64_t death_cell) {
    if (!pixels) {
      o << ',' << birth_cell << ',' << death_cell;
      return;
    }
    pt.birth_cell = birth_cell;
    pt.death_cell = death_cell;
    loc.ints(pt, xy);
    for (std::size_t j = 0; j < loc.header.size(); ++j) {
      o << ',';
      if (xy[j] != io::LocationColumns::kEmptyCell) o << xy[j];
    }
  };
  for (int dim : stored_diagram_dims(s)) {
    const std::string g = diagram_group(dim);
    auto off = s.read_range<std::int64_t>(g + "/offsets", 0, un + 1);
    const auto total = static_cast<std::uint64_t>(off.back());
    auto b = s.read_range<double>(g + "/birth", 0, total);
    auto d = s.read_range<double>(g + "/death", 0, total);
    auto e = s.read_range<std::uint8_t>(g + "/essential", 0, total);
    auto bc = s.read_range<std::int64_t>(g + "/birth_cell", 0, total);
    auto dc = s.read_range<std::int64_t>(g + "/death_cell", 0, total);
    for (std::int64_t k = 0; k < n; ++k)
      for (auto i = static_cast<std::size_t>(off[static_cast<std::size_t>(k)]);
           i < static_cast<std::size_t>(off[static_cast<std::size_t>(k) + 1]); ++i) {
        o << dim << ',' << io::format_or_empty(b[i]) << ',' << io::format_or_empty(d[i]) << ',' << int{e[i]} << ','
          << k;
        put_cells(bc[i], dc[i]);
        o << '\n';
      }
  }
  f.close();
}

// tracks (docs/tracks.md): the summaries, and each point's track
void export_tracks(const Export& ex) {
  auto& [s, dir, written, n, un] = ex;
  for (int dim = 0; dim <= 2; ++dim) {  // tracks (docs/tracks.md): the summaries, and each point's track
    const std::string g = "/tracks/dim" + std::to_string(dim);
    if (!s.exists(g + "/id")) continue;
    {
      CsvFile f(dir, "tracks_dim" + std::to_string(dim) + ".csv", written);
      auto& o = f.out();
      const auto t = s.length(g + "/id");
      auto id = s.read_range<std::int64_t>(g + "/id", 0, t), first = s.read_range<std::int64_t>(g + "/first", 0, t),
           last = s.read_range<std::int64_t>(g + "/last", 0, t), pf = s.read_range<std::int64_t>(g + "/peak_frame", 0, t),
           pbc = s.read_range<std::int64_t>(g + "/peak_birth_cell", 0, t),
           pdc = s.read_range<std::int64_t>(g + "/peak_death_cell", 0, t);
      auto pb = s.read_range<double>(g + "/peak_birth", 0, t), pd = s.read_range<double>(g + "/peak_death", 0, t);
      o << "track,first,last,frames,peak_frame,peak_birth,peak_death,peak_birth_cell,peak_death_cell\n";
      for (std::size_t i = 0; i < t; ++i)
        o << id[i] << ',' << first[i] << ',' << last[i] << ',' << last[i] - first[i] + 1 << ',' << pf[i] << ','
          << io::format_or_empty(pb[i]) << ',' << io::format_or_empty(pd[i]) << ',' << pbc[i] << ',' << pdc[i] << '\n';
      f.close();
    }
    CsvFile f(dir, "track_points_dim" + std::to_string(dim) + ".csv", written);
    auto& o = f.out();
    auto off = s.read_range<std::int64_t>(diagram_group(dim) + "/offsets", 0, un + 1);
    const auto total = static_cast<std::uint64_t>(off.back());
    auto tr = s.read_range<std::int64_t>(g + "/track", 0, total), pv = s.read_range<std::int64_t>(g + "/previous", 0, total);
    o << "frame,point,track,previous\n";  // point: row of the frame's dim-D points in diagrams.csv order
    for (std::int64_t k = 0; k < n; ++k)
      for (auto i = off[static_cast<std::size_t>(k)]; i < off[static_cast<std::size_t>(k) + 1]; ++i)
        o << k << ',' << i - off[static_cast<std::size_t>(k)] << ',' << tr[static_cast<std::size_t>(i)] << ','
          << pv[static_cast<std::size_t>(i)] << '\n';
    f.close();
  }
}

// heat maps
void export_heatmaps(const Export& ex) {
  auto& [s, dir, written, n, un] = ex;
  for (int dim = 0; dim <= 2; ++dim) {  // heat maps
    const std::string ds = "/distances/heatmap_dim" + std::to_string(dim);
    if (!s.exists(ds)) continue;
    CsvFile f(dir, "heatmap_dim" + std::to_string(dim) + ".csv", written);
    auto& o = f.out();
    auto v = s.read<double>(ds);
    const auto m = static_cast<std::int64_t>(s.shape(ds)[0]);
    const auto first = s.attr_int(ds, "first");
    o << "frame";
    for (std::int64_t j = 0; j < m; ++j) o << ',' << first + j;
    o << '\n';
    for (std::int64_t i = 0; i < m; ++i) {
      o << first + i;
      for (std::int64_t j = 0; j < m; ++j) o << ',' << io::format_or_empty(v[static_cast<std::size_t>(i * m + j)]);
      o << '\n';
    }
    f.close();
  }
}

// correlations: correlations.csv, one row per pair (x, y, the summary's fields, error),
// and each pair's r(lag): the tables of correlate/correlation_table.hpp.
void export_correlations(const Export& ex) {
  auto& [s, dir, written, n, un] = ex;
  CsvFile summary(dir, "correlations.csv", written);
  summary.out() << "x,y," << correlate::correlation_summary_header() << ",error\n";
  std::string row;
  for (const auto& name : s.list("/correlation")) {
    const std::string g = "/correlation/" + name;
    summary.out() << s.attr_string(g, "x") << ',' << s.attr_string(g, "y") << ',';
    if (s.has_attr(g, "error")) {  // not computed: the reason, quoted, in the last column
      std::string why = s.attr_string(g, "error");
      for (std::size_t k = 0; (k = why.find('"', k)) != std::string::npos; k += 2) why.insert(k, 1, '"');
      summary.out() << std::string(correlate::correlation_summary_fields().size(), ',') << '"' << why << "\"\n";
      continue;
    }
    row.clear();
    correlate::append_correlation_summary_row(row, read_correlation_summary(s, g));
    summary.out() << row << ",\n";
    auto lag = s.read<std::int64_t>(g + "/" + correlate::kLagColumn);
    auto sec = s.read<double>(g + "/" + correlate::kLagSecondsColumn);
    auto r = s.read<double>(g + "/" + correlate::kRColumn);
    CsvFile f(dir, "correlation_" + safe(name) + ".csv", written);
    row = correlate::lag_table_header() + "\n";
    for (std::size_t i = 0; i < lag.size(); ++i) correlate::append_lag_row(row, lag[i], sec[i], r[i]);
    f.out() << row;
    f.close();
  }
  summary.close();
}

// events.csv and the event-aligned averages.
void export_events(const Export& ex) {
  auto& [s, dir, written, n, un] = ex;
  CsvFile f(dir, "events.csv", written);
  auto& o = f.out();
  auto st = s.read<std::int64_t>("/events/start"), en = s.read<std::int64_t>("/events/end"),
       pk = s.read<std::int64_t>("/events/peak");
  auto t = s.read<double>("/events/start_time"), te = s.read<double>("/events/end_time"),
       du = s.read<double>("/events/duration"), sz = s.read<double>("/events/size"),
       pv = s.read<double>("/events/peak_velocity");
  auto tr = s.read<std::uint8_t>("/events/truncated");
  o << correlate::slip_event_header() << '\n';
  std::string row;
  for (std::size_t i = 0; i < st.size(); ++i) {
    correlate::SlipEvent e;
    e.start = static_cast<std::size_t>(st[i]);
    e.end = static_cast<std::size_t>(en[i]);
    e.peak = static_cast<std::size_t>(pk[i]);
    e.duration = du[i];
    e.size = sz[i];
    e.peak_velocity = pv[i];
    e.truncated = tr[i] != 0;
    row.clear();
    correlate::append_slip_event_row(row, i, e, t[i], te[i]);
    o << row;
  }
  for (const auto& name : s.list("/events/aligned")) {
    const std::string g = "/events/aligned/" + name;
    CsvFile a(dir, "aligned_" + safe(name) + ".csv", written);
    auto off = s.read<std::int64_t>(g + "/offset");
    auto os = s.read<double>(g + "/offset_seconds"), mean = s.read<double>(g + "/mean"),
         sd = s.read<double>(g + "/std"), sem = s.read<double>(g + "/sem");
    a.out() << "offset,offset_seconds,mean,std,sem\n";
    for (std::size_t i = 0; i < off.size(); ++i)
      a.out() << off[i] << ',' << io::format_or_empty(os[i]) << ',' << io::format_or_empty(mean[i]) << ',' << io::format_or_empty(sd[i]) << ','
              << io::format_or_empty(sem[i]) << '\n';
    a.close();
  }
  f.close();
}

// inputs.csv: every input file with its CRC-32 and size.
void export_inputs(const Export& ex) {
  auto& [s, dir, written, n, un] = ex;
  CsvFile f(dir, "inputs.csv", written);
  auto& o = f.out();
  o << "kind,name,file,crc32,bytes\n";
  const bool images = s.exists("/frames/file");
  std::vector<std::string> files;
  std::vector<std::uint32_t> crc;
  std::vector<std::int64_t> bytes;
  if (images) {
    files = s.read_strings("/frames/file");
    crc = s.read_range<std::uint32_t>("/frames/crc32", 0, un);
    bytes = s.read_range<std::int64_t>("/frames/bytes", 0, un);
  }
  char hex[16];
  for (const char* key : {"atoms", "contacts"}) {
    const std::string g = std::string("/inputs/dem/") + key;
    if (!s.exists(g)) continue;
    std::snprintf(hex, sizeof hex, "%08llx", static_cast<unsigned long long>(s.attr_int(g, "crc32")));
    o << "dem," << key << ',' << s.attr_string(g, "file") << ',' << hex << ',' << s.attr_int(g, "bytes") << '\n';
  }
  for (std::int64_t k = 0; images && k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    std::snprintf(hex, sizeof hex, "%08x", crc[i]);
    o << "frame," << k << ',' << files[i] << ',' << hex << ',' << bytes[i] << '\n';
  }
  for (const auto& sig : s.list("/inputs/signals")) {
    const std::string g = "/inputs/signals/" + sig;
    std::snprintf(hex, sizeof hex, "%08llx", static_cast<unsigned long long>(s.attr_int(g, "crc32")));
    o << "signal," << sig << ',' << s.attr_string(g, "file") << ',' << hex << ',' << s.attr_int(g, "bytes") << '\n';
  }
  f.close();
}

// run.toml and plan.txt: the description and the plan as the run stored them.
void export_description(const Export& ex) {
  auto& [s, dir, written, n, un] = ex;
  {
    CsvFile f(dir, "run.toml", written);
    f.out() << s.read_string("/run/description");
    f.close();
  }
  {
    CsvFile f(dir, "plan.txt", written);
    f.out() << s.read_string("/run/plan");
    f.close();
  }
}

}  // namespace

std::vector<std::string> export_store_csv(const std::string& store_path, const std::string& out_dir) {
  Store s(store_path, Store::Mode::read);
  check_store_format(s);
  fs::create_directories(out_dir);
  const fs::path dir(out_dir);
  std::vector<std::string> written;
  const std::int64_t n = frames_done(s);
  const Export ex{s, dir, written, n, static_cast<std::uint64_t>(n)};
  export_series(ex);
  if (!stored_diagram_dims(s).empty()) export_diagrams(ex);
  export_tracks(ex);
  export_heatmaps(ex);
  if (!s.list("/correlation").empty()) export_correlations(ex);
  if (s.exists("/events/start")) export_events(ex);
  export_inputs(ex);
  export_description(ex);
  std::sort(written.begin(), written.end());
  return written;
}

}  // namespace forcescape::pipeline
