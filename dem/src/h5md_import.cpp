// H5MD 1.1 -> ContactNetwork (see h5md_import.hpp): loads libforcescape_h5md.so (the HDF5
// side, h5md_plugin.hpp) on first use, and builds each frame's network from the plugin's
// two DumpFrames with build_network, as the dump and CSV readers do.
#include "forcescape/dem/h5md_import.hpp"

#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "forcescape/common/cancel.hpp"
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

std::string exe_dir() {
  std::string buf(4096, '\0');
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size());
  if (n <= 0 || static_cast<std::size_t>(n) >= buf.size()) return "";
  buf.resize(static_cast<std::size_t>(n));
  const auto slash = buf.rfind('/');
  return slash == std::string::npos ? "" : buf.substr(0, slash == 0 ? 1 : slash);
}

std::string try_load(std::string path, const H5mdV1** out) {
  if (path.find('/') == std::string::npos) path = "./" + path;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::strerror(errno);
  void* h = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    const char* e = ::dlerror();
    std::string why = e ? e : "dlopen failed";
    if (why.rfind(path + ": ", 0) == 0) why.erase(0, path.size() + 2);
    return why;
  }
  using Entry = const H5mdV1* (*)();
  const auto entry = reinterpret_cast<Entry>(::dlsym(h, detail::kH5mdEntryPoint));
  const H5mdV1* t = entry ? entry() : nullptr;
  std::string why;
  if (!entry)
    why = std::string("no symbol ") + detail::kH5mdEntryPoint + " (not a forcescape H5MD plugin)";
  else if (!t || t->abi != detail::kH5mdAbi || t->size < sizeof(H5mdV1))
    why = "plugin ABI " + std::to_string(t ? t->abi : 0) + ", this build needs " + std::to_string(detail::kH5mdAbi);
  if (!why.empty()) {
    ::dlclose(h);
    return why;
  }
  *out = t;  // never unloaded
  return "";
}

Loaded load() {
  std::vector<std::pair<std::string, std::string>> places;  // {label, path}
  const char* env = std::getenv("FORCESCAPE_H5MD_PLUGIN");
  if (env && *env) {
    places.emplace_back("$FORCESCAPE_H5MD_PLUGIN=", env);
  } else {
    const std::string dir = exe_dir();
    const std::string name = detail::kH5mdPluginName;
    if (!dir.empty()) places.emplace_back("", dir + "/" + name);
    if (*FORCESCAPE_H5MD_BUILD_PATH) places.emplace_back("", FORCESCAPE_H5MD_BUILD_PATH);
    if (!dir.empty()) places.emplace_back("", dir + "/" + FORCESCAPE_H5MD_BIN_TO_LIB + "/" + name);
  }
  Loaded r;
  std::string tried;
  for (std::size_t i = 0; i < places.size(); ++i) {
    const auto& [label, path] = places[i];
    bool seen = false;
    for (std::size_t j = 0; j < i; ++j) seen = seen || places[j].second == path;
    if (seen) continue;
    const std::string why = try_load(path, &r.table);
    if (why.empty()) return r;
    if (!tried.empty()) tried += "; ";
    tried += label + path + " (" + why + ")";
  }
  r.failure = std::string("reading H5MD needs the plugin ") + detail::kH5mdPluginName +
              " (HDF5), which could not be loaded; tried " + (tried.empty() ? "nothing (a build without HDF5)" : tried);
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
