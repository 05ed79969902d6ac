// Run description: from the TOML subset to a checked RunDescription. Every key is
// consumed exactly once; whatever is left over is an unknown key and an error, so a typo
// never silently falls back to a default in a long run.
#include "forcescape/topology/measures.hpp"
#include "forcescape/pipeline/run_description.hpp"

#include "dem_source.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>

#include "forcescape/dem/column_map.hpp"
#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/imaging/preprocess.hpp"
#include "forcescape/io/csv.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/pipeline/toml_subset.hpp"

namespace forcescape::pipeline {

namespace fs = std::filesystem;

int RunDescription::line_of(const std::string& key) const {
  auto it = lines.find(key);
  return it == lines.end() ? 0 : it->second;
}

namespace {

class Reader {
 public:
  Reader(TomlDocument& doc, RunDescription& d) : doc_(doc), d_(d) {}

  [[noreturn]] void fail(int line, const std::string& what) const {
    if (line > 0) throw io::InputError::at(doc_.file, line, what);
    throw io::InputError::at(doc_.file, what);
  }

  bool has_table(const std::string& t) const { return doc_.tables.count(t) > 0; }
  // Whether the key is given (records its line; does not mark it read).
  bool has_key(const std::string& t, const std::string& k) {
    auto it = doc_.tables.find(t);
    if (it == doc_.tables.end()) return false;
    auto e = it->second.entries.find(k);
    if (e == it->second.entries.end()) return false;
    d_.lines[t + "." + k] = e->second.line;
    return true;
  }
  int table_line(const std::string& t) const {
    auto it = doc_.tables.find(t);
    return it == doc_.tables.end() ? 0 : it->second.line;
  }
  const TomlValue* take(const std::string& table, const std::string& key) {
    auto t = doc_.tables.find(table);
    if (t == doc_.tables.end()) return nullptr;
    auto e = t->second.entries.find(key);
    if (e == t->second.entries.end()) return nullptr;
    used_.insert(table + "." + key);
    d_.lines[table + "." + key] = e->second.line;
    return &e->second;
  }
  std::string where(const std::string& table, const std::string& key) const {
    return table.empty() ? key : table + "." + key;
  }

  bool str(const std::string& t, const std::string& k, std::string& out) {
    const TomlValue* v = take(t, k);
    if (!v) return false;
    if (!v->is_string())
      fail(v->line, where(t, k) + " must be a string, not a " + v->type_name());
    out = std::get<std::string>(v->v);
    return true;
  }
  bool num(const std::string& t, const std::string& k, double& out) {
    const TomlValue* v = take(t, k);
    if (!v) return false;
    out = as_number(*v, where(t, k));
    return true;
  }
  bool integer(const std::string& t, const std::string& k, std::int64_t& out) {
    const TomlValue* v = take(t, k);
    if (!v) return false;
    out = as_int(*v, where(t, k));
    return true;
  }
  bool small_int(const std::string& t, const std::string& k, int& out, int lo, int hi) {
    std::int64_t x = 0;
    if (!integer(t, k, x)) return false;
    if (x < lo || x > hi)
      fail(d_.line_of(t + "." + k), where(t, k) + " must be in " + std::to_string(lo) + ".." +
                                       std::to_string(hi) + ", got " + std::to_string(x));
    out = static_cast<int>(x);
    return true;
  }
  bool boolean(const std::string& t, const std::string& k, bool& out) {
    const TomlValue* v = take(t, k);
    if (!v) return false;
    if (!v->is_bool()) fail(v->line, where(t, k) + " must be true or false");
    out = std::get<bool>(v->v);
    return true;
  }
  const TomlValue::Array* array(const std::string& t, const std::string& k, int& line) {
    const TomlValue* v = take(t, k);
    if (!v) return nullptr;
    if (!v->is_array()) fail(v->line, where(t, k) + " must be an array [..], not a " + v->type_name());
    line = v->line;
    return &std::get<TomlValue::Array>(v->v);
  }
  bool int_list(const std::string& t, const std::string& k, std::vector<std::int64_t>& out) {
    int line = 0;
    const auto* a = array(t, k, line);
    if (!a) return false;
    out.clear();
    for (const auto& e : *a) out.push_back(as_int(e, where(t, k)));
    return true;
  }
  bool num_list(const std::string& t, const std::string& k, std::vector<double>& out) {
    int line = 0;
    const auto* a = array(t, k, line);
    if (!a) return false;
    out.clear();
    for (const auto& e : *a) out.push_back(as_number(e, where(t, k)));
    return true;
  }
  bool str_list(const std::string& t, const std::string& k, std::vector<std::string>& out) {
    int line = 0;
    const auto* a = array(t, k, line);
    if (!a) return false;
    out.clear();
    for (const auto& e : *a) {
      if (!e.is_string()) fail(e.line, where(t, k) + " must hold strings");
      out.push_back(std::get<std::string>(e.v));
    }
    return true;
  }
  bool dims(const std::string& t, const std::string& k, std::vector<int>& out) {
    std::vector<std::int64_t> v;
    if (!int_list(t, k, v)) return false;
    out.clear();
    for (auto x : v) {
      if (x < 0 || x > 2)
        fail(d_.line_of(t + "." + k), where(t, k) + ": dimensions are 0, 1 or 2, got " +
                                          std::to_string(x));
      if (std::find(out.begin(), out.end(), static_cast<int>(x)) != out.end())
        fail(d_.line_of(t + "." + k), where(t, k) + ": dimension " + std::to_string(x) +
                                          " listed twice");
      out.push_back(static_cast<int>(x));
    }
    std::sort(out.begin(), out.end());
    return true;
  }

  // Every table and key must have been consumed.
  void reject_leftovers(const std::set<std::string>& known_tables) const {
    for (const auto& [name, table] : doc_.tables) {
      bool known = known_tables.count(name) > 0 || name.rfind("signals.", 0) == 0;
      if (!known) {
        fail(table.line, "unknown table [" + name +
                             "] (tables: run, frames, dem, preprocess, signals.NAME, select, "
                             "compute, correlate, events, report)");
      }
      for (const auto& [key, v] : table.entries) {
        if (!used_.count(name + "." + key))
          fail(v.line, "unknown key '" + key + "' in " +
                           (name.empty() ? std::string("the top level") : "[" + name + "]"));
      }
    }
  }

 private:
  double as_number(const TomlValue& v, const std::string& what) const {
    if (v.is_int()) return static_cast<double>(std::get<std::int64_t>(v.v));
    if (std::holds_alternative<double>(v.v)) return std::get<double>(v.v);
    fail(v.line, what + " must be a number, not a " + v.type_name());
  }
  std::int64_t as_int(const TomlValue& v, const std::string& what) const {
    if (!v.is_int()) fail(v.line, what + " must be an integer, not a " + v.type_name());
    return std::get<std::int64_t>(v.v);
  }

  TomlDocument& doc_;
  RunDescription& d_;
  std::set<std::string> used_;
};

std::string resolve(const std::string& base, const std::string& p) {
  if (p.empty()) return p;
  fs::path path(p);
  if (path.is_absolute() || base.empty()) return path.lexically_normal().string();
  return (fs::path(base) / path).lexically_normal().string();
}

bool valid_name(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

// What the parser of every table shares: the reader (each key consumed once), the
// description it fills and the folder relative paths are resolved against.
struct Context {
  Reader& r;
  RunDescription& d;
  const std::string& base_dir;
};

// [run]
void parse_run(const Context& c) {
  auto& [r, d, base_dir] = c;
  r.str("run", "name", d.name);
  std::string store, report;
  if (!r.str("run", "store", store))
    r.fail(r.table_line("run"), "[run] needs store = \"path/to/run.h5\"");
  d.store = resolve(base_dir, store);
  if (r.str("run", "report", report)) d.report = resolve(base_dir, report);
  r.small_int("run", "chunk", d.chunk, 1, 1 << 20);
}

// [preprocess]'s threshold: a grey level, "none" or a percentile "pNN".
void parse_threshold(const Context& c, FramesInput& f) {
  auto& r = c.r;
  if (const TomlValue* th = r.take("preprocess", "threshold")) {
    if (th->is_string()) {
      const auto& s = std::get<std::string>(th->v);
      if (s == "none") {
        f.threshold = -1;
      } else if (s.size() > 1 && s[0] == 'p') {
        auto pv = io::parse_double(std::string_view(s).substr(1));
        if (!pv || *pv < 0 || *pv > 100)
          r.fail(th->line, "preprocess.threshold: a percentile is p0..p100, got '" + s + "'");
        f.threshold = *pv;
        f.threshold_mode = "percentile";
      } else {
        r.fail(th->line, "preprocess.threshold must be a grey level, \"none\" or \"pNN\"");
      }
    } else if (th->is_number()) {
      f.threshold = th->is_int() ? static_cast<double>(std::get<std::int64_t>(th->v))
                                 : std::get<double>(th->v);
      if (f.threshold < 0 || f.threshold > 65535)
        r.fail(th->line, "preprocess.threshold must be 0..65535");
    } else {
      r.fail(th->line, "preprocess.threshold must be a grey level, \"none\" or \"pNN\"");
    }
  }
}

// [preprocess]: after the threshold, the rescale, the closing and the apparatus options.
void parse_preprocess(const Context& c, FramesInput& f) {
  auto& [r, d, base_dir] = c;
  r.str("preprocess", "rescale", f.rescale);
  if (f.rescale != "frame" && f.rescale != "global" && f.rescale != "none")
    r.fail(d.line_of("preprocess.rescale"), "preprocess.rescale must be frame, global or none");
  std::vector<std::int64_t> range;
  if (r.int_list("preprocess", "rescale_range", range)) {  // --rescale-range LO,HI
    if (range.size() != 2 || range[0] < 0 || range[1] <= range[0] || range[1] > 65535)
      r.fail(d.line_of("preprocess.rescale_range"), "preprocess.rescale_range: expected [lo, hi] with 0 <= lo < hi <= 65535");
    if (f.rescale != "global")
      r.fail(d.line_of("preprocess.rescale_range"),
             "preprocess.rescale_range needs rescale = \"global\" (frame and none ignore it)");
    f.rescale_range = std::make_pair(range[0], range[1]);
  }
  r.boolean("preprocess", "gradient", f.gradient);  // series images --gradient
  r.small_int("preprocess", "close_radius", f.close_radius, 0, 100);
  r.small_int("preprocess", "connectivity", f.connectivity, 4, 8);
  if (f.connectivity != 4 && f.connectivity != 8)
    r.fail(d.line_of("preprocess.connectivity"), "preprocess.connectivity must be 4 or 8");
  // The apparatus options of `series images`: the region, the mask, the downscale.
  if (r.str("preprocess", "roi", f.roi)) {
    try {
      (void)imaging::Roi::parse(f.roi);
    } catch (const std::exception& e) {
      r.fail(d.line_of("preprocess.roi"), std::string("preprocess.roi: ") + e.what());
    }
  }
  std::string mask;
  if (r.str("preprocess", "mask", mask)) f.mask = resolve(base_dir, mask);
  if (r.str("preprocess", "mask_circle", f.mask_circle)) {
    try {
      (void)imaging::MaskCircle::parse(f.mask_circle);
    } catch (const std::exception& e) {
      r.fail(d.line_of("preprocess.mask_circle"), std::string("preprocess.mask_circle: ") + e.what());
    }
  }
  if (r.str("preprocess", "mask_polygon", f.mask_polygon)) {
    try {
      (void)imaging::MaskPolygon::parse(f.mask_polygon);
    } catch (const std::exception& e) {
      r.fail(d.line_of("preprocess.mask_polygon"), std::string("preprocess.mask_polygon: ") + e.what());
    }
  }
  r.boolean("preprocess", "common_crop", f.common_crop);
  r.small_int("preprocess", "downscale", f.downscale, 1, 64);
}

// [frames] and its [preprocess].
void parse_frames(const Context& c) {
  auto& [r, d, base_dir] = c;
  FramesInput f;
  std::string src;
  if (!r.str("frames", "source", src))
    r.fail(r.table_line("frames"), "[frames] needs source = \"folder/\" or a glob");
  f.source = resolve(base_dir, src);
  r.str("frames", "channel", f.channel);
  try {
    imaging::ChannelMix::parse(f.channel);
  } catch (const std::invalid_argument& e) {
    r.fail(d.line_of("frames.channel"), "frames.channel: " + std::string(e.what()) +
                                            " (luminance, red, green, blue or a mix like \"green-red/2\")");
  }
  r.num("frames", "rate", f.rate);
  r.num("frames", "t0", f.t0);
  r.boolean("frames", "skip_bad", f.skip_bad);  // series images --skip-bad
  if (!(f.rate > 0) || !std::isfinite(f.rate))
    r.fail(d.line_of("frames.rate"), "frames.rate must be a positive number of frames/s");
  std::string ts;
  if (r.str("frames", "timestamps", ts)) {  // series images --timestamps
    for (const char* k : {"frames.rate", "frames.t0"})
      if (d.line_of(k) > 0)
        r.fail(d.line_of("frames.timestamps"), std::string("give frames.timestamps or ") + k + ", not both");
    f.timestamps = resolve(base_dir, ts);
  }
  parse_threshold(c, f);
  parse_preprocess(c, f);
  d.frames = f;
}

// [dem]'s source: the format, its files and where the contacts come from.
void parse_dem_source(const Context& ctx, DemInput& m) {
  auto& [r, d, base_dir] = ctx;
  std::string a, c;
  // The source (dem::FrameSource): a dump pair, a CSV pair, PeGS2 solutions or an H5MD
  // file, with the contacts detected from geometry when a dump or an H5MD file has none.
  r.str("dem", "format", m.format);
  if (m.format != "dump" && m.format != "csv" && m.format != "pegs2" && m.format != "h5md")
    r.fail(d.line_of("dem.format"), "dem.format must be dump, csv, pegs2 or h5md");
  const bool dump = m.format == "dump", pegs2 = m.format == "pegs2", h5md = m.format == "h5md";
  const char* particles_key = dump ? "atoms" : h5md ? "file" : "particles";
  if (!r.str("dem", particles_key, a))
    r.fail(r.table_line("dem"), std::string("[dem] needs ") + particles_key + " = \"...\"" +
                                    (dump ? "" : h5md ? " (the H5MD file)" : " (the " + m.format + " source's particle file)"));
  if (!dump && r.str("dem", "atoms", c))
    r.fail(d.line_of("dem.atoms"), "dem.atoms names a dump's atom file; a " + m.format + " source has " +
                                       particles_key + " = \"...\"");
  if (h5md && r.str("dem", "particles", c))
    r.fail(d.line_of("dem.particles"), "dem.particles names a CSV or PeGS2 particle file; an H5MD source has file = \"...\"");
  r.boolean("dem", "detect_contacts", m.detect_contacts);
  if (m.detect_contacts && !dump && !h5md)
    r.fail(d.line_of("dem.detect_contacts"),
           "dem.detect_contacts: only a dump's or an H5MD file's contacts are detected (format = \"dump\" or \"h5md\")");
  const bool has_contacts = r.str("dem", "contacts", c);
  if (h5md && has_contacts)
    r.fail(d.line_of("dem.contacts"), "dem.contacts: an H5MD file holds its contacts (/connectivity/NAME: "
                                      "dem.h5md_contacts names them)");
  if (!has_contacts && !m.detect_contacts && !h5md)
    r.fail(r.table_line("dem"), dump ? "[dem] needs contacts = \"...\" (or detect_contacts = true)"
                                     : "[dem] needs contacts = \"...\"");
  if (has_contacts && m.detect_contacts)
    r.fail(d.line_of("dem.contacts"), "dem.detect_contacts replaces dem.contacts; give one");
  for (const char* k : {"h5md_group", "h5md_contacts"})
    if (!h5md && r.has_key("dem", k))
      r.fail(d.line_of(std::string("dem.") + k), std::string("dem.") + k + " applies to format = \"h5md\"");
  r.str("dem", "h5md_group", m.h5md_group);
  r.str("dem", "h5md_contacts", m.h5md_contacts);
  if (h5md && m.detect_contacts && r.has_key("dem", "h5md_contacts"))
    r.fail(d.line_of("dem.h5md_contacts"), "dem.detect_contacts replaces the file's contacts; drop dem.h5md_contacts");
  if (!r.str("dem", "columns", m.columns) && !pegs2 && !h5md && !m.detect_contacts)
    r.fail(r.table_line("dem"), "[dem] needs columns = \"id1=...,id2=...,fn=...\"");
  if (pegs2 && !m.columns.empty())
    r.fail(d.line_of("dem.columns"), "dem.columns: PeGS2 files have fixed columns");
  if (h5md && m.detect_contacts && !m.columns.empty())
    r.fail(d.line_of("dem.columns"), "dem.detect_contacts replaces the file's contacts; drop dem.columns");
  // detected: not read; h5md without columns: the file's quantities by their names
  if (m.columns.empty() && !pegs2 && !h5md) m.columns = "id1=1,id2=2,fn=3";
  try {
    if (!pegs2 && !m.columns.empty()) dem::ColumnMap::parse(m.columns);
  } catch (const std::invalid_argument& e) {
    r.fail(d.line_of("dem.columns"), "dem.columns: " + std::string(e.what()));
  }
  m.atoms = resolve(base_dir, a);
  if (has_contacts) m.contacts = resolve(base_dir, c);
}

// [dem]'s force model of detect_contacts, and a CSV source's column options.
void parse_dem_force_model(const Context& c, DemInput& m) {
  auto& r = c.r;
  auto& d = c.d;
  // Only these two belong to detection alone: without it kn and density are the classical
  // measures' (measures --kn, --density: elastic energy, mass), checked with [compute] below.
  for (const char* k : {"force_model", "gamma_n"})
    if (!m.detect_contacts && r.has_key("dem", k))
      r.fail(d.line_of(std::string("dem.") + k), std::string("dem.") + k +
                                                  " sets the force model of detect_contacts = true, which is not given");
  r.str("dem", "force_model", m.force_model);
  if (m.force_model != "linear" && m.force_model != "hertz")
    r.fail(d.line_of("dem.force_model"), "dem.force_model must be linear or hertz");
  m.kn_given = r.num("dem", "kn", m.kn);
  r.num("dem", "gamma_n", m.gamma_n);
  r.num("dem", "density", m.density);
  if (!(m.kn > 0)) r.fail(d.line_of("dem.kn"), "dem.kn must be > 0");
  if (!(m.gamma_n >= 0)) r.fail(d.line_of("dem.gamma_n"), "dem.gamma_n must be >= 0");
  if (!(m.density > 0)) r.fail(d.line_of("dem.density"), "dem.density must be > 0");
  for (const char* k : {"frame_column", "particle_columns"})
    if (m.format != "csv" && r.has_key("dem", k))
      r.fail(d.line_of(std::string("dem.") + k), std::string("dem.") + k + " applies to format = \"csv\"");
  r.str("dem", "frame_column", m.frame_column);
  r.str("dem", "particle_columns", m.particle_columns);
  try {
    (void)dem_source_spec(m);
  } catch (const std::invalid_argument& e) {
    r.fail(d.line_of("dem.particle_columns"), e.what());
  }
}

// [dem]'s weights, times, friction, walls and the classical measures' options.
void parse_dem_frames(const Context& c, DemInput& m) {
  auto& r = c.r;
  auto& d = c.d;
  const bool dump = m.format == "dump", pegs2 = m.format == "pegs2";
  r.str("dem", "weight", m.weight);
  if (m.weight != "normal" && m.weight != "tangential" && m.weight != "total")
    r.fail(d.line_of("dem.weight"), "dem.weight must be normal, tangential or total");
  r.num("dem", "rate", m.rate);
  r.num("dem", "t0", m.t0);
  if (!(m.rate > 0)) r.fail(d.line_of("dem.rate"), "dem.rate must be positive");
  r.num("dem", "dt", m.dt);
  if (!(m.dt >= 0)) r.fail(d.line_of("dem.dt"), "dem.dt must be >= 0 (0: times from rate)");
  r.num("dem", "mu", m.mu);
  if (!(m.mu >= 0)) r.fail(d.line_of("dem.mu"), "dem.mu must be >= 0");
  std::vector<std::int64_t> wt;
  if (r.int_list("dem", "wall_types", wt))
    for (auto t : wt) m.wall_types.push_back(static_cast<int>(t));
  if (r.int_list("dem", "wall_ids", m.wall_ids) && pegs2)
    r.fail(d.line_of("dem.wall_ids"), "dem.wall_ids: PeGS2 solutions mark wall contacts themselves (id2 = -1)");
  if (r.small_int("dem", "dimension", m.dimension, 2, 3) && pegs2)
    r.fail(d.line_of("dem.dimension"), "dem.dimension: PeGS2 solutions are 2D disks");
  r.boolean("dem", "skip_unmatched", m.skip_unmatched);
  if (m.skip_unmatched && (!dump || m.detect_contacts))
    r.fail(d.line_of("dem.skip_unmatched"),
           "dem.skip_unmatched: only a dump pair (atoms and contacts files) can have unmatched timesteps");
  {  // measures --gravity, --hertz, --rattler-contacts
    std::vector<double> g;
    if (r.num_list("dem", "gravity", g)) {
      if (g.size() < 2 || g.size() > 3)
        r.fail(d.line_of("dem.gravity"), "dem.gravity is [gx, gy] or [gx, gy, gz]");
      for (double x : g)
        if (!std::isfinite(x)) r.fail(d.line_of("dem.gravity"), "dem.gravity: components must be finite");
      m.gravity = g;
    }
    if (r.str("dem", "elastic_model", m.elastic_model) && m.elastic_model != "linear" && m.elastic_model != "hertz")
      r.fail(d.line_of("dem.elastic_model"), "dem.elastic_model must be linear or hertz");
    if (m.elastic_model == "hertz" && !m.kn_given)
      r.fail(d.line_of("dem.elastic_model"), "dem.elastic_model = \"hertz\" needs dem.kn = K (the elastic energy's stiffness)");
    r.small_int("dem", "rattler_contacts", m.rattler_contacts, 1, 1 << 20);
  }
  r.boolean("dem", "exclude_walls", m.exclude_walls);
  r.num("dem", "cutoff", m.cutoff);
  if (!(m.cutoff >= 0)) r.fail(d.line_of("dem.cutoff"), "dem.cutoff must be >= 0");
}

// [dem] (one of the two inputs).
void parse_dem(const Context& c) {
  auto& r = c.r;
  if (r.has_table("preprocess"))
    r.fail(r.table_line("preprocess"), "[preprocess] applies to [frames], not to [dem]");
  DemInput m;
  parse_dem_source(c, m);
  parse_dem_force_model(c, m);
  parse_dem_frames(c, m);
  c.d.dem = m;
}

// The input: [frames] or [dem], exactly one.
void parse_input(const Context& c) {
  auto& r = c.r;
  if (r.has_table("frames") && r.has_table("dem"))
    r.fail(r.table_line("dem"), "a run reads either [frames] or [dem], not both");
  if (!r.has_table("frames") && !r.has_table("dem"))
    r.fail(0, "no input: add a [frames] (image sequence) or [dem] (dump pair) table");
  std::string sel = r.has_table("frames") ? "frames" : "dem";
  if (sel == "frames")
    parse_frames(c);
  else
    parse_dem(c);
}

// [select]
void parse_select(const Context& c) {
  auto& [r, d, base_dir] = c;
  r.integer("select", "first", d.first);
  r.integer("select", "last", d.last);
  r.integer("select", "stride", d.stride);
  if (d.first < 0) r.fail(d.line_of("select.first"), "select.first must be >= 0");
  if (d.last < -1) r.fail(d.line_of("select.last"), "select.last must be >= 0, or -1 for the end");
  if (d.last >= 0 && d.last < d.first)
    r.fail(d.line_of("select.last"), "select.last is before select.first");
  if (d.stride < 1) r.fail(d.line_of("select.stride"), "select.stride must be >= 1");
}

// [signals.NAME]
void parse_signals(const Context& c, const TomlDocument& doc) {
  auto& [r, d, base_dir] = c;
  for (const auto& [tname, table] : doc.tables) {
    if (tname.rfind("signals.", 0) != 0) continue;
    SignalInput s;
    s.name = tname.substr(8);
    s.line = table.line;
    if (!valid_name(s.name))
      r.fail(table.line, "signal name '" + s.name + "' must be letters, digits and _");
    std::string f;
    if (!r.str(tname, "file", f)) r.fail(table.line, "[" + tname + "] needs file = \"...\"");
    s.file = resolve(base_dir, f);
    r.str(tname, "time", s.time_column);
    if (!r.str(tname, "column", s.value_column))
      r.fail(table.line, "[" + tname + "] needs column = \"<name of the value column>\"");
    d.signals.push_back(s);
  }
  if (r.has_table("signals") )
    r.fail(r.table_line("signals"), "signals are tables [signals.NAME] (e.g. [signals.force])");
}

// [compute]'s diagrams and their measures, and the classical DEM measures.
void parse_compute_measures(const Context& c) {
  auto& [r, d, base_dir] = c;
  r.dims("compute", "dims", d.dims);
  std::vector<std::string> measures;
  if (r.str_list("compute", "measures", measures)) {
    d.tp = d.counts = d.mean_lifespan = false;
    for (const auto& m : measures) {
      if (m == "tp") d.tp = true;
      else if (m == "count") d.counts = true;
      else if (m == "mean_lifespan") d.mean_lifespan = true;
      else
        r.fail(d.line_of("compute.measures"),
               "compute.measures: unknown measure '" + m + "' (tp, count, mean_lifespan)");
    }
  }
  r.num_list("compute", "bands", d.bands);
  for (std::size_t i = 1; i < d.bands.size(); ++i)
    if (!(d.bands[i] > d.bands[i - 1]))
      r.fail(d.line_of("compute.bands"), "compute.bands must be increasing");
  r.num("compute", "band_ref", d.band_ref);
  if (!(d.band_ref > 0)) r.fail(d.line_of("compute.band_ref"), "compute.band_ref must be > 0");
  r.num("compute", "min_lifespan", d.min_lifespan);
  if (!(d.min_lifespan >= 0) || !std::isfinite(d.min_lifespan))
    r.fail(d.line_of("compute.min_lifespan"), "compute.min_lifespan must be a finite number >= 0");
  r.boolean("compute", "essentials", d.measure_essentials);
  r.boolean("compute", "classical", d.classical);
  if (d.classical && !d.dem)
    r.fail(d.line_of("compute.classical"), "compute.classical needs a [dem] input");
  r.boolean("compute", "dynamic", d.dynamic);
  if (d.dynamic && !d.dem)
    r.fail(d.line_of("compute.dynamic"), "compute.dynamic needs a [dem] input");
}

// [compute]'s slabs and image measures:
// measures --slabs N --slab-axis x|y|z --slab-tp
// and, for frames, series images --image-measures --slabs N --slab-axis x|y
void parse_compute_slabs(const Context& c) {
  auto& [r, d, base_dir] = c;
  r.small_int("compute", "slabs", d.slabs, 1, 10000);
  r.boolean("compute", "image_measures", d.image_measures);
  if (d.slabs > 0 && !d.dem && !d.image_measures)
    r.fail(d.line_of("compute.slabs"), "compute.slabs needs a [dem] input, or compute.image_measures = true for frames");
  std::string axis;
  if (r.str("compute", "slab_axis", axis)) {
    if (axis != "x" && axis != "y" && axis != "z") r.fail(d.line_of("compute.slab_axis"), "compute.slab_axis must be x, y or z");
    if (axis == "z" && !d.dem) r.fail(d.line_of("compute.slab_axis"), "compute.slab_axis of frames must be x or y");
    if (d.slabs == 0) r.fail(d.line_of("compute.slab_axis"), "compute.slab_axis needs compute.slabs = N");
    d.slab_axis = axis == "x" ? 0 : axis == "y" ? 1 : 2;
  }
  r.boolean("compute", "slab_tp", d.slab_tp);
  if (d.slab_tp && d.slabs == 0) r.fail(d.line_of("compute.slab_tp"), "compute.slab_tp needs compute.slabs = N");
  if (d.slab_tp && !d.dem) r.fail(d.line_of("compute.slab_tp"), "compute.slab_tp needs a [dem] input");
}

// The [dem] keys that only the classical measures use need compute.classical.
void check_classical_keys(const Context& c) {
  auto& [r, d, base_dir] = c;
  // Without detection, dem.kn and dem.density are for the classical measures only.
  if (d.dem && !d.dem->detect_contacts && !d.classical)
    for (const char* k : {"dem.kn", "dem.density"})
      if (d.line_of(k) > 0)
        r.fail(d.line_of(k), std::string(k) + " without detect_contacts is for the classical measures (" +
                                 (std::string(k) == "dem.kn" ? "the elastic energy pe_elastic" : "the mass of each particle") +
                                 "): needs compute.classical = true");
  if (d.dem && !d.classical)
    for (const char* k : {"dem.gravity", "dem.elastic_model", "dem.rattler_contacts"})
      if (d.line_of(k) > 0) r.fail(d.line_of(k), std::string(k) + " is an option of the classical measures: needs compute.classical = true");
}

// [compute]'s distances between frames and what their matchings give (change maps, tracks).
void parse_compute_distances(const Context& c) {
  auto& [r, d, base_dir] = c;
  r.dims("compute", "w2", d.w2_dims);
  r.small_int("compute", "w2_stride", d.w2_stride, 1, 1 << 20);
  if (const TomlValue* qv = r.take("compute", "q")) {
    if (qv->is_string() && std::get<std::string>(qv->v) == "inf") {
      d.q = std::numeric_limits<double>::infinity();
    } else if (qv->is_number()) {
      d.q = qv->is_int() ? static_cast<double>(std::get<std::int64_t>(qv->v))
                         : std::get<double>(qv->v);
    } else {
      r.fail(qv->line, "compute.q must be a number >= 1 or \"inf\"");
    }
    if (!(d.q >= 1)) r.fail(qv->line, "compute.q must be >= 1 (or \"inf\")");
  }
  r.num("compute", "rel_error", d.rel_error);
  if (r.boolean("compute", "essentials_separately", d.essentials_separately) &&
      d.w2_dims.empty() && !d.heatmap)
    r.fail(d.line_of("compute.essentials_separately"),
           "compute.essentials_separately is an option of the distances: needs compute.w2 or compute.heatmap");
  if (!(d.rel_error >= 0)) r.fail(d.line_of("compute.rel_error"), "compute.rel_error must be >= 0");
  r.boolean("compute", "change_maps", d.change_maps);
  r.small_int("compute", "change_block", d.change_block, 1, 1 << 16);
  if (d.change_maps) {
    const int line = d.line_of("compute.change_maps");
    if (d.w2_dims.empty()) r.fail(line, "compute.change_maps needs the distances they come from: w2 = [dims]");
    if (d.rel_error > 0) r.fail(line, "compute.change_maps needs exact distances (rel_error = 0): the map is the optimal matching's");
    if (!std::isfinite(d.q)) r.fail(line, "compute.change_maps needs a finite q (the bottleneck has no transport plan)");
    if (d.dem && d.w2_stride != 1)
      r.fail(line, "compute.change_maps on DEM input compares consecutive frames' contacts: w2_stride must be 1");
  }
  r.boolean("compute", "tracks", d.tracks);
  if (d.tracks) {
    const int line = d.line_of("compute.tracks");
    if (d.w2_dims.empty()) r.fail(line, "compute.tracks needs the matchings they chain: w2 = [dims]");
    if (d.rel_error > 0) r.fail(line, "compute.tracks needs exact distances (rel_error = 0): tracks chain the optimal matchings");
    if (!std::isfinite(d.q)) r.fail(line, "compute.tracks needs a finite q (the bottleneck has no transport plan)");
    if (d.w2_stride != 1) r.fail(line, "compute.tracks chains consecutive frames: w2_stride must be 1");
  }
}

// [compute]'s representative cycles, and the heat map of pairwise distances.
void parse_compute_cycles_and_heatmap(const Context& c) {
  auto& [r, d, base_dir] = c;
  r.small_int("compute", "cycles", d.cycles, 0, 1 << 20);
  if (r.dims("compute", "cycles_dims", d.cycles_dims)) {
    const int line = d.line_of("compute.cycles_dims");
    if (d.cycles == 0) r.fail(line, "compute.cycles_dims needs compute.cycles = K (how many classes)");
    for (int k : d.cycles_dims) {
      if (k > 1) r.fail(line, "compute.cycles_dims: no representative cycles for dimension " + std::to_string(k) + " (0 and 1 only)");
      if (std::find(d.dims.begin(), d.dims.end(), k) == d.dims.end())
        r.fail(line, "compute.cycles_dims: dimension " + std::to_string(k) + " is not stored (add it to compute.dims)");
    }
  }
  if (d.cycles > 0 && std::none_of(d.dims.begin(), d.dims.end(), [](int k) { return k == 0 || k == 1; }))
    r.fail(d.line_of("compute.cycles"), "compute.cycles: none of the stored dims (compute.dims) has representative cycles (dims 0 and 1)");
  std::vector<std::int64_t> hm;
  if (r.int_list("compute", "heatmap", hm)) {
    if (hm.size() != 2 || hm[0] < 0 || hm[1] < 2)
      r.fail(d.line_of("compute.heatmap"),
             "compute.heatmap is [first, count]: selected-frame index >= 0 and count >= 2");
    d.heatmap = std::make_pair(hm[0], hm[1]);
  }
  r.small_int("compute", "heatmap_dim", d.heatmap_dim, 0, 2);
  if (d.dims.empty() && d.w2_dims.empty() && !d.heatmap)
    r.fail(d.line_of("compute.dims"), "nothing to compute: compute.dims, w2 and heatmap are all empty");
}

// [compute]
void parse_compute(const Context& c) {
  auto& [r, d, base_dir] = c;
  parse_compute_measures(c);
  parse_compute_slabs(c);
  check_classical_keys(c);
  // diagram --floor, --cycles-dims; distance --essentials-separately
  r.num("compute", "floor", d.floor);
  if (!std::isfinite(d.floor)) r.fail(d.line_of("compute.floor"), "compute.floor must be a finite number");
  if (d.image_measures && !d.frames)  // read with compute.slabs above
    r.fail(d.line_of("compute.image_measures"), "compute.image_measures needs a [frames] input");
  parse_compute_distances(c);
  parse_compute_cycles_and_heatmap(c);
}

// A signal may not take the name of a per-frame series (a classical measure such as
// `pressure`, tp0, w2_1, ...): the two would be one name in the store and in every
// reference to it (the run stored the measures after such a name shifted by one).
void check_signal_names(const Context& c) {
  auto& [r, d, base_dir] = c;
  RunDescription frame_only = d;
  frame_only.signals.clear();
  for (const auto& sig : d.signals)
    for (const auto& m : produced_series(frame_only))
      if (m == sig.name)
        r.fail(sig.line, "signal '" + sig.name + "' has the name of a per-frame series this run computes ('" + m +
                             "'); give the signal another name, e.g. [signals." + sig.name + "_signal]");
}

// Series references must name something this run produces (series: produced_series()).
void check_series(const Context& c, const std::vector<std::string>& series, const std::string& name, int line,
                  const std::string& what) {
  auto& r = c.r;
  if (std::find(series.begin(), series.end(), name) != series.end()) return;
  std::string known;
  for (const auto& s : series) known += (known.empty() ? "" : ", ") + s;
  std::string hint;
  if (name.size() >= 3 && (name.rfind("tp", 0) == 0 || name.rfind("n", 0) == 0 ||
                           name.rfind("w2_", 0) == 0))
    hint = " (add its dimension to compute.dims or compute.w2)";
  r.fail(line, what + " '" + name + "' is not produced by this run" + hint +
                   "; available: " + known);
}

// [correlate]
void parse_correlate(const Context& c, const std::vector<std::string>& series) {
  auto& [r, d, base_dir] = c;
  std::vector<std::string> pairs;
  if (r.str_list("correlate", "pairs", pairs)) {
    int line = d.line_of("correlate.pairs");
    for (const auto& p : pairs) {
      auto k = p.find(':');
      if (k == std::string::npos || k == 0 || k + 1 == p.size())
        r.fail(line, "correlate.pairs entries are \"x:y\" (e.g. \"force:tp0\"), got '" + p + "'");
      CorrelationRequest cr{p.substr(0, k), p.substr(k + 1), line};
      check_series(c, series, cr.x, line, "correlate.pairs: series");
      check_series(c, series, cr.y, line, "correlate.pairs: series");
      d.correlations.push_back(cr);
    }
  }
  r.small_int("correlate", "max_lag", d.max_lag, 0, 1 << 24);
  r.small_int("correlate", "surrogates", d.surrogates, 0, 100000);
  r.small_int("correlate", "difference", d.difference, 0, 2);
  std::int64_t seed = 1;
  if (r.integer("correlate", "seed", seed)) {
    if (seed < 0) r.fail(d.line_of("correlate.seed"), "correlate.seed must be >= 0");
    d.seed = static_cast<std::uint64_t>(seed);
  }
  r.small_int("correlate", "window", d.window, 2, 1 << 24);
  r.small_int("correlate", "window_step", d.window_step, 1, 1 << 24);
  r.small_int("correlate", "window_lag", d.window_lag, -(1 << 24), 1 << 24);
  r.small_int("correlate", "window_first", d.window_first, 0, 1 << 30);
  for (const char* k : {"correlate.window_step", "correlate.window_lag", "correlate.window_first"})
    if (d.window == 0 && d.line_of(k) > 0)
      r.fail(d.line_of(k), std::string(k) + " needs correlate.window = <frames> (the moving window)");
  // As xcorr's --nan, --level, --surrogate, --block.
  if (r.str("correlate", "nan", d.nan) && d.nan != "refuse" && d.nan != "skip")
    r.fail(d.line_of("correlate.nan"), "correlate.nan: expected \"refuse\" or \"skip\", got '" + d.nan + "'");
  r.num("correlate", "level", d.level);
  if (!(d.level > 0 && d.level < 1)) r.fail(d.line_of("correlate.level"), "correlate.level must be in (0, 1)");
  if (r.str("correlate", "surrogate", d.surrogate) && d.surrogate != "phase" && d.surrogate != "block")
    r.fail(d.line_of("correlate.surrogate"),
           "correlate.surrogate: expected \"phase\" or \"block\", got '" + d.surrogate + "'");
  if (d.surrogates == 0 && d.line_of("correlate.surrogate") > 0)
    r.fail(d.line_of("correlate.surrogate"), "correlate.surrogate needs correlate.surrogates = N (how many)");
  r.small_int("correlate", "block", d.surrogate_block, 0, 1 << 30);
  if (d.line_of("correlate.block") > 0 && d.surrogate != "block")
    r.fail(d.line_of("correlate.block"), "correlate.block is the block length of surrogate = \"block\"");
}

// [events]: the slip detection.
void parse_event_detection(const Context& c) {
  auto& [r, d, base_dir] = c;
  if (r.str("events", "velocity", d.events_velocity)) {
    bool is_signal = false;
    for (const auto& s : d.signals) is_signal |= s.name == d.events_velocity;
    if (!is_signal)
      r.fail(d.line_of("events.velocity"),
             "events.velocity must name a signal ([signals." + d.events_velocity + "])");
  } else if (r.has_table("events")) {
    r.fail(r.table_line("events"), "[events] needs velocity = \"<signal name>\"");
  }
  double coarse = 0;
  if (r.num("events", "coarse", coarse)) d.events_coarse = coarse;
  r.num("events", "merge_fraction", d.events_merge_fraction);
  if (!(d.events_merge_fraction >= 0))
    r.fail(d.line_of("events.merge_fraction"), "events.merge_fraction must be >= 0 (0: never merge)");
  r.num("events", "min_size_fraction", d.events_min_size_fraction);
  if (!(d.events_min_size_fraction >= 0 && d.events_min_size_fraction <= 1))
    r.fail(d.line_of("events.min_size_fraction"), "events.min_size_fraction must be in [0, 1]");
  r.boolean("events", "raw", d.events_raw);
  r.small_int("events", "min_samples", d.events_min_samples, 1, 1 << 30);
  if (r.str("events", "position", d.events_position)) {
    bool is_signal = false;
    for (const auto& s : d.signals) is_signal |= s.name == d.events_position;
    if (!is_signal)
      r.fail(d.line_of("events.position"),
             "events.position must name a signal ([signals." + d.events_position + "]): the position whose travel is a slip's size");
  }
  r.boolean("events", "stats", d.events_stats);
  if (d.events_raw)
    for (const char* k : {"events.merge_fraction", "events.min_size_fraction"})
      if (d.line_of(k) > 0)
        r.fail(d.line_of(k), std::string("events.raw keeps every candidate: drop ") + k);
}

// [events]: the event-aligned averages and the prediction of slips.
void parse_event_averages(const Context& c, const std::vector<std::string>& series) {
  auto& [r, d, base_dir] = c;
  r.small_int("events", "before", d.events_before, 0, 1 << 20);
  r.small_int("events", "after", d.events_after, 0, 1 << 20);
  if (r.str_list("events", "series", d.events_series))
    for (const auto& s : d.events_series)
      check_series(c, series, s, d.line_of("events.series"), "events.series:");
  if (r.str_list("events", "predict", d.predict_series))
    for (const auto& s : d.predict_series)
      check_series(c, series, s, d.line_of("events.predict"), "events.predict:");
  r.small_int("events", "horizon", d.predict_horizon, 1, 1 << 24);
  r.small_int("events", "bootstrap", d.predict_bootstrap, 0, 100000);
  // As epoch's options (--block, --seed, --level, --derivative, ...).
  r.small_int("events", "block", d.events_block, 0, 1 << 30);
  if (d.line_of("events.block") > 0 && d.predict_bootstrap == 0)
    r.fail(d.line_of("events.block"), "events.block is the block length of the bootstrap: needs events.bootstrap = N");
  std::int64_t events_seed = 1;
  if (r.integer("events", "seed", events_seed)) {
    if (d.predict_bootstrap == 0)
      r.fail(d.line_of("events.seed"), "events.seed seeds the bootstrap: needs events.bootstrap = N");
    if (events_seed < 0) r.fail(d.line_of("events.seed"), "events.seed must be >= 0");
    d.events_seed = static_cast<std::uint64_t>(events_seed);
  }
  r.num("events", "level", d.events_level);
  if (!(d.events_level > 0 && d.events_level < 1))
    r.fail(d.line_of("events.level"), "events.level must be in (0, 1)");
  if (d.line_of("events.level") > 0 && d.predict_series.empty())
    r.fail(d.line_of("events.level"), "events.level is the confidence level of the AUC intervals: needs events.predict");
  r.boolean("events", "derivative", d.events_derivative);
  r.boolean("events", "keep_into_previous", d.events_keep_into_previous);
  r.boolean("events", "exclude_into_next", d.events_exclude_into_next);
  r.small_int("events", "size_groups", d.events_size_groups, 1, 1 << 20);
  if (r.num_list("events", "size_edges", d.events_size_edges)) {
    if (d.events_size_groups > 0)
      r.fail(d.line_of("events.size_edges"), "events.size_groups or events.size_edges, not both");
    if (d.events_size_edges.size() < 2)
      r.fail(d.line_of("events.size_edges"), "events.size_edges needs at least two edges (one group)");
    for (std::size_t i = 0; i < d.events_size_edges.size(); ++i)
      if (!std::isfinite(d.events_size_edges[i]) || (i > 0 && !(d.events_size_edges[i] > d.events_size_edges[i - 1])))
        r.fail(d.line_of("events.size_edges"), "events.size_edges must be finite and increasing");
  }
  for (const char* k : {"events.derivative", "events.keep_into_previous", "events.exclude_into_next",
                        "events.size_groups", "events.size_edges"})
    if (d.line_of(k) > 0 && d.events_series.empty() && (std::string(k) != "events.derivative" || d.predict_series.empty()))
      r.fail(d.line_of(k), std::string(k) + " applies to the event-aligned averages: needs events.series");
}

// [report]
void parse_report(const Context& c) {
  auto& [r, d, base_dir] = c;
  r.int_list("report", "diagram_frames", d.report_diagram_frames);
  for (auto f : d.report_diagram_frames)
    if (f < 0) r.fail(d.line_of("report.diagram_frames"), "report.diagram_frames must be >= 0");
  std::int64_t rf = 0;
  if (r.integer("report", "frame", rf)) {
    if (rf < 0) r.fail(d.line_of("report.frame"), "report.frame must be >= 0");
    d.report_frame = rf;
  }
  if (r.has_table("report") && d.report.empty())
    r.fail(r.table_line("report"), "[report] given but [run] has no report = \"...\" path");
}

}  // namespace


std::vector<std::string> classical_series(const RunDescription& d) {
  std::vector<std::string> out;
  if (d.dynamic) out = {"broken_ratio", "mean_fn_broken", "percolation_lr", "percolation_tb"};
  if (!d.classical) {
    for (const auto& s : slab_series(d)) out.push_back(s);
    return out;
  }
  const std::vector<std::string> dyn = out;
  out = {"n_particles", "n_contacts", "mean_fn", "mean_ft", "mean_ft_over_fn",
                                  "coordination", "n_rattlers", "c_star", "pressure", "volume_fraction",
                                  "ke_trans", "ke_rot", "speed_mean", "speed_std"};
  if (d.dem && d.dem->mu > 0) {
    out.push_back("sliding_fraction");
    out.push_back("mobile_ratio");
  }
  // measures --gravity, --kn (with detection too: the detection's stiffness), through
  // run.cpp's dem_measure_options()
  if (d.dem && d.dem->gravity) out.push_back("pe_grav");
  if (d.dem && d.dem->kn_given) out.push_back("pe_elastic");
  out.insert(out.end(), dyn.begin(), dyn.end());
  for (const auto& s : slab_series(d)) out.push_back(s);
  return out;
}

std::vector<std::string> slab_series(const RunDescription& d) {
  std::vector<std::string> out;
  if (!d.dem) return out;  // frames: the image measures' slabs (produced_series)
  for (int k = 0; k < d.slabs; ++k) {
    const std::string s = "slab" + std::to_string(k) + "_";
    for (const char* m : {"n_particles", "n_contacts", "mean_fn", "coordination"}) out.push_back(s + m);
    if (d.slab_tp) {
      out.push_back(s + "tp0");
      out.push_back(s + "tp1");
    }
  }
  return out;
}

topology::WassersteinOptions wasserstein_options(const RunDescription& d) {
  topology::WassersteinOptions w;
  w.q = d.q;
  w.rel_error = d.rel_error;
  w.essentials_separately = d.essentials_separately;
  return w;
}

std::vector<const topology::SeriesColumn*> frame_series_columns(const RunDescription& d) {
  using topology::SeriesMeasure, topology::series_column;
  std::vector<const topology::SeriesColumn*> out;
  if (d.tp) out.push_back(&series_column(SeriesMeasure::tp));
  if (d.counts) out.push_back(&series_column(SeriesMeasure::count));
  if (d.mean_lifespan) out.push_back(&series_column(SeriesMeasure::mean_lifespan));
  return out;
}

std::vector<std::string> produced_series(const RunDescription& d) {
  using topology::SeriesMeasure, topology::series_column;
  std::vector<std::string> out;
  const auto columns = frame_series_columns(d);
  for (int dim : d.dims) {
    for (const auto* c : columns) out.push_back(c->name(dim));
    for (std::size_t b = 0; b < d.bands.size(); ++b) {  // by birth band: tp<d>_band<b>, n<d>_band<b>
      const std::string band = "_band" + std::to_string(b);
      out.push_back(series_column(SeriesMeasure::tp).name(dim).append(band));
      out.push_back(series_column(SeriesMeasure::count).name(dim).append(band));
    }
  }
  for (const auto& c : classical_series(d)) out.push_back(c);
  if (d.image_measures) {  // the photoelastic field's own force proxies
    out.push_back("mean_brightness");
    out.push_back("mean_g2");
    // per slab (compute.slabs), as `series images --image-measures --slabs N` names them
    for (const char* m : {"mean_brightness_s", "mean_g2_s"})
      for (int k = 0; k < d.slabs; ++k) out.push_back(m + std::to_string(k));
  }
  for (int dim : d.w2_dims) out.push_back(series_column(SeriesMeasure::w2).name(dim));
  for (const auto& sig : d.signals) out.push_back(sig.name);
  return out;
}

// One function per table, in the order the checks across tables need: the input first
// (its kind decides what [compute] may ask), the signals before [compute] (no series
// may take a signal's name), [compute] before [correlate] and [events] (they name its
// series).
RunDescription parse_run_description(std::string_view text, const std::string& file,
                                     const std::string& base_dir) {
  TomlDocument doc = parse_toml_subset(text, file);
  RunDescription d;
  d.file = file;
  d.text = std::string(text);
  Reader r(doc, d);
  const Context c{r, d, base_dir};
  parse_run(c);
  parse_input(c);
  parse_select(c);
  parse_signals(c, doc);
  parse_compute(c);
  check_signal_names(c);
  const auto series = produced_series(d);
  parse_correlate(c, series);
  parse_event_detection(c);
  parse_event_averages(c, series);
  parse_report(c);
  r.reject_leftovers({"", "run", "frames", "dem", "preprocess", "select", "compute", "correlate",
                      "events", "report"});
  return d;
}

RunDescription load_run_description(const std::string& path) {
  std::string text = io::read_file(path);
  std::string base = fs::path(path).parent_path().string();
  return parse_run_description(text, path, base);
}

}  // namespace forcescape::pipeline