// The H5MD reader's HDF5 side lives in a plugin of ours, libforcescape_h5md.so
// (dem/plugin/h5md_plugin.cpp), loaded with dlopen the first time an H5MD file is opened
// (h5md_import.cpp). The light `forcescape` links forcescape_dem but must not load HDF5
// (docs/cli.md, tests/cli/light_binary_test.sh); the plugin keeps HDF5 out of its ELF
// NEEDED entries while `measures h5md`, `series dem --h5md` and `diagram dem --h5md` still
// run in it. The same scheme as imaging's codecs plugin (imaging/src/codecs.hpp).
//
// The plugin turns one H5MD frame into the two DumpFrames the dump reader would produce
// (atoms: id, type, x, y, z, vx.., radius|diameter, mass, omegax..; contacts: id1, id2 and
// the contact observables), so the network is built by build_network, the code every
// other DEM source uses. It throws std::runtime_error with one line naming the HDF5 object
// (the loader prefixes the file name). Only the serial HDF5 C API is used.
//
// Where the plugin is looked for, in order (the first that loads wins):
//   1. $FORCESCAPE_H5MD_PLUGIN, if set and not empty (then nothing else is tried);
//   2. next to the executable (the directory of /proc/self/exe);
//   3. where this build tree puts it (baked in at configure time);
//   4. <executable dir>/<bin-to-lib>/libforcescape_h5md.so (an install: ../lib).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "forcescape/dem/dump_reader.hpp"

namespace forcescape::dem::detail {

inline constexpr std::uint32_t kH5mdAbi = 1;
inline constexpr const char* kH5mdPluginName = "libforcescape_h5md.so";
inline constexpr const char* kH5mdEntryPoint = "forcescape_h5md_v1";

struct H5mdRequest {
  std::string group;     // /particles/<group>; empty: the only group under /particles
  std::string contacts;  // /connectivity/<contacts>; empty: "contacts" when present
  bool need_contacts = true;
  // Refuse (message "budget: ...") an element whose sample, or whose whole dataset when
  // fixed in time, holds more bytes as doubles than this (0: no limit): a damaged or
  // hostile file can declare a huge dataspace it holds no data for.
  double max_bytes = 0;
};

struct H5mdLayout {
  std::string group;     // the particles group read
  std::string contacts;  // the connectivity element read ("" when none)
  int dimension = 3;     // box attribute `dimension`
  std::vector<std::int64_t> steps;  // position/step of every frame
};

struct H5mdV1 {
  std::uint32_t abi;   // kH5mdAbi
  std::uint32_t size;  // sizeof(H5mdV1) as the plugin was built
  // Opens the file and checks its layout; a handle for read/close. Throws.
  void* (*open)(const std::string& path, const H5mdRequest& req, H5mdLayout& out);
  void (*close)(void* handle) noexcept;
  // Frame `k` (index into H5mdLayout::steps) into `atoms` and `contacts` (contacts left
  // with rows = 0 when the file has none). Returns "" or, when a time-dependent element
  // has no sample at that step, the one-line reason (the caller skips the frame with
  // skip_unmatched, else fails with it). Throws on anything else.
  std::string (*read)(void* handle, std::size_t k, DumpFrame& atoms, DumpFrame& contacts);
};

}  // namespace forcescape::dem::detail

extern "C" const forcescape::dem::detail::H5mdV1* forcescape_h5md_v1();
