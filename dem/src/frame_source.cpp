#include "forcescape/dem/frame_source.hpp"

#include <stdexcept>
#include <utility>

#include "forcescape/dem/pegs2_import.hpp"
#include "forcescape/io/error.hpp"

namespace forcescape::dem {

FrameSource::FrameSource(SourceSpec spec) : spec_(std::move(spec)) {
  if (spec_.detect && !spec_.contacts.empty())
    throw std::invalid_argument("contact detection replaces the contact file; give one of them");
  if (spec_.kind == SourceKind::h5md && !spec_.contacts.empty())
    throw std::invalid_argument("an H5MD file holds its contacts: no contact file");
  if (!spec_.detect && spec_.contacts.empty() && spec_.kind != SourceKind::h5md)
    throw std::invalid_argument("no contact file (and no contact detection)");
  switch (spec_.kind) {
    case SourceKind::dump:
      dump_ = std::make_unique<DumpPairReader>(spec_.particles, spec_.contacts, spec_.columns, spec_.import);
      break;
    case SourceKind::csv: {
      if (spec_.contacts.empty()) throw std::invalid_argument("a CSV source needs a contact table");
      CsvOptions o = spec_.csv;
      o.import = spec_.import;
      csv_ = std::make_unique<CsvPairReader>(spec_.particles, spec_.contacts, spec_.columns, std::move(o));
      break;
    }
    case SourceKind::pegs2:
      if (spec_.detect) throw std::invalid_argument("PeGS2 solutions carry their contacts: no detection");
      pegs2_ = read_pegs2(spec_.particles, spec_.contacts);
      break;
    case SourceKind::h5md:
      h5md_ = std::make_unique<H5mdReader>(spec_.particles, spec_.h5md, !spec_.detect, spec_.columns, spec_.import);
      break;
  }
}

FrameSource::~FrameSource() = default;

bool FrameSource::read(ContactNetwork& net) {
  bool have = false;
  switch (spec_.kind) {
    case SourceKind::dump: have = dump_->next(net); break;
    case SourceKind::csv: have = csv_->next(net); break;
    case SourceKind::h5md: have = h5md_->next(net); break;
    case SourceKind::pegs2:
      if (pegs2_next_ < pegs2_.size()) {
        net = std::move(pegs2_[pegs2_next_++]);
        have = true;
      }
      break;
  }
  if (have) ++frames_;
  return have;
}

bool FrameSource::next(ContactNetwork& net) {
  if (!read(net)) return false;
  if (spec_.detect) {
    try {
      detect_contacts(net, *spec_.detect);
    } catch (const std::invalid_argument& e) {
      throw io::InputError::at(spec_.particles, "timestep " + std::to_string(net.timestep) + ": " + e.what());
    }
  }
  return true;
}

}  // namespace forcescape::dem
