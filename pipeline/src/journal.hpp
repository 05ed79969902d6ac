// The run's journal: the one record of computed frames that a crash cannot damage
// unnoticed (docs/store.md, "Crash safety").
//
// A run appends every chunk of computed frames to STORE.journal as one record, and the
// record is on disk (write + fdatasync) before the run goes on. A record is
//   u32 magic "FSJR" | u32 type | u64 payload bytes | u32 CRC-32 of type, size, payload |
//   payload
// so a record cut off by a kill, torn by a power cut or damaged on disk is recognised
// (short, or its checksum differs) and it and everything after it are dropped: those
// frames are recomputed, never read back wrong. The first record (the header) names the
// run: description text, forcescape version, frame count and the checksums of its
// inputs; the journal file appears under its name only once the header is on disk
// (written aside, synced, renamed), so a journal with a damaged header was never used.
//
// The HDF5 store is derived from the journal: resuming replays the journal's records
// into a new HDF5 file, chunk by chunk, through the same calls an uninterrupted run
// makes, so the resumed file is byte-identical to an uninterrupted run's.
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "forcescape/topology/diagram.hpp"

namespace forcescape::pipeline::journal {

struct Preview {  // an 8-bit frame for the report
  std::int64_t width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
};

// Where W_q to the earlier frame lies. Images: the sparse map by pixel (x, y) and its
// block raster. DEM: by contact, as particle pairs (x = u < y = v), and by particle.
struct ChangeMap {
  std::vector<std::int64_t> x, y;
  std::vector<double> cost;
  std::int64_t nx = 0, ny = 0;
  std::vector<double> raster;  // nx * ny block sums (NaN where there is no earlier frame)
  std::vector<std::int64_t> particle;  // DEM: particle ids, ascending
  std::vector<double> particle_cost;
};

// [compute] cycles: one class's representative cycle (docs/representatives.md). point:
// its index among the frame's dim-`dim` points; cells, flat: images dim 0 (x, y, length)
// runs of the cluster's pixels along x, dim 1 (x, y, axis) edges of the cycle along x (0)
// or y (1); graphs (u, v) pairs (a contact; v = -1: a particle).
struct Cycle {
  std::int32_t dim = 0;
  std::int64_t point = 0;
  std::vector<std::int64_t> cells;
};

// What the store keeps of one computed frame.
struct FrameResult {
  std::uint32_t crc = 0;           // images: CRC-32 of the frame file
  std::int64_t bytes = 0;          // images: file size
  std::int64_t timestep = 0;       // dem: the frame's timestep
  std::int64_t width = 0, height = 0;  // images: size of the filtration
  topology::Diagram diagram;       // the stored dims only
  std::vector<double> measures;    // frame_measure_names() order
  std::vector<double> w2;          // one per plan.w2_dims
  std::vector<ChangeMap> changes;  // one per plan.w2_dims with change maps, else none
  // [compute] tracks: per plan.w2_dims, each dim-D point's matched point in the frame
  // before (its index among that frame's dim-D points; -1: the diagonal, or frame 0).
  std::vector<std::vector<std::int64_t>> previous;
  std::vector<Cycle> cycles;  // [compute] cycles: by dim, then point
  std::optional<Preview> raw, processed;  // the report's preview frame only
  // frames.skip_bad: why the frame was skipped (one line); empty: a computed frame. A
  // skipped frame has no points, NaN measures and distances, empty change maps (nx = ny = 0).
  std::string bad_reason;
};

struct InputCheck {  // an input file as it was when the run started
  std::string role;  // "signal force", "atoms", ...
  std::string file;
  std::uint32_t crc = 0;
  std::int64_t bytes = 0;
};

struct Header {
  std::string forcescape_version;
  std::string description;          // the run description text, byte for byte
  std::int64_t frames_total = 0;
  std::int64_t chunk = 0;
  std::optional<std::pair<std::int64_t, std::int64_t>> global_range;  // images, rescale = global
  std::vector<InputCheck> inputs;
};

// Appends records; every append is on disk when it returns.
class Writer {
 public:
  // A new journal at path (replacing any), holding only the header.
  static Writer create(const std::string& path, const Header& h);
  // Continues an existing journal whose first valid_bytes are its good records (the rest,
  // a damaged tail, is cut off).
  static Writer reopen(const std::string& path, std::uint64_t valid_bytes);
  Writer(Writer&&) noexcept;
  Writer& operator=(Writer&&) noexcept;
  ~Writer();

  // Frames j0 .. j0 + frames.size() - 1 of the selection. Throws io::InputError naming
  // the journal and the reason (e.g. no space left) after cutting the file back to its
  // last complete record.
  void append(std::int64_t j0, const std::vector<const FrameResult*>& frames);
  const std::string& path() const { return path_; }
  void close();  // checked; the destructor closes unchecked

 private:
  Writer(std::string path, int fd, std::uint64_t size) : path_(std::move(path)), fd_(fd), size_(size) {}
  std::string path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;  // bytes of complete records
};

// The header, or nullopt when the file is missing, short or not a journal.
std::optional<Header> read_header(const std::string& path);

struct Replayed {
  std::int64_t frames = 0;        // frames in the good records
  std::uint64_t valid_bytes = 0;  // length of header + good records
  std::string damage;             // empty, or why reading stopped before the end
};

// Reads every good record after the header in order, giving each chunk's frames to
// on_chunk(j0, frames); stops at the first record that is short, damaged, or does not
// continue the frames before it. The first record must start at first_frame (an MPI rank's
// journal holds its block of frames, docs/scaling.md).
Replayed replay(const std::string& path,
                const std::function<void(std::int64_t j0, std::vector<FrameResult>& frames)>& on_chunk,
                std::int64_t first_frame = 0);

// Test hook (docs/store.md): with FORCESCAPE_CRASH_POINT=N in the environment the
// process kills itself (SIGKILL, as kill -9) at the N-th crash point it passes; points
// are placed between every two writes a run makes to its journal and store, and inside
// a record's write. FORCESCAPE_CRASH_POINT=list prints each point's name on stderr.
void crash_point(const char* where);

// CRC-32 (zlib's, = Python's zlib.crc32) of n bytes, continuing from `seed`: the one
// checksum of the run (journal records, frame and input files).
std::uint32_t crc32_of(const void* data, std::size_t n, std::uint32_t seed = 0);

// fsync of a file or folder by path; throws io::InputError naming it.
void sync_path(const std::string& path, bool directory);

}  // namespace forcescape::pipeline::journal
