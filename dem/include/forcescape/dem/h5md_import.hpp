// Import of H5MD 1.1 files (HDF5 for molecular data: P. H. Colberg et al., Comput. Phys.
// Commun. 185, 1120 (2014); nongnu.org/h5md): one particles group, frame by frame, with the
// contacts of a documented convention (docs/dem.md, "H5MD"):
//   /particles/<group>/{box, position, id, species, velocity, mass, radius|diameter}
//   /connectivity/<contacts>            contact pairs: particle rows, [T][M][2]
//   /observables/<contacts>/<quantity>  per-contact values, [T][M] or [T][M][D]
// A scalar quantity q is the contact column "q", a vector one "qx", "qy"(, "qz"), so a
// vector `fn` maps as fnx,fny,fnz (the ColumnMap names). Frames are position's samples;
// the other time-dependent elements are matched by step.
//
// HDF5 is read by a plugin (src/h5md_plugin.hpp), so this header and forcescape_dem carry
// no HDF5 dependency. Errors are io::InputError "<file>: <HDF5 path or step>: what".
#pragma once
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "forcescape/dem/column_map.hpp"
#include "forcescape/dem/contact_network.hpp"
#include "forcescape/dem/dump_reader.hpp"
#include "forcescape/dem/lammps_import.hpp"

namespace forcescape::dem {

struct H5mdOptions {
  std::string group;     // /particles/<group>; empty: the only one
  std::string contacts;  // /connectivity/<contacts>; empty: "contacts"
};

// The contact columns an H5MD file offers by name (id1, id2 and the observables' columns),
// mapped by their own names: the ColumnMap of the fields among them (id1, id2, fn or
// fnx.., ft or ftx.., fx.., overlap, area). Used when no map is given.
std::string h5md_default_columns(const std::vector<std::string>& contact_columns);

class H5mdReader {
 public:
  // need_contacts false: positions only (the contacts are detected from geometry).
  // An empty `map` text: h5md_default_columns of the file.
  H5mdReader(std::string path, H5mdOptions h5md, bool need_contacts, ColumnMap map, ImportOptions opt = {});
  ~H5mdReader();
  H5mdReader(const H5mdReader&) = delete;
  H5mdReader& operator=(const H5mdReader&) = delete;

  bool next(ContactNetwork& net);
  std::int64_t frames() const noexcept { return frames_; }
  std::int64_t total_frames() const noexcept { return static_cast<std::int64_t>(steps_.size()); }

 private:
  // The plugin's runtime_error as io::InputError "<file>: ..." (io::BudgetError for its
  // "budget: " refusals).
  [[noreturn]] void rethrow(const std::runtime_error& e) const;

  std::string path_;
  void* handle_ = nullptr;
  bool need_contacts_;
  ColumnMap map_;
  ImportOptions opt_;
  std::vector<std::int64_t> steps_;
  std::size_t next_ = 0;
  DumpFrame fa_, fc_;
  std::int64_t frames_ = 0;
};

}  // namespace forcescape::dem
