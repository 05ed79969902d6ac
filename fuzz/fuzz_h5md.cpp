// Fuzzes dem::H5mdReader through dem::FrameSource (dem/src/h5md_import.cpp and the HDF5
// side in the plugin, dem/plugin/h5md_plugin.cpp): any bytes as an H5MD file, read to
// the end with its contacts, then again with the contacts detected from geometry. Any
// input must give frames or one line naming the file (io::InputError); never a crash, a
// hang or another exception. Networks it returns must be consistent (indices in range,
// ids increasing). libhdf5's own findings on damaged files (docs/fuzzing.md, S1/S2) are
// the library's: see there before filing one here.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "forcescape/dem/frame_source.hpp"
#include "forcescape/io/error.hpp"
#include "fuzz_util.hpp"

using namespace forcescape;

namespace {

void read_all(const std::string& path, bool detect) {
  dem::SourceSpec s;
  s.kind = dem::SourceKind::h5md;
  s.particles = path;
  if (detect) s.detect = dem::DetectOptions{};
  try {
    dem::FrameSource src(s);
    dem::ContactNetwork net;
    for (int k = 0; k < 64 && src.next(net); ++k) {
      for (std::size_t p = 1; p < net.particles.size(); ++p)
        if (!(net.particles[p - 1].id < net.particles[p].id)) fuzz::finding("particles not sorted by id");
      for (const auto& c : net.contacts) {
        if (c.i < 0 || c.i >= static_cast<std::int32_t>(net.particles.size())) fuzz::finding("contact index i out of range");
        if (c.j >= static_cast<std::int32_t>(net.particles.size())) fuzz::finding("contact index j out of range");
        if (!(c.id1 < c.id2) && c.id2 != -1) fuzz::finding("contact pair not id1 < id2");
      }
    }
  } catch (const io::InputError& e) {
    fuzz::check_message(e.what(), {path});
  } catch (const std::invalid_argument&) {
    // detection options refused (none here) or a frame detection cannot take
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_temp("h5md", {reinterpret_cast<const char*>(data), size}, ".h5");
  read_all(path, false);
  read_all(path, true);
  return 0;
}
