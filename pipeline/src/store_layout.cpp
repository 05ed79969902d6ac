// Shared readers of the store layout (store_layout.hpp).
#include "forcescape/pipeline/store_layout.hpp"

#include <stdexcept>

#include "forcescape/io/error.hpp"
#include "forcescape/version.hpp"

namespace forcescape::pipeline {

std::string diagram_group(int dim) { return "/diagrams/dim" + std::to_string(dim); }

void check_store_format(const Store& s) {
  if (!s.has_attr("/", "format") || s.attr_string("/", "format") != kStoreFormat)
    throw io::InputError::at(s.path(), "not a forcescape store (no format = \"forcescape-store\" attribute)");
  const std::int64_t v = s.has_attr("/", "format_version") ? s.attr_int("/", "format_version") : -1;
  if (v != kStoreFormatVersion)
    throw io::InputError::at(s.path(), (v < 0 ? std::string("no format_version") : "format_version " + std::to_string(v)) +
                                           ": this forcescape " + std::string(forcescape::version) +
                                           " reads store format_version " + std::to_string(kStoreFormatVersion) +
                                           " only; use the forcescape that wrote it, or run again");
}

std::vector<int> stored_diagram_dims(const Store& s) {
  std::vector<int> out;
  for (int d = 0; d <= 2; ++d)
    if (s.exists(diagram_group(d))) out.push_back(d);
  return out;
}

std::int64_t frames_done(const Store& s) {
  return s.has_attr("/frames", "frames_done") ? s.attr_int("/frames", "frames_done") : 0;
}

topology::Diagram read_frame_diagram(const Store& s, std::int64_t frame, std::span<const int> dims) {
  if (frame < 0 || frame >= frames_done(s))
    throw std::out_of_range(s.path() + ": frame " + std::to_string(frame) + " is not stored");
  std::vector<int> all;
  if (dims.empty()) {
    all = stored_diagram_dims(s);
    dims = all;
  }
  topology::Diagram out;
  out.cell_kind = s.exists("/frames/timestep") ? topology::CellKind::graph_edge : topology::CellKind::grid;
  if (s.has_attr("/frames", "width")) {
    out.shape = {s.attr_int("/frames", "width"), s.attr_int("/frames", "height"), 1};
  }
  for (int d : dims) {
    const std::string g = diagram_group(d);
    if (!s.exists(g)) throw std::runtime_error(s.path() + ": no diagrams of dim " + std::to_string(d));
    auto off = s.read_range<std::int64_t>(g + "/offsets", static_cast<std::uint64_t>(frame), 2);
    const auto first = static_cast<std::uint64_t>(off[0]);
    const auto count = static_cast<std::uint64_t>(off[1] - off[0]);
    auto birth = s.read_range<double>(g + "/birth", first, count);
    auto death = s.read_range<double>(g + "/death", first, count);
    auto ess = s.read_range<std::uint8_t>(g + "/essential", first, count);
    auto bc = s.read_range<std::int64_t>(g + "/birth_cell", first, count);
    auto dc = s.read_range<std::int64_t>(g + "/death_cell", first, count);
    for (std::uint64_t i = 0; i < count; ++i) {
      topology::PersistencePoint p;
      p.dim = d;
      p.birth = birth[i];
      p.death = death[i];
      p.essential = ess[i] != 0;
      p.birth_cell = bc[i];
      p.death_cell = dc[i];
      out.points.push_back(p);
    }
  }
  out.canonicalize();
  return out;
}

std::vector<double> read_series(const Store& s, const std::string& name) {
  if (s.exists("/series/" + name)) {
    auto v = s.read<double>("/series/" + name);
    v.resize(static_cast<std::size_t>(std::min<std::int64_t>(frames_done(s), static_cast<std::int64_t>(v.size()))));
    return v;
  }
  if (s.exists("/signals/" + name)) return s.read<double>("/signals/" + name);
  throw std::runtime_error(s.path() + ": no series or signal named '" + name + "'");
}

std::vector<std::string> series_names(const Store& s) { return s.list("/series"); }
std::vector<std::string> signal_names(const Store& s) {
  std::vector<std::string> out;
  for (const auto& n : s.list("/signals"))
    if (!s.is_group("/signals/" + n)) out.push_back(n);
  return out;
}

}  // namespace forcescape::pipeline
