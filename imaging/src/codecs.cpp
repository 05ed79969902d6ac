// Finding and loading libforcescape_codecs.so (see codecs.hpp).
#include "codecs.hpp"

#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "forcescape/io/error.hpp"

// Set by imaging/CMakeLists.txt: where this build tree puts the plugin, and the install
// layout's path from the executables' directory to the plugin's.
#ifndef FORCESCAPE_CODECS_BUILD_PATH
#define FORCESCAPE_CODECS_BUILD_PATH ""
#endif
#ifndef FORCESCAPE_CODECS_BIN_TO_LIB
#define FORCESCAPE_CODECS_BIN_TO_LIB "../lib"
#endif

namespace forcescape::imaging::detail {

namespace {

struct Loaded {
  const CodecsV1* table = nullptr;
  std::string failure;  // why not, naming every place tried
};

std::string exe_dir() {
  std::string buf(4096, '\0');
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size());
  if (n <= 0 || static_cast<std::size_t>(n) >= buf.size()) return "";
  buf.resize(static_cast<std::size_t>(n));
  const auto slash = buf.rfind('/');
  return slash == std::string::npos ? "" : buf.substr(0, slash == 0 ? 1 : slash);
}

// "" if `path` loaded and is our plugin (its table in *out), else why not.
std::string try_load(std::string path, const CodecsV1** out) {
  if (path.find('/') == std::string::npos) path = "./" + path;  // a path, not a search
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::strerror(errno);
  void* h = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    const char* e = ::dlerror();
    std::string why = e ? e : "dlopen failed";
    if (why.rfind(path + ": ", 0) == 0) why.erase(0, path.size() + 2);
    return why;
  }
  using Entry = const CodecsV1* (*)();
  const auto entry = reinterpret_cast<Entry>(::dlsym(h, kCodecsEntryPoint));
  const CodecsV1* t = entry ? entry() : nullptr;
  std::string why;
  if (!entry)
    why = std::string("no symbol ") + kCodecsEntryPoint + " (not a forcescape codecs plugin)";
  else if (!t || t->abi != kCodecsAbi || t->size < sizeof(CodecsV1))
    why = "plugin ABI " + std::to_string(t ? t->abi : 0) + ", this build needs " + std::to_string(kCodecsAbi);
  else if (std::strcmp(t->opencv_version, CV_VERSION) != 0)
    why = std::string("built against OpenCV ") + t->opencv_version + ", this build uses " + CV_VERSION;
  if (!why.empty()) {
    ::dlclose(h);
    return why;
  }
  *out = t;  // never unloaded: Mats and captures from it may live to the end
  return "";
}

Loaded load() {
  std::vector<std::pair<std::string, std::string>> places;  // {label, path}
  const char* env = std::getenv("FORCESCAPE_CODECS_PLUGIN");
  if (env && *env) {
    places.emplace_back("$FORCESCAPE_CODECS_PLUGIN=", env);
  } else {
    const std::string dir = exe_dir();
    const std::string name = kCodecsPluginName;
    if (!dir.empty()) places.emplace_back("", dir + "/" + name);
    if (*FORCESCAPE_CODECS_BUILD_PATH) places.emplace_back("", FORCESCAPE_CODECS_BUILD_PATH);
    if (!dir.empty()) places.emplace_back("", dir + "/" + FORCESCAPE_CODECS_BIN_TO_LIB + "/" + name);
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
  r.failure = std::string("needs the image codecs plugin ") + kCodecsPluginName +
              " (OpenCV imgcodecs/videoio), which could not be loaded; tried " + tried;
  return r;
}

}  // namespace

const CodecsV1& codecs(const std::string& file, bool as_runtime_error) {
  static const Loaded loaded = load();  // once, thread-safe
  if (loaded.table) return *loaded.table;
  if (as_runtime_error) throw std::runtime_error(io::detail::one_line(file + ": " + loaded.failure));
  throw io::InputError::at(file, loaded.failure);
}

}  // namespace forcescape::imaging::detail
