// The run's journal (journal.hpp): checksummed records, each synced before the run goes on.
#include "journal.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <stdexcept>
#include <type_traits>

#include "forcescape/io/error.hpp"

namespace forcescape::pipeline::journal {

namespace {

constexpr std::uint32_t kMagic = 0x524a5346;  // "FSJR" little-endian
constexpr std::uint32_t kHeaderType = 1, kChunkType = 2;
constexpr const char* kFormat = "forcescape-journal 1";
constexpr std::size_t kRecordHead = 4 + 4 + 8 + 4;
// A record larger than this is damage, not data (a 21 MP frame's diagram is ~0.5 GB).
constexpr std::uint64_t kMaxPayload = std::uint64_t{1} << 36;

std::string errno_text(int e) { return std::strerror(e); }

// ---- encoding: native little-endian fields, lengths before sequences -------------------
class Out {
 public:
  template <class T>
  void put(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto at = s_.size();
    s_.resize(at + sizeof(T));
    std::memcpy(s_.data() + at, &v, sizeof(T));
  }
  void put_string(const std::string& v) {
    put<std::uint64_t>(v.size());
    s_.append(v);
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    const auto at = s_.size();
    s_.resize(at + v.size() * sizeof(T));
    if (!v.empty()) std::memcpy(s_.data() + at, v.data(), v.size() * sizeof(T));
  }
  std::string& bytes() { return s_; }

 private:
  std::string s_;
};

struct Damaged : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class In {
 public:
  In(const char* p, std::size_t n) : p_(p), end_(p + n) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
    return v;
  }
  std::uint64_t count(std::size_t elem) {
    const auto n = get<std::uint64_t>();
    if (elem > 0 && n > static_cast<std::uint64_t>(end_ - p_) / elem) throw Damaged("length past the record's end");
    return n;
  }
  std::string get_string() {
    const auto n = count(1);
    std::string v(p_, static_cast<std::size_t>(n));
    p_ += n;
    return v;
  }
  template <class T>
  std::vector<T> get_vector() {
    const auto n = count(sizeof(T));
    std::vector<T> v(static_cast<std::size_t>(n));
    if (n > 0) std::memcpy(v.data(), p_, static_cast<std::size_t>(n) * sizeof(T));
    p_ += n * sizeof(T);
    return v;
  }
  bool at_end() const { return p_ == end_; }

 private:
  void need(std::size_t n) const {
    if (static_cast<std::size_t>(end_ - p_) < n) throw Damaged("field past the record's end");
  }
  const char* p_;
  const char* end_;
};

std::string encode_header(const Header& h) {
  Out o;
  o.put_string(kFormat);
  o.put_string(h.forcescape_version);
  o.put_string(h.description);
  o.put<std::int64_t>(h.frames_total);
  o.put<std::int64_t>(h.chunk);
  o.put<std::uint8_t>(h.global_range ? 1 : 0);
  o.put<std::int64_t>(h.global_range ? h.global_range->first : 0);
  o.put<std::int64_t>(h.global_range ? h.global_range->second : 0);
  o.put<std::uint64_t>(h.inputs.size());
  for (const auto& i : h.inputs) {
    o.put_string(i.role);
    o.put_string(i.file);
    o.put<std::uint32_t>(i.crc);
    o.put<std::int64_t>(i.bytes);
  }
  return std::move(o.bytes());
}

Header decode_header(In& in) {
  if (in.get_string() != kFormat) throw Damaged("not a forcescape journal");
  Header h;
  h.forcescape_version = in.get_string();
  h.description = in.get_string();
  h.frames_total = in.get<std::int64_t>();
  h.chunk = in.get<std::int64_t>();
  const bool range = in.get<std::uint8_t>() != 0;
  const auto lo = in.get<std::int64_t>(), hi = in.get<std::int64_t>();
  if (range) h.global_range = std::pair{lo, hi};
  const auto n = in.count(8);
  for (std::uint64_t k = 0; k < n; ++k) {
    InputCheck c;
    c.role = in.get_string();
    c.file = in.get_string();
    c.crc = in.get<std::uint32_t>();
    c.bytes = in.get<std::int64_t>();
    h.inputs.push_back(std::move(c));
  }
  return h;
}

void put_preview(Out& o, const std::optional<Preview>& p) {
  o.put<std::uint8_t>(p ? 1 : 0);
  if (!p) return;
  o.put<std::int64_t>(p->width);
  o.put<std::int64_t>(p->height);
  o.put_vector(p->pixels);
}

std::optional<Preview> get_preview(In& in) {
  if (in.get<std::uint8_t>() == 0) return std::nullopt;
  Preview p;
  p.width = in.get<std::int64_t>();
  p.height = in.get<std::int64_t>();
  p.pixels = in.get_vector<std::uint8_t>();
  if (p.width < 0 || p.height < 0 || p.width > (std::int64_t{1} << 31) || p.height > (std::int64_t{1} << 31) ||
      static_cast<std::uint64_t>(p.width) * static_cast<std::uint64_t>(p.height) != p.pixels.size())
    throw Damaged("preview size");
  return p;
}

// ---- points, column by column, in the smallest of a few plain forms --------------------
// A diagram of an 8- or 16-bit image has integer births and deaths below 2^16, sorted by
// dim and birth; cells are pixel or contact indices below 2^32. So: dims as runs; each
// value column as runs of uint16, or uint16, or raw doubles (whichever is smallest and
// exact); cells + 1 as uint32 when they fit; the essential points by index. About 10
// bytes a point instead of 37, with no compression pass (cheap next to the engine).
enum : std::uint8_t { kF64 = 0, kU16 = 1, kU16Runs = 2, kI64 = 3, kU32 = 4 };

template <class Get>
void put_values(Out& o, std::size_t n, Get get) {
  bool small = true;
  std::size_t runs = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = get(i);
    if (!(v >= 0 && v <= 65535 && v == std::floor(v)) || std::signbit(v)) small = false;
    if (i == 0 || v != get(i - 1)) ++runs;
  }
  if (!small) {
    o.put<std::uint8_t>(kF64);
    for (std::size_t i = 0; i < n; ++i) o.put<double>(get(i));
  } else if (runs * 6 < n * 2) {
    o.put<std::uint8_t>(kU16Runs);
    o.put<std::uint64_t>(runs);
    for (std::size_t i = 0; i < n;) {
      std::size_t j = i + 1;
      while (j < n && get(j) == get(i)) ++j;
      o.put<std::uint16_t>(static_cast<std::uint16_t>(get(i)));
      o.put<std::uint32_t>(static_cast<std::uint32_t>(j - i));
      i = j;
    }
  } else {
    o.put<std::uint8_t>(kU16);
    for (std::size_t i = 0; i < n; ++i) o.put<std::uint16_t>(static_cast<std::uint16_t>(get(i)));
  }
}

template <class Set>
void get_values(In& in, std::size_t n, Set set) {
  const auto kind = in.get<std::uint8_t>();
  if (kind == kF64) {
    for (std::size_t i = 0; i < n; ++i) set(i, in.get<double>());
  } else if (kind == kU16) {
    for (std::size_t i = 0; i < n; ++i) set(i, in.get<std::uint16_t>());
  } else if (kind == kU16Runs) {
    const auto runs = in.count(6);
    std::size_t i = 0;
    for (std::uint64_t r = 0; r < runs; ++r) {
      const double v = in.get<std::uint16_t>();
      const auto len = in.get<std::uint32_t>();
      if (len > n - i) throw Damaged("a run past the diagram's end");
      for (std::uint32_t k = 0; k < len; ++k) set(i++, v);
    }
    if (i != n) throw Damaged("runs shorter than the diagram");
  } else {
    throw Damaged("value column of unknown kind");
  }
}

template <class Get>
void put_cells(Out& o, std::size_t n, Get get) {
  bool small = true;
  for (std::size_t i = 0; i < n && small; ++i) small = get(i) >= -1 && get(i) < 0xffffffffLL;
  o.put<std::uint8_t>(small ? kU32 : kI64);
  for (std::size_t i = 0; i < n; ++i) {
    if (small)
      o.put<std::uint32_t>(static_cast<std::uint32_t>(get(i) + 1));
    else
      o.put<std::int64_t>(get(i));
  }
}

template <class Set>
void get_cells(In& in, std::size_t n, Set set) {
  const auto kind = in.get<std::uint8_t>();
  if (kind != kU32 && kind != kI64) throw Damaged("cell column of unknown kind");
  for (std::size_t i = 0; i < n; ++i)
    set(i, kind == kU32 ? static_cast<std::int64_t>(in.get<std::uint32_t>()) - 1 : in.get<std::int64_t>());
}

void put_points(Out& o, const std::vector<topology::PersistencePoint>& pts) {
  const std::size_t n = pts.size();
  o.put<std::uint64_t>(n);
  std::vector<std::pair<std::int32_t, std::uint64_t>> dims;
  std::vector<std::uint32_t> essential;
  for (std::size_t i = 0; i < n; ++i) {
    if (dims.empty() || dims.back().first != pts[i].dim) dims.emplace_back(pts[i].dim, 0);
    ++dims.back().second;
    if (pts[i].essential) essential.push_back(static_cast<std::uint32_t>(i));
  }
  o.put<std::uint64_t>(dims.size());
  for (auto [dim, count] : dims) {
    o.put<std::int32_t>(dim);
    o.put<std::uint64_t>(count);
  }
  o.put_vector(essential);
  put_values(o, n, [&](std::size_t i) { return pts[i].birth; });
  put_values(o, n, [&](std::size_t i) { return pts[i].death; });
  put_cells(o, n, [&](std::size_t i) { return pts[i].birth_cell; });
  put_cells(o, n, [&](std::size_t i) { return pts[i].death_cell; });
}

std::vector<topology::PersistencePoint> get_points(In& in) {
  // At least the two uint32 cell columns are there for every point (births and deaths as
  // runs may take no bytes a point), so 8 bytes a point bounds the count.
  const auto n = in.count(4 + 4);
  std::vector<topology::PersistencePoint> pts(static_cast<std::size_t>(n));
  const auto runs = in.count(12);
  std::size_t i = 0;
  for (std::uint64_t r = 0; r < runs; ++r) {
    const auto dim = in.get<std::int32_t>();
    const auto count = in.get<std::uint64_t>();
    if (count > n - i) throw Damaged("dims past the diagram's end");
    for (std::uint64_t k = 0; k < count; ++k) pts[i++].dim = dim;
  }
  if (i != n) throw Damaged("dims shorter than the diagram");
  for (auto k : in.get_vector<std::uint32_t>()) {
    if (k >= n) throw Damaged("an essential point past the diagram's end");
    pts[k].essential = true;
  }
  get_values(in, pts.size(), [&](std::size_t k, double v) { pts[k].birth = v; });
  get_values(in, pts.size(), [&](std::size_t k, double v) { pts[k].death = v; });
  get_cells(in, pts.size(), [&](std::size_t k, std::int64_t v) { pts[k].birth_cell = v; });
  get_cells(in, pts.size(), [&](std::size_t k, std::int64_t v) { pts[k].death_cell = v; });
  return pts;
}

std::string encode_chunk(std::int64_t j0, const std::vector<const FrameResult*>& frames) {
  Out o;
  o.put<std::int64_t>(j0);
  o.put<std::uint64_t>(frames.size());
  for (const FrameResult* f : frames) {
    o.put<std::uint32_t>(f->crc);
    o.put<std::int64_t>(f->bytes);
    o.put<std::int64_t>(f->timestep);
    o.put<std::int64_t>(f->width);
    o.put<std::int64_t>(f->height);
    const auto& d = f->diagram;
    o.put<std::uint8_t>(static_cast<std::uint8_t>(d.cell_kind));
    for (auto s : d.shape) o.put<std::int64_t>(s);
    o.put<double>(d.floor);
    put_points(o, d.points);
    o.put_vector(f->measures);
    o.put_vector(f->w2);
    o.put<std::uint64_t>(f->changes.size());
    for (const auto& c : f->changes) {
      o.put_vector(c.x);
      o.put_vector(c.y);
      o.put_vector(c.cost);
      o.put<std::int64_t>(c.nx);
      o.put<std::int64_t>(c.ny);
      o.put_vector(c.raster);
      o.put_vector(c.particle);
      o.put_vector(c.particle_cost);
    }
    o.put<std::uint64_t>(f->previous.size());
    for (const auto& v : f->previous) o.put_vector(v);
    o.put<std::uint64_t>(f->cycles.size());
    for (const auto& c : f->cycles) {
      o.put<std::int32_t>(c.dim);
      o.put<std::int64_t>(c.point);
      o.put_vector(c.cells);
    }
    put_preview(o, f->raw);
    put_preview(o, f->processed);
    o.put_string(f->bad_reason);
  }
  return std::move(o.bytes());
}

std::vector<FrameResult> decode_chunk(In& in, std::int64_t& j0) {
  j0 = in.get<std::int64_t>();
  const auto n = in.count(5 * 8);
  std::vector<FrameResult> out(static_cast<std::size_t>(n));
  for (auto& f : out) {
    f.crc = in.get<std::uint32_t>();
    f.bytes = in.get<std::int64_t>();
    f.timestep = in.get<std::int64_t>();
    f.width = in.get<std::int64_t>();
    f.height = in.get<std::int64_t>();
    auto& d = f.diagram;
    const auto kind = in.get<std::uint8_t>();
    if (kind > static_cast<std::uint8_t>(topology::CellKind::graph_edge)) throw Damaged("cell kind");
    d.cell_kind = static_cast<topology::CellKind>(kind);
    for (auto& s : d.shape) s = in.get<std::int64_t>();
    d.floor = in.get<double>();
    d.points = get_points(in);
    f.measures = in.get_vector<double>();
    f.w2 = in.get_vector<double>();
    const auto nc = in.count(8 * 6);
    f.changes.resize(static_cast<std::size_t>(nc));
    for (auto& c : f.changes) {
      c.x = in.get_vector<std::int64_t>();
      c.y = in.get_vector<std::int64_t>();
      c.cost = in.get_vector<double>();
      c.nx = in.get<std::int64_t>();
      c.ny = in.get<std::int64_t>();
      c.raster = in.get_vector<double>();
      c.particle = in.get_vector<std::int64_t>();
      c.particle_cost = in.get_vector<double>();
      if (c.particle.size() != c.particle_cost.size()) throw Damaged("a change map's particle columns do not match");
      if (c.x.size() != c.cost.size() || c.y.size() != c.cost.size() || c.nx < 0 || c.ny < 0 ||
          c.nx > (std::int64_t{1} << 31) || c.ny > (std::int64_t{1} << 31) ||
          static_cast<std::uint64_t>(c.nx) * static_cast<std::uint64_t>(c.ny) != c.raster.size())
        throw Damaged("a change map whose columns do not match");
    }
    f.previous.resize(static_cast<std::size_t>(in.count(8)));
    for (auto& v : f.previous) v = in.get_vector<std::int64_t>();
    f.cycles.resize(static_cast<std::size_t>(in.count(4 + 8 + 8)));
    for (auto& c : f.cycles) {
      c.dim = in.get<std::int32_t>();
      c.point = in.get<std::int64_t>();
      c.cells = in.get_vector<std::int64_t>();
      if (c.dim < 0 || c.dim > 1 || c.point < 0 || c.point >= static_cast<std::int64_t>(d.count(c.dim)))
        throw Damaged("a cycle of a point the frame does not have");
    }
    f.raw = get_preview(in);
    f.processed = get_preview(in);
    f.bad_reason = in.get_string();
    if (!f.bad_reason.empty() && (!d.points.empty() || !f.cycles.empty()))
      throw Damaged("a skipped frame with points");
  }
  if (!in.at_end()) throw Damaged("bytes after the last frame");
  return out;
}

std::string frame_record(std::uint32_t type, const std::string& payload) {
  std::string r(kRecordHead, '\0');
  const std::uint64_t size = payload.size();
  std::memcpy(r.data(), &kMagic, 4);
  std::memcpy(r.data() + 4, &type, 4);
  std::memcpy(r.data() + 8, &size, 8);
  std::uint32_t c = crc32_of(r.data() + 4, 12, 0);
  c = crc32_of(payload.data(), payload.size(), c);
  std::memcpy(r.data() + 16, &c, 4);
  r += payload;
  return r;
}

// Writes all of data at the end of fd, with a crash point halfway (a torn record).
int write_all(int fd, const std::string& data) {
  std::size_t done = 0;
  const std::size_t half = data.size() / 2;
  while (done < data.size()) {
    std::size_t n = data.size() - done;
    if (done < half) n = half - done;
    const ssize_t w = ::write(fd, data.data() + done, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    done += static_cast<std::size_t>(w);
    if (done == half) crash_point("journal: half a record written");
  }
  return 0;
}

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw io::InputError::at(path, what);
}

// Reads one record at the file's position: nullopt at a clean end of file; throws Damaged.
struct Record {
  std::uint32_t type = 0;
  std::string payload;
};
std::optional<Record> read_record(std::FILE* f) {
  unsigned char head[kRecordHead];
  const std::size_t got = std::fread(head, 1, kRecordHead, f);
  if (got == 0 && std::feof(f)) return std::nullopt;
  if (got < kRecordHead) throw Damaged("a record cut off in its first bytes");
  std::uint32_t magic = 0, type = 0, crc = 0;
  std::uint64_t size = 0;
  std::memcpy(&magic, head, 4);
  std::memcpy(&type, head + 4, 4);
  std::memcpy(&size, head + 8, 8);
  std::memcpy(&crc, head + 16, 4);
  if (magic != kMagic) throw Damaged("no record starts here");
  if (size > kMaxPayload) throw Damaged("a record claims " + std::to_string(size) + " bytes");
  // Never allocate for bytes the file does not have (a damaged length).
  const long here = std::ftell(f);
  if (here >= 0 && std::fseek(f, 0, SEEK_END) == 0) {
    const long end = std::ftell(f);
    std::fseek(f, here, SEEK_SET);
    if (end >= here && size > static_cast<std::uint64_t>(end - here))
      throw Damaged("a record cut off (" + std::to_string(size) + " bytes declared, " +
                    std::to_string(end - here) + " in the file)");
  }
  Record r;
  r.type = type;
  r.payload.resize(static_cast<std::size_t>(size));
  if (size > 0 && std::fread(r.payload.data(), 1, r.payload.size(), f) != r.payload.size())
    throw Damaged("a record cut off (" + std::to_string(size) + " bytes declared)");
  std::uint32_t c = crc32_of(head + 4, 12, 0);
  c = crc32_of(r.payload.data(), r.payload.size(), c);
  if (c != crc) throw Damaged("a record's checksum differs (damaged on disk)");
  return r;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

std::uint32_t crc32_of(const void* data, std::size_t n, std::uint32_t c) {
  const auto* p = static_cast<const unsigned char*>(data);
  while (n > 0) {  // zlib takes uInt lengths
    const auto k = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    c = static_cast<std::uint32_t>(crc32(c, p, k));
    p += k;
    n -= k;
  }
  return c;
}

void crash_point(const char* where) {
  static const long target = [] {
    const char* v = std::getenv("FORCESCAPE_CRASH_POINT");
    if (!v) return 0L;
    if (std::strcmp(v, "list") == 0) return -1L;
    return std::strtol(v, nullptr, 10);
  }();
  if (target == 0) return;
  static std::atomic<long> passed{0};
  const long k = ++passed;
  if (target < 0) {
    std::fprintf(stderr, "crash point %ld: %s\n", k, where);
    return;
  }
  if (k == target) ::raise(SIGKILL);
}

void sync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  if (fd < 0) fail(path, "cannot open to sync: " + errno_text(errno));
  const int r = directory ? ::fsync(fd) : ::fdatasync(fd);
  const int e = errno;
  ::close(fd);
  // Some file systems cannot sync a folder (EINVAL); the rename itself is then all there is.
  if (r != 0 && !(directory && (e == EINVAL || e == EROFS))) fail(path, "cannot sync to disk: " + errno_text(e));
}

Writer Writer::create(const std::string& path, const Header& h) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(tmp, "cannot create the run's journal: " + errno_text(errno));
  const std::string rec = frame_record(kHeaderType, encode_header(h));
  int e = write_all(fd, rec);
  if (e == 0 && ::fdatasync(fd) != 0) e = errno;
  if (e != 0) {
    ::close(fd);
    ::unlink(tmp.c_str());
    fail(tmp, "cannot write the run's journal: " + errno_text(e));
  }
  crash_point("journal: header written aside");
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    e = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    fail(path, "cannot create the run's journal: " + errno_text(e));
  }
  const auto dir = std::filesystem::path(path).parent_path();
  sync_path(dir.empty() ? "." : dir.string(), true);
  crash_point("journal: created");
  return Writer(path, fd, rec.size());
}

Writer Writer::reopen(const std::string& path, std::uint64_t valid_bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) fail(path, "cannot open the run's journal: " + errno_text(errno));
  struct stat st {};
  if (::fstat(fd, &st) == 0 && static_cast<std::uint64_t>(st.st_size) != valid_bytes) {
    if (::ftruncate(fd, static_cast<off_t>(valid_bytes)) != 0 || ::fdatasync(fd) != 0) {
      const int e = errno;
      ::close(fd);
      fail(path, "cannot cut the journal's damaged tail: " + errno_text(e));
    }
  }
  if (::lseek(fd, static_cast<off_t>(valid_bytes), SEEK_SET) < 0) {
    const int e = errno;
    ::close(fd);
    fail(path, "cannot seek in the journal: " + errno_text(e));
  }
  return Writer(path, fd, valid_bytes);
}

Writer::Writer(Writer&& o) noexcept
    : path_(std::move(o.path_)), fd_(std::exchange(o.fd_, -1)), size_(o.size_) {}
Writer& Writer::operator=(Writer&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(o.path_);
    fd_ = std::exchange(o.fd_, -1);
    size_ = o.size_;
  }
  return *this;
}
Writer::~Writer() {
  if (fd_ >= 0) ::close(fd_);
}

void Writer::append(std::int64_t j0, const std::vector<const FrameResult*>& frames) {
  if (frames.empty()) return;
  const std::string rec = frame_record(kChunkType, encode_chunk(j0, frames));
  crash_point("journal: before a record");
  int e = write_all(fd_, rec);
  if (e == 0 && ::fdatasync(fd_) != 0) e = errno;
  if (e != 0) {
    // Cut the torn record off, so the journal ends with its last complete one.
    if (::ftruncate(fd_, static_cast<off_t>(size_)) == 0) ::lseek(fd_, static_cast<off_t>(size_), SEEK_SET);
    fail(path_, "cannot write frames " + std::to_string(j0) + ".." +
                    std::to_string(j0 + static_cast<std::int64_t>(frames.size()) - 1) +
                    " to the run's journal: " + errno_text(e));
  }
  size_ += rec.size();
  crash_point("journal: record synced");
}

void Writer::close() {
  if (fd_ < 0) return;
  const int r = ::close(std::exchange(fd_, -1));
  if (r != 0) fail(path_, "cannot close the run's journal: " + errno_text(errno));
}

std::optional<Header> read_header(const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) return std::nullopt;
  try {
    auto r = read_record(f.get());
    if (!r || r->type != kHeaderType) return std::nullopt;
    In in(r->payload.data(), r->payload.size());
    return decode_header(in);
  } catch (const Damaged&) {
    return std::nullopt;
  }
}

Replayed replay(const std::string& path,
                const std::function<void(std::int64_t, std::vector<FrameResult>&)>& on_chunk,
                std::int64_t first_frame) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) fail(path, "cannot open the run's journal: " + errno_text(errno));
  Replayed out;
  try {
    auto h = read_record(f.get());
    if (!h || h->type != kHeaderType) throw Damaged("no header");
    out.valid_bytes = kRecordHead + h->payload.size();
  } catch (const Damaged& d) {
    fail(path, std::string("the journal's header is damaged: ") + d.what());
  }
  while (true) {
    std::vector<FrameResult> frames;
    std::int64_t j0 = 0;
    std::uint64_t size = 0;
    try {
      auto r = read_record(f.get());
      if (!r) break;
      if (r->type != kChunkType) throw Damaged("a record of unknown type " + std::to_string(r->type));
      In in(r->payload.data(), r->payload.size());
      frames = decode_chunk(in, j0);
      if (j0 != first_frame + out.frames)
        throw Damaged("a record for frame " + std::to_string(j0) + " where frame " +
                      std::to_string(first_frame + out.frames) + " was next");
      size = kRecordHead + r->payload.size();
    } catch (const Damaged& d) {
      out.damage = d.what();
      break;
    }
    const auto n = static_cast<std::int64_t>(frames.size());
    on_chunk(j0, frames);
    out.frames += n;
    out.valid_bytes += size;
  }
  return out;
}

}  // namespace forcescape::pipeline::journal
