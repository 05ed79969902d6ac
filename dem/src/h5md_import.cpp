// H5MD 1.1 -> ContactNetwork (see h5md_import.hpp): loads libforcescape_h5md.so (the HDF5
// side, h5md_plugin.hpp) on first use, and builds each frame's network from the plugin's
// two DumpFrames with build_network, as the dump and CSV readers do.
#include "forcescape/dem/h5md_import.hpp"

#include <cstring>
#include <stdexcept>
#include <utility>

#include "forcescape/common/cancel.hpp"
#include "forcescape/common/plugin_loader.hpp"
#include "forcescape/io/budget.hpp"
#include "forcescape/io/error.hpp"
#include "h5md_plugin.hpp"

// Set by dem/CMakeLists.txt: where this build tree puts the plugin ("" without HDF5), and
// the install layout's path from the executables' directory to the plugin's.
#ifndef FORCESCAPE_H5MD_BUILD_PATH
#define FORCESCAPE_H5MD_BUILD_PATH ""
#endif
#ifndef FORCESCAPE_H5MD_BIN_TO_LIB
#define FORCESCAPE_H5MD_BIN_TO_LIB "../lib"
#endif

namespace forcescape::dem {

namespace {

using detail::H5mdV1;

struct Loaded {
  const H5mdV1* table = nullptr;
  std::string failure;
};

Loaded load() {
  const auto p = common::load_plugin<H5mdV1>(
      {"FORCESCAPE_H5MD_PLUGIN", detail::kH5mdPluginName, FORCESCAPE_H5MD_BUILD_PATH, FORCESCAPE_H5MD_BIN_TO_LIB},
      detail::kH5mdEntryPoint, "H5MD", detail::kH5mdAbi, [](const H5mdV1&) { return std::string(); });
  Loaded r{p.table, ""};
  if (!r.table)
    r.failure = std::string("reading H5MD needs the plugin ") + detail::kH5mdPluginName +
                " (HDF5), which could not be loaded; tried " +
                (p.tried.empty() ? "nothing (a build without HDF5)" : p.tried);
  return r;
}

const H5mdV1& plugin(const std::string& file) {
  static const Loaded loaded = load();  // once, thread-safe
  if (loaded.table) return *loaded.table;
  throw io::InputError::at(file, loaded.failure);
}

}  // namespace

std::string h5md_default_columns(const std::vector<std::string>& c) {
  auto has = [&](const char* n) {
    for (const auto& s : c)
      if (s == n) return true;
    return false;
  };
  std::string m = "id1=id1,id2=id2";
  auto add = [&](const char* field) {
    if (has(field)) m += std::string(",") + field + "=" + field;
  };
  // The signed scalar fn before the vector fn (fnx..), the total force f (fx..) last; with
  // the total force the tangential part is computed from it, so ft is not mapped.
  bool total = false;
  if (has("fn")) add("fn");
  else if (has("fnx")) add("fnx"), add("fny"), add("fnz");
  else if (has("fx")) add("fx"), add("fy"), add("fz"), total = true;  // split along the centre line
  if (total) {
  } else if (has("ft")) add("ft");
  else if (has("ftx")) add("ftx"), add("fty"), add("ftz");
  add("overlap");
  add("area");
  return m;
}

H5mdReader::H5mdReader(std::string path, H5mdOptions h5md, bool need_contacts, ColumnMap map, ImportOptions opt)
    : path_(std::move(path)), need_contacts_(need_contacts), map_(std::move(map)), opt_(std::move(opt)) {
  const H5mdV1& p = plugin(path_);
  detail::H5mdRequest req;
  req.group = std::move(h5md.group);
  req.contacts = std::move(h5md.contacts);
  req.need_contacts = need_contacts;
  req.max_bytes = static_cast<double>(io::memory_budget());
  detail::H5mdLayout layout;
  try {
    handle_ = p.open(path_, req, layout);
  } catch (const std::runtime_error& e) {
    rethrow(e);
  }
  steps_ = std::move(layout.steps);
  if (opt_.dimension == 0) opt_.dimension = layout.dimension;
}

void H5mdReader::rethrow(const std::runtime_error& e) const {
  const std::string what = e.what();
  if (what.rfind("budget: ", 0) == 0) throw io::BudgetError(io::InputError::at(path_, what.substr(8)).what());
  throw io::InputError::at(path_, what);
}

H5mdReader::~H5mdReader() {
  if (handle_) plugin(path_).close(handle_);
}

bool H5mdReader::next(ContactNetwork& net) {
  const H5mdV1& p = plugin(path_);
  for (;;) {
    if (next_ >= steps_.size()) return false;
    common::poll_cancel();  // one frame between polls (a few thousand rows: ~0.1-1 ms)
    std::string why;
    try {
      why = p.read(handle_, next_++, fa_, fc_);
    } catch (const std::runtime_error& e) {
      rethrow(e);
    }
    if (!why.empty()) {
      if (opt_.skip_unmatched) continue;
      throw io::InputError::at(path_, why + " (skip_unmatched / --skip-unmatched skips such frames)");
    }
    break;
  }
  if (need_contacts_ && !map_.has(MapField::id1)) {
    const std::string m = h5md_default_columns(fc_.columns);
    std::string offered;
    for (std::size_t k = 2; k < fc_.columns.size(); ++k) offered += (offered.empty() ? "" : ", ") + fc_.columns[k];
    try {
      map_ = ColumnMap::parse(m);
    } catch (const std::invalid_argument& e) {
      throw io::InputError::at(path_, "timestep " + std::to_string(fc_.timestep) +
                                          ": no contact force among the contact quantities (" +
                                          (offered.empty() ? "none" : offered) +
                                          "): store /observables/<contacts>/fn (scalar or vector) or f, or map "
                                          "the columns (--columns, dem.columns)");
    }
  }
  build_network(fa_, path_, need_contacts_ ? &fc_ : nullptr, path_, map_, opt_, net);
  ++frames_;
  return true;
}

}  // namespace forcescape::dem
