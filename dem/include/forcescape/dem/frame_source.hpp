// One source of DEM frames, whatever the files (issue 15 item 3): a LAMMPS/LIGGGHTS dump
// pair, an in-house CSV pair, or PeGS2 force solutions, with the contacts detected from
// geometry when there is no contact file. `measures`, `series dem` and `diagram dem` read
// their frames only through it. H5MD files (positions and contacts in one file) are the
// fourth kind.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "forcescape/dem/column_map.hpp"
#include "forcescape/dem/contact_detection.hpp"
#include "forcescape/dem/contact_network.hpp"
#include "forcescape/dem/csv_import.hpp"
#include "forcescape/dem/h5md_import.hpp"
#include "forcescape/dem/lammps_import.hpp"

namespace forcescape::dem {

enum class SourceKind { dump, csv, pegs2, h5md };

struct SourceSpec {
  SourceKind kind = SourceKind::dump;
  // dump: the `dump custom` atom file; csv: the particle table; pegs2: particle_positions.txt;
  // h5md: the H5MD file (particles and contacts)
  std::string particles;
  // dump: the `dump local` contact file; csv: the contact table; pegs2: Adjacency_list.txt;
  // h5md: always empty. Empty (dump and csv): the contacts are detected from geometry (`detect`).
  std::string contacts;
  // dump, csv and h5md: which contact column holds what (h5md: an empty map = the file's
  // quantities by their names, h5md_default_columns)
  ColumnMap columns;
  ImportOptions import;   // walls, dimension, unmatched frames, kept columns
  CsvOptions csv;         // csv only; its `import` is replaced by `import` above
  std::optional<DetectOptions> detect;  // contacts from positions and radii
  H5mdOptions h5md;       // h5md only: which particles group and contact pairs
};

class FrameSource {
 public:
  // Opens the files (errors as io::InputError naming the file). A detection request with
  // a contact file, or a missing contact file without one, is std::invalid_argument.
  explicit FrameSource(SourceSpec spec);
  ~FrameSource();
  FrameSource(const FrameSource&) = delete;
  FrameSource& operator=(const FrameSource&) = delete;

  // The next frame into `net` (buffers reused); false after the last. Errors are
  // io::InputError naming the file and the line or timestep.
  bool next(ContactNetwork& net);
  // Reads past the next frame into `net` without detecting its contacts (a command that
  // wants frame k reads past the k before it); false after the last.
  bool skip(ContactNetwork& net) { return read(net); }
  // Frames returned so far.
  std::int64_t frames() const noexcept { return frames_; }

  const SourceSpec& spec() const noexcept { return spec_; }
  // The file a frame's contact-level error is about: the contact file, or the particle
  // file when the contacts are detected from it.
  const std::string& network_file() const noexcept {
    return spec_.contacts.empty() ? spec_.particles : spec_.contacts;
  }

 private:
  bool read(ContactNetwork& net);

  SourceSpec spec_;
  std::unique_ptr<DumpPairReader> dump_;
  std::unique_ptr<CsvPairReader> csv_;
  std::unique_ptr<H5mdReader> h5md_;
  std::vector<ContactNetwork> pegs2_;
  std::size_t pegs2_next_ = 0;
  std::int64_t frames_ = 0;
};

}  // namespace forcescape::dem
