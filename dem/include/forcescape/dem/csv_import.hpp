// Generic CSV form for in-house DEM codes: a particles file and a contacts file, each a
// comma-separated table with a header line, plain or .gz, streamed frame by frame.
// Consecutive rows with the same value in the frame column form one frame; a file
// without that column is one frame (timestep 0). Frames are matched as for dumps.
//
// Particle columns are found by the standard names of lammps_import.hpp (id, type, x, y,
// z, radius|diameter, vx, ..., mass); `particle_names` maps a standard name to the
// header name an in-house code uses (e.g. {"id", "pid"}, {"x", "px"}). Contact columns
// come through the ColumnMap (names as in the contacts header, or 1-based positions).
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "forcescape/dem/column_map.hpp"
#include "forcescape/dem/contact_network.hpp"
#include "forcescape/dem/dump_reader.hpp"
#include "forcescape/dem/lammps_import.hpp"

namespace forcescape::dem {

struct CsvOptions {
  std::vector<std::pair<std::string, std::string>> particle_names;  // standard -> header
  std::string frame_column = "frame";
  // The box (and which directions are periodic). Default: the particles' bounding box
  // (centre +- radius), nothing periodic.
  std::optional<Box> box;
  ImportOptions import;
};

class CsvFrameReader;  // csv_import.cpp

class CsvPairReader {
 public:
  CsvPairReader(std::string particles, std::string contacts, ColumnMap map, CsvOptions opt = {});
  ~CsvPairReader();
  // Next matched frame; false at the end of both files. Errors as io::InputError
  // "<file>:<line>: ..." or "<file>: timestep T: ...".
  bool next(ContactNetwork& net);

 private:
  std::unique_ptr<CsvFrameReader> particles_, contacts_;
  ColumnMap map_;
  CsvOptions opt_;
  DumpFrame fa_, fc_;
  std::int64_t frames_ = 0;
};

}  // namespace forcescape::dem
