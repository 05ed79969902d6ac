// Generic CSV particles + contacts -> ContactNetwork (see csv_import.hpp). Each CSV
// frame becomes a DumpFrame (columns renamed to the standard names), so the network is
// built by exactly the code that builds it from LAMMPS/LIGGGHTS dumps.
#include "forcescape/dem/csv_import.hpp"

#include <charconv>
#include <cmath>

#include "forcescape/common/cancel.hpp"
#include "forcescape/io/csv.hpp"
#include "forcescape/io/error.hpp"
#include "line_source.hpp"

namespace forcescape::dem {

class CsvFrameReader {
 public:
  CsvFrameReader(std::string path, const std::vector<std::pair<std::string, std::string>>& rename,
                 const std::string& frame_column, DumpKind kind)
      : path_(std::move(path)), src_(path_), kind_(kind) {
    std::string_view line;
    do {
      if (!src_.next(line)) throw io::InputError::at(path_, "empty file (no header line)");
    } while (line.find_first_not_of(" \t\r") == std::string_view::npos);
    io::split_csv_line(line, fields_);
    for (auto f : fields_) {
      std::string name(f);
      for (const auto& [standard, header] : rename)
        if (name == header) name = standard;
      columns_.push_back(name);
    }
    for (std::size_t k = 0; k < columns_.size(); ++k)
      if (columns_[k] == frame_column) frame_col_ = static_cast<int>(k);
    have_pending_ = read_row();
  }

  bool next(DumpFrame& f) {
    if (!have_pending_) return false;
    f.kind = kind_;
    f.columns = columns_;
    f.timestep = frame_col_ >= 0 ? frame_of(row_) : 0;
    // A frame's rows are contiguous and frame numbers increase: a number seen before
    // (rows of frame 0 again after frame 5) would make two frames of one.
    if (frames_read_ > 0 && f.timestep <= last_frame_)
      throw io::InputError::at(path_, pending_line_,
                               "frame " + std::to_string(f.timestep) + " after frame " + std::to_string(last_frame_) +
                                   " (which began at line " + std::to_string(last_frame_line_) +
                                   "): the rows of a frame must be contiguous and frame numbers strictly increasing");
    last_frame_ = f.timestep;
    last_frame_line_ = pending_line_;
    ++frames_read_;
    f.header_line = f.first_row_line = pending_line_;
    f.rows = 0;
    f.values.clear();
    const std::int64_t ts = f.timestep;
    while (have_pending_ && (frame_col_ < 0 || frame_of(row_) == ts)) {
      if ((f.rows & 4095) == 4095) common::poll_cancel();  // ~0.2-0.5 ms of rows between polls
      f.values.insert(f.values.end(), row_.begin(), row_.end());
      ++f.rows;
      have_pending_ = read_row();
    }
    return true;
  }
  const std::string& path() const { return path_; }

 private:
  std::int64_t frame_of(const std::vector<double>& r) const {
    const double v = r[static_cast<std::size_t>(frame_col_)];
    if (v != std::floor(v)) throw io::InputError::at(path_, pending_line_, "frame value is not an integer");
    // Casting a double outside the int64 range is undefined behaviour (as F4, F10).
    if (!(std::fabs(v) < 9.0e18)) throw io::InputError::at(path_, pending_line_, "frame value out of range");
    return static_cast<std::int64_t>(v);
  }
  // "frame 5: " when the row's frame column reads as an integer (issue 14.5: a bad row
  // named its line only), else "".
  std::string frame_prefix() const {
    if (frame_col_ < 0 || static_cast<std::size_t>(frame_col_) >= fields_.size()) return "";
    const auto v = io::parse_double(fields_[static_cast<std::size_t>(frame_col_)]);
    if (!v || *v != std::floor(*v) || !(std::fabs(*v) < 9.0e18)) return "";
    return "frame " + std::to_string(static_cast<std::int64_t>(*v)) + ": ";
  }
  bool read_row() {
    std::string_view line;
    for (;;) {
      if (!src_.next(line)) return false;
      if (line.find_first_not_of(" \t\r") != std::string_view::npos) break;
    }
    pending_line_ = src_.line_no();
    io::split_csv_line(line, fields_);
    if (fields_.size() != columns_.size())
      throw io::InputError::at(path_, pending_line_,
                               frame_prefix() + "row has " + std::to_string(fields_.size()) +
                                   " fields, the header names " + std::to_string(columns_.size()));
    row_.resize(columns_.size());
    for (std::size_t k = 0; k < fields_.size(); ++k) {
      auto v = io::parse_double(fields_[k]);
      if (!v)
        throw io::InputError::at(path_, pending_line_, frame_prefix() + "column '" + columns_[k] + "': " +
                                                           io::quote(fields_[k]) + " " + io::number_problem(fields_[k]));
      row_[k] = *v;
    }
    return true;
  }

  std::string path_;
  LineSource src_;
  DumpKind kind_;
  std::vector<std::string> columns_;
  std::vector<std::string_view> fields_;
  std::vector<double> row_;
  int frame_col_ = -1;
  bool have_pending_ = false;
  std::int64_t pending_line_ = 0;
  std::int64_t frames_read_ = 0, last_frame_ = 0, last_frame_line_ = 0;
};

CsvPairReader::CsvPairReader(std::string particles, std::string contacts, ColumnMap map, CsvOptions opt)
    : map_(std::move(map)), opt_(std::move(opt)) {
  particles_ = std::make_unique<CsvFrameReader>(std::move(particles), opt_.particle_names, opt_.frame_column,
                                                DumpKind::atoms);
  if (!contacts.empty())
    contacts_ = std::make_unique<CsvFrameReader>(std::move(contacts), std::vector<std::pair<std::string, std::string>>{},
                                                 opt_.frame_column, DumpKind::local);
}
CsvPairReader::~CsvPairReader() = default;

bool CsvPairReader::next(ContactNetwork& net) {
  const bool ga = particles_->next(fa_);
  const bool gc = contacts_ && contacts_->next(fc_);
  if (!ga && !gc) return false;
  if (contacts_ && ga != gc)
    throw io::InputError::at(ga ? particles_->path() : contacts_->path(),
                             "timestep " + std::to_string(ga ? fa_.timestep : fc_.timestep) +
                                 ": no matching frame in " + (ga ? contacts_->path() : particles_->path()));
  if (!ga) return false;
  if (contacts_ && fa_.timestep != fc_.timestep)
    throw io::InputError::at(contacts_->path(), "timestep " + std::to_string(fc_.timestep) +
                                                    ": mismatched timesteps: frame " + std::to_string(frames_) +
                                                    " of " + particles_->path() + " is timestep " +
                                                    std::to_string(fa_.timestep));
  if (opt_.box) {
    fa_.box = *opt_.box;
  } else {
    // Bounding box of the particles (centre +- radius), not periodic.
    const int r = fa_.find("radius"), d = fa_.find("diameter");
    const int xs[3] = {fa_.find("x"), fa_.find("y"), fa_.find("z")};
    Box b;
    for (int k = 0; k < 3; ++k) b.lo[k] = INFINITY, b.hi[k] = -INFINITY;
    for (std::size_t row = 0; row < fa_.rows; ++row) {
      const double rad = r >= 0 ? fa_.at(row, static_cast<std::size_t>(r))
                                : (d >= 0 ? 0.5 * fa_.at(row, static_cast<std::size_t>(d)) : 0.0);
      for (int k = 0; k < 3; ++k) {
        const double x = xs[k] >= 0 ? fa_.at(row, static_cast<std::size_t>(xs[k])) : 0.0;
        b.lo[k] = std::min(b.lo[k], x - rad);
        b.hi[k] = std::max(b.hi[k], x + rad);
      }
    }
    if (fa_.rows == 0) b = Box{};
    fa_.box = b;
  }
  fc_.box = fa_.box;
  build_network(fa_, particles_->path(), contacts_ ? &fc_ : nullptr, contacts_ ? contacts_->path() : std::string(),
                map_, opt_.import, net);
  ++frames_;
  return true;
}

}  // namespace forcescape::dem
