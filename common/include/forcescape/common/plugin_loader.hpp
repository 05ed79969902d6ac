#pragma once
// The one loader of forcescape's plugins (libforcescape_h5md.so: the HDF5 side of the
// H5MD reader, dem/; libforcescape_codecs.so: OpenCV imgcodecs/videoio, imaging/): where
// a plugin is looked for, dlopen, its entry point and ABI check, and the one-line reason
// naming every path tried with dlopen's own error (dlerror()). A plugin exports
// `const Table* ENTRY()` returning a static table whose first members are
// `std::uint32_t abi, size`; a loaded plugin is never unloaded (what it returned may
// live to the end of the process). Only the two TUs that load a plugin include this.
#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace forcescape::common {

struct PluginPlaces {
  const char* env;         // when this variable is set and not empty: that path only
  const char* file_name;   // e.g. "libforcescape_h5md.so"
  const char* build_path;  // where this build tree puts it ("" if nowhere)
  const char* bin_to_lib;  // the install layout's path from the executables' directory
};

template <class Table>
struct LoadedPlugin {
  const Table* table = nullptr;
  std::string tried;  // when table is null: "PATH (why); PATH (why)", "" if no place
};

namespace detail {

// The directory of the running executable ("" if unknown).
inline std::string exe_dir() {
  std::string buf(4096, '\0');
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size());
  if (n <= 0 || static_cast<std::size_t>(n) >= buf.size()) return "";
  buf.resize(static_cast<std::size_t>(n));
  const auto slash = buf.rfind('/');
  return slash == std::string::npos ? "" : buf.substr(0, slash == 0 ? 1 : slash);
}

// "" if `path` loaded and is the plugin (its table in *out), else why not.
template <class Table, class Check>
std::string try_load(std::string path, const char* entry_point, const char* kind, std::uint32_t abi,
                     Check& check, const Table** out) {
  if (path.find('/') == std::string::npos) path = "./" + path;  // a path, not a search
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::strerror(errno);
  void* h = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    const char* e = ::dlerror();
    std::string why = e ? e : "dlopen failed";
    if (why.rfind(path + ": ", 0) == 0) why.erase(0, path.size() + 2);  // the path is said once
    // The dynamic loader's words for a full address space (ulimit -v, a cgroup): say it.
    if (why.find("failed to map segment") != std::string::npos || why.find("annot allocate memory") != std::string::npos)
      why += " (out of memory: the address space left cannot hold the plugin)";
    return why;
  }
  using Entry = const Table* (*)();
  const auto entry = reinterpret_cast<Entry>(::dlsym(h, entry_point));
  const Table* t = entry ? entry() : nullptr;
  std::string why;
  if (!entry)
    why = std::string("no symbol ") + entry_point + " (not a forcescape " + kind + " plugin)";
  else if (!t || t->abi != abi || t->size < sizeof(Table))
    why = "plugin ABI " + std::to_string(t ? t->abi : 0) + ", this build needs " + std::to_string(abi);
  else
    why = check(*t);
  if (!why.empty()) {
    ::dlclose(h);
    return why;
  }
  *out = t;
  return "";
}

}  // namespace detail

// Looks in order at $env (if set: only there), else the executable's directory, the build
// tree, and the install layout's lib directory (each path once). check(const Table&)
// returns "" when the table fits this build, else why not (e.g. another OpenCV).
template <class Table, class Check>
LoadedPlugin<Table> load_plugin(const PluginPlaces& where, const char* entry_point, const char* kind,
                                std::uint32_t abi, Check check) {
  std::vector<std::pair<std::string, std::string>> places;  // {label, path}
  const char* env = std::getenv(where.env);
  if (env && *env) {
    places.emplace_back(std::string("$") + where.env + "=", env);
  } else {
    const std::string dir = detail::exe_dir();
    const std::string name = where.file_name;
    if (!dir.empty()) places.emplace_back("", dir + "/" + name);
    if (*where.build_path) places.emplace_back("", where.build_path);
    if (!dir.empty()) places.emplace_back("", dir + "/" + where.bin_to_lib + "/" + name);
  }
  LoadedPlugin<Table> r;
  for (std::size_t i = 0; i < places.size(); ++i) {
    const auto& [label, path] = places[i];
    bool seen = false;
    for (std::size_t j = 0; j < i; ++j) seen = seen || places[j].second == path;
    if (seen) continue;
    const std::string why = detail::try_load(path, entry_point, kind, abi, check, &r.table);
    if (why.empty()) return r;
    if (!r.tried.empty()) r.tried += "; ";
    r.tried += label + path + " (" + why + ")";
  }
  return r;
}

}  // namespace forcescape::common
