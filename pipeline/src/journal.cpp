// The run's journal (journal.hpp): checksummed records, each synced before the run goes on.
#include "journal.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <cerrno>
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

std::uint32_t crc_of(const void* data, std::size_t n, std::uint32_t c) {
  const auto* p = static_cast<const unsigned char*>(data);
  while (n > 0) {  // zlib takes uInt lengths
    const auto k = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    c = static_cast<std::uint32_t>(crc32(c, p, k));
    p += k;
    n -= k;
  }
  return c;
}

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
  if (p.width < 0 || p.height < 0 || static_cast<std::uint64_t>(p.width) * static_cast<std::uint64_t>(p.height) != p.pixels.size())
    throw Damaged("preview size");
  return p;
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
    o.put<std::uint64_t>(d.points.size());
    for (const auto& p : d.points) {  // field by field: no padding bytes on disk
      o.put<double>(p.birth);
      o.put<double>(p.death);
      o.put<std::int64_t>(p.birth_cell);
      o.put<std::int64_t>(p.death_cell);
      o.put<std::int32_t>(p.dim);
      o.put<std::uint8_t>(p.essential ? 1 : 0);
    }
    o.put_vector(f->measures);
    o.put_vector(f->w2);
    put_preview(o, f->raw);
    put_preview(o, f->processed);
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
    const auto np = in.count(8 + 8 + 8 + 8 + 4 + 1);
    d.points.resize(static_cast<std::size_t>(np));
    for (auto& p : d.points) {
      p.birth = in.get<double>();
      p.death = in.get<double>();
      p.birth_cell = in.get<std::int64_t>();
      p.death_cell = in.get<std::int64_t>();
      p.dim = in.get<std::int32_t>();
      p.essential = in.get<std::uint8_t>() != 0;
    }
    f.measures = in.get_vector<double>();
    f.w2 = in.get_vector<double>();
    f.raw = get_preview(in);
    f.processed = get_preview(in);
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
  std::uint32_t c = crc_of(r.data() + 4, 12, 0);
  c = crc_of(payload.data(), payload.size(), c);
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
  Record r;
  r.type = type;
  r.payload.resize(static_cast<std::size_t>(size));
  if (size > 0 && std::fread(r.payload.data(), 1, r.payload.size(), f) != r.payload.size())
    throw Damaged("a record cut off (" + std::to_string(size) + " bytes declared)");
  std::uint32_t c = crc_of(head + 4, 12, 0);
  c = crc_of(r.payload.data(), r.payload.size(), c);
  if (c != crc) throw Damaged("a record's checksum differs (damaged on disk)");
  return r;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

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
                const std::function<void(std::int64_t, std::vector<FrameResult>&)>& on_chunk) {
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
      if (j0 != out.frames) throw Damaged("a record for frame " + std::to_string(j0) + " where frame " +
                                          std::to_string(out.frames) + " was next");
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
