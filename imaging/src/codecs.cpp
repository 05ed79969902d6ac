// Finding and loading libforcescape_codecs.so (see codecs.hpp).
#include "codecs.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

#include "forcescape/common/plugin_loader.hpp"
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

Loaded load() {
  // Its Mats and captures may live to the end: never unloaded (common::load_plugin).
  const auto p = common::load_plugin<CodecsV1>(
      {"FORCESCAPE_CODECS_PLUGIN", kCodecsPluginName, FORCESCAPE_CODECS_BUILD_PATH, FORCESCAPE_CODECS_BIN_TO_LIB},
      kCodecsEntryPoint, "codecs", kCodecsAbi, [](const CodecsV1& t) {
        return std::strcmp(t.opencv_version, CV_VERSION) == 0
                   ? std::string()
                   : std::string("built against OpenCV ") + t.opencv_version + ", this build uses " + CV_VERSION;
      });
  Loaded r{p.table, ""};
  if (!r.table)
    r.failure = std::string("needs the image codecs plugin ") + kCodecsPluginName +
                " (OpenCV imgcodecs/videoio), which could not be loaded; tried " + p.tried;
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
