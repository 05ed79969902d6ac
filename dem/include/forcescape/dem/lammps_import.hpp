// Import of LAMMPS / LIGGGHTS dump pairs: a `dump custom` atom file and a `dump local`
// contact file (LIGGGHTS compute pair/gran/local, LAMMPS compute pair/local +
// property/local), streamed frame by frame and matched by timestep, into one
// ContactNetwork per frame.
//
// Atom columns are found by their standard names in any order: id (required), type,
// x|xu|xs (and y, z likewise; xs = scaled), radius|diameter, vx vy vz, omegax omegay
// omegaz, mass. Contact columns come through the ColumnMap. See
// ../shared/data/dem/README.md for the formats' gotchas, all handled here.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "forcescape/dem/column_map.hpp"
#include "forcescape/dem/contact_network.hpp"
#include "forcescape/dem/dump_reader.hpp"

namespace forcescape::dem {

struct ImportOptions {
  WallSpec walls;
  // Contact columns to keep by name or 1-based position (ContactNetwork::extra_names).
  std::vector<std::string> keep_columns;
  // 0 = auto (2 when every z is equal), else 2 or 3.
  int dimension = 0;
  // When the two files' timesteps differ: false = error (default), true = skip frames of
  // the file that is behind until they match (e.g. contacts dumped every 10th frame).
  bool skip_unmatched = false;
};

// Builds the network of one frame from an atom frame and (optionally) a contact frame.
// `cols` are the resolved ColumnMap indices for contacts.ncols(). Throws io::InputError
// naming the file and timestep on NaN positions, duplicate atom ids, unknown atom ids in
// a contact, self-contacts or non-finite forces.
void build_network(const DumpFrame& atoms, const std::string& atoms_path,
                   const DumpFrame* contacts, const std::string& contacts_path,
                   const ColumnMap& map, const ImportOptions& opt, ContactNetwork& net);

class DumpPairReader {
 public:
  // contacts_path may be empty: atoms only (contacts then come from detection).
  DumpPairReader(std::string atoms_path, std::string contacts_path, ColumnMap map,
                 ImportOptions opt = {});

  // Next matched frame into net (buffers reused). false at the end of both files; an
  // error if one file ends before the other or the timesteps differ.
  bool next(ContactNetwork& net);
  // Frames returned so far.
  std::int64_t frames() const { return frames_; }

 private:
  DumpReader atoms_;
  std::optional<DumpReader> contacts_;
  ColumnMap map_;
  ImportOptions opt_;
  DumpFrame fa_, fc_;
  std::int64_t frames_ = 0;
};

}  // namespace forcescape::dem
