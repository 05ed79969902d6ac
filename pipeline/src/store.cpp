// Store over the HDF5 C API. Every HDF5 handle is owned by a small RAII wrapper; HDF5's
// own error printing is switched off and failures become exceptions naming the store
// and the object.
#include "forcescape/pipeline/store.hpp"

#include <hdf5.h>
#ifdef FORCESCAPE_MPI
#include <mpi.h>
#endif

#include <algorithm>
#include <cerrno>
#include <map>
#include <set>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "forcescape/common/hdf5_number_type.hpp"
#include "forcescape/io/error.hpp"
#include "journal.hpp"

namespace forcescape::pipeline {

namespace {

class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), close_(o.close_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      close_ = o.close_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = H5I_INVALID_HID;
  }
  void release() { id_ = H5I_INVALID_HID; }  // the caller closes it

 private:
  hid_t id_ = H5I_INVALID_HID;
  herr_t (*close_)(hid_t) = nullptr;
};

struct Silence {  // switch off HDF5's stderr error stack printing once
  Silence() {
    // No library shutdown at exit: after a failed write (a full disk) HDF5 1.10's atexit
    // handler retries closing the damaged file and crashes (SIGSEGV). Every store is
    // closed by its owner; the journal, not the HDF5 file, is what a resume trusts.
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
};
const Silence silence_once;

template <class T>
struct TypeOf;
template <>
struct TypeOf<double> {
  static hid_t mem() { return H5T_NATIVE_DOUBLE; }
  static hid_t file() { return H5T_IEEE_F64LE; }
};
template <>
struct TypeOf<std::int64_t> {
  static hid_t mem() { return H5T_NATIVE_INT64; }
  static hid_t file() { return H5T_STD_I64LE; }
};
template <>
struct TypeOf<std::uint32_t> {
  static hid_t mem() { return H5T_NATIVE_UINT32; }
  static hid_t file() { return H5T_STD_U32LE; }
};
template <>
struct TypeOf<std::uint8_t> {
  static hid_t mem() { return H5T_NATIVE_UINT8; }
  static hid_t file() { return H5T_STD_U8LE; }
};

// Strings are fixed-length (null-padded UTF-8), never variable-length: a variable-length
// string lives in HDF5's global heap, and libhdf5 1.10.8 reads a damaged global-heap
// object out of bounds (fuzz finding S2, docs/fuzzing.md); parallel HDF5 cannot write
// variable-length data at all. Store format_version 2 on.
Handle string_type(std::size_t width) {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), std::max<std::size_t>(width, 1));
  H5Tset_strpad(t.get(), H5T_STR_NULLPAD);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

// Bounds what one string read may allocate (a damaged type or dataspace can claim any size).
constexpr std::uint64_t kMaxStringBytes = std::uint64_t{1} << 30;

// n strings of `width` bytes each, null padding removed.
std::vector<std::string> split_fixed(const std::vector<char>& buf, std::size_t width, std::size_t n) {
  std::vector<std::string> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const char* b = buf.data() + i * width;
    std::size_t len = 0;
    while (len < width && b[len] != '\0') ++len;
    out.emplace_back(b, len);
  }
  return out;
}

std::size_t longest(const std::vector<std::string>& v) {
  std::size_t w = 1;
  for (const auto& x : v) w = std::max(w, x.size());
  return w;
}

// The strings packed for a fixed-length write of `width` bytes each.
std::vector<char> pack_fixed(const std::vector<std::string>& v, std::size_t width) {
  std::vector<char> buf(v.size() * width, '\0');
  for (std::size_t i = 0; i < v.size(); ++i) std::memcpy(buf.data() + i * width, v[i].data(), v[i].size());
  return buf;
}

std::string parent_of(const std::string& p) {
  auto k = p.find_last_of('/');
  if (k == std::string::npos || k == 0) return "/";
  return p.substr(0, k);
}

}  // namespace

struct Store::Impl {
  std::string path;
  Handle file;
  // Set by the first failure: HDF5 1.10 can crash (SIGSEGV) closing a file whose writes
  // failed (a full disk), so such a file is left to the process's end, never closed. A
  // store being written is only ever derived from the run's journal, so nothing is lost.
  mutable bool broken = false;
  bool writable = false;
  // Parallel HDF5 (Mode::create_parallel): every rank makes every call; data goes in only
  // from the rank that owns it (owner), through collective transfers.
  bool parallel = false;
  bool owner = true;
  Handle dxpl;
  // Parallel appends are gathered and written in few collective rounds (each collective
  // write of a filtered dataset is several rounds of messages: one per append and chunk
  // made the store phase 15-300x slower than the serial run's). Every rank appends the
  // same rows (the same replay), so the pending row counts, and with them the rows'
  // places, are the same on every rank; only the owner's bytes are kept.
  struct Pending {
    hsize_t base = 0;  // the dataset's rows at the first append since the last commit
    hsize_t rows = 0;  // appended since the last commit, by every rank alike
    std::vector<std::pair<hsize_t, hsize_t>> mine;  // (first row, rows) owned by this rank
    std::vector<char> bytes;                         // their values, in that order
    Handle mtype;                                    // the memory type of the values
    std::size_t width = 0;                           // bytes a row
  };
  std::map<std::string, Pending> pending;
  std::uint64_t pending_rows = 0;
  struct PendingAttr {
    Handle type, mtype;
    std::vector<char> bytes;
  };
  std::map<std::pair<std::string, std::string>, PendingAttr> pending_attrs;
  hid_t xfer() const { return parallel ? dxpl.get() : H5P_DEFAULT; }
  // A rank that does not own the data takes part in the collective write with nothing.
  void unless_owner(hid_t fspace, hid_t mspace) const {
    if (!parallel || owner) return;
    H5Sselect_none(fspace);
    H5Sselect_none(mspace);
  }
  ~Impl() {
    if (broken) file.release();
  }

  [[noreturn]] void fail(const std::string& object, const std::string& what) const {
    // HDF5's own messages are off; the system's reason for a failed write is kept.
    const int e = errno;
    broken = writable;
    const bool io = e == ENOSPC || e == EFBIG || e == EDQUOT || e == EIO || e == EROFS || e == EACCES;
    throw std::runtime_error(path + ": " + object + ": " + what + (io ? std::string(": ") + std::strerror(e) : ""));
  }
  void check(herr_t r, const std::string& object, const char* what) const {
    if (r < 0) fail(object, what);
  }
  bool exists(const std::string& object) const {
    if (object == "/" || object.empty()) return true;
    // Check each prefix: H5Lexists fails on a missing intermediate group.
    std::size_t pos = 1;
    while (true) {
      std::size_t k = object.find('/', pos);
      std::string prefix = object.substr(0, k);
      if (H5Lexists(file.get(), prefix.c_str(), H5P_DEFAULT) <= 0) return false;
      if (k == std::string::npos) return true;
      pos = k + 1;
    }
  }
  // Each missing level is created here (not as an HDF5 "intermediate group", which would
  // take the default, time-stamped creation properties): no object carries a timestamp,
  // so the same run writes the same bytes.
  void ensure_group(const std::string& group) {
    if (exists(group)) return;
    const std::string parent = parent_of(group);
    if (parent != "/") ensure_group(parent);
    Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
    H5Pset_obj_track_times(gcpl.get(), 0);
    Handle g(H5Gcreate2(file.get(), group.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
    if (!g) fail(group, "cannot create group");
  }
  Handle open_dataset(const std::string& ds) const {
    if (!exists(ds)) fail(ds, "no such dataset");
    Handle d(H5Dopen2(file.get(), ds.c_str(), H5P_DEFAULT), H5Dclose);
    if (!d) fail(ds, "cannot open dataset");
    return d;
  }
  // Checked before libhdf5 reads a numeric dataset (finding S4, docs/fuzzing.md): its
  // stored type (common/hdf5_number_type.hpp: a damaged one sizes libhdf5's conversion
  // buffer), and once per dataset and open its chunks. libhdf5 1.10.8 allocates a
  // filtered chunk at the size the chunk index records, before reading it and without
  // comparing it with the file: one damaged entry, 0xFFFFFFFF bytes, was a 4 GB malloc on
  // a 121 KB store. No chunk may be larger than the file. The sizes are looked up by
  // chunk position (H5Dget_chunk_storage_size: an index lookup, ~2 us); H5Dget_chunk_info
  // and ..._by_coord walk the index from its start in 1.10.8, which made the check
  // quadratic (20,000 chunks: seconds). (Serial stores only: a parallel store is being
  // written by this run.)
  mutable std::set<std::string> chunks_checked;
  void check_number_dataset(hid_t d, const std::string& ds) const {
    Handle ft(H5Dget_type(d), H5Tclose);
    if (!ft || !common::sane_hdf5_number_type(ft.get())) fail(ds, "a damaged number type (damaged store?)");
    if (parallel || chunks_checked.count(ds)) return;
    Handle dcpl(H5Dget_create_plist(d), H5Pclose);
    if (dcpl && H5Pget_layout(dcpl.get()) == H5D_CHUNKED) {
      Handle sp(H5Dget_space(d), H5Sclose);
      hsize_t dims[H5S_MAX_RANK] = {}, chunk[H5S_MAX_RANK] = {}, at[H5S_MAX_RANK] = {}, eof = 0;
      const int rank = sp ? H5Sget_simple_extent_dims(sp.get(), dims, nullptr) : -1;
      if (rank < 0 || H5Pget_chunk(dcpl.get(), rank, chunk) != rank || H5Fget_filesize(file.get(), &eof) < 0)
        fail(ds, "cannot read its chunk layout (damaged store?)");
      for (int k = 0; k < rank; ++k)
        if (chunk[k] == 0) fail(ds, "cannot read its chunk layout (damaged store?)");
      bool empty = false;
      for (int k = 0; k < rank; ++k) empty |= dims[k] == 0;
      // Every chunk position, the last dimension fastest.
      while (!empty) {
        hsize_t size = 0;
        if (H5Dget_chunk_storage_size(d, at, &size) >= 0 && size > eof)
          fail(ds, "a chunk of " + std::to_string(size) + " bytes, more than the whole store's " +
                       std::to_string(eof) + " (damaged store?)");
        int k = rank - 1;
        for (; k >= 0; --k) {
          at[k] += chunk[k];
          if (at[k] < dims[k]) break;
          at[k] = 0;
        }
        if (k < 0) break;
      }
    }
    chunks_checked.insert(ds);
  }
  Handle open_object(const std::string& obj) const {
    if (!exists(obj)) fail(obj, "no such object");
    Handle o(H5Oopen(file.get(), obj.c_str(), H5P_DEFAULT), H5Oclose);
    if (!o) fail(obj, "cannot open object");
    return o;
  }
  void replace(const std::string& ds) {
    if (exists(ds)) check(H5Ldelete(file.get(), ds.c_str(), H5P_DEFAULT), ds, "cannot replace");
    ensure_group(parent_of(ds));
  }
  Handle dcpl_untimed() const {
    Handle p(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_obj_track_times(p.get(), 0);
    return p;
  }
  std::vector<hsize_t> dims(const std::string& ds) const {
    Handle d = open_dataset(ds);
    Handle sp(H5Dget_space(d.get()), H5Sclose);
    int nd = H5Sget_simple_extent_ndims(sp.get());
    if (nd < 0) fail(ds, "bad dataspace");
    std::vector<hsize_t> out(static_cast<std::size_t>(nd));
    if (nd > 0) H5Sget_simple_extent_dims(sp.get(), out.data(), nullptr);
    return out;
  }
  Handle create_chunked(const std::string& ds, hid_t ftype, std::uint64_t chunk) {
    replace(ds);
    hsize_t zero = 0, unlimited = H5S_UNLIMITED;
    Handle sp(H5Screate_simple(1, &zero, &unlimited), H5Sclose);
    Handle p = dcpl_untimed();
    hsize_t c = std::max<std::uint64_t>(chunk, 1);
    H5Pset_chunk(p.get(), 1, &c);
    if (H5Tis_variable_str(ftype) <= 0 && H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
      H5Pset_shuffle(p.get());
      H5Pset_deflate(p.get(), 1);
    }
    Handle d(H5Dcreate2(file.get(), ds.c_str(), ftype, sp.get(), H5P_DEFAULT, p.get(),
                        H5P_DEFAULT),
             H5Dclose);
    if (!d) fail(ds, "cannot create dataset");
    return d;
  }
  // Grows ds by n rows and returns (dataset, file space selecting the new rows, mem space).
  struct Slab {
    Handle d, fspace, mspace;
  };
  Slab grow(const std::string& ds, std::uint64_t n) {
    Slab s;
    s.d = open_dataset(ds);
    const hsize_t cur = extent(s.d.get(), ds);
    hsize_t next = cur + n;
    check(H5Dset_extent(s.d.get(), &next), ds, "cannot extend");
    s.fspace = Handle(H5Dget_space(s.d.get()), H5Sclose);
    hsize_t start = cur, count = n;
    H5Sselect_hyperslab(s.fspace.get(), H5S_SELECT_SET, &start, nullptr, &count, nullptr);
    s.mspace = Handle(H5Screate_simple(1, &count, nullptr), H5Sclose);
    return s;
  }
  Handle attr_for_write(const std::string& obj, const std::string& name, hid_t type) {
    Handle o = open_object(obj);
    if (H5Aexists(o.get(), name.c_str()) > 0) H5Adelete(o.get(), name.c_str());
    Handle sp(H5Screate(H5S_SCALAR), H5Sclose);
    Handle a(H5Acreate2(o.get(), name.c_str(), type, sp.get(), H5P_DEFAULT, H5P_DEFAULT),
             H5Aclose);
    if (!a) fail(obj, "cannot create attribute " + name);
    return a;
  }
  // The width of a fixed-length string type; a variable-length one is refused (S2).
  std::size_t fixed_width(hid_t type, const std::string& obj) const {
    if (H5Tget_class(type) != H5T_STRING) fail(obj, "not a string");
    if (H5Tis_variable_str(type) > 0)
      throw io::InputError::at(path, obj + ": a variable-length string: a store of format_version 1 (written "
                                           "before forcescape stored strings fixed-length); this forcescape reads "
                                           "format_version 2 only: compute it again (run --restart replaces it)");
    const std::size_t w = H5Tget_size(type);
    if (w == 0 || w > kMaxStringBytes) fail(obj, "string of a damaged size");
    return w;
  }
  Handle attr_for_read(const std::string& obj, const std::string& name) const {
    Handle o = open_object(obj);
    if (H5Aexists(o.get(), name.c_str()) <= 0) fail(obj, "no attribute " + name);
    Handle a(H5Aopen(o.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
    if (!a) fail(obj, "cannot open attribute " + name);
    return a;
  }

  hsize_t extent(hid_t d, const std::string& ds) const {
    Handle sp(H5Dget_space(d), H5Sclose);
    hsize_t cur = 0;
    if (H5Sget_simple_extent_ndims(sp.get()) != 1) fail(ds, "not a 1D dataset");
    H5Sget_simple_extent_dims(sp.get(), &cur, nullptr);
    return cur;
  }
  // Parallel: an append kept for the next commit.
  void defer(const std::string& ds, hid_t mtype, std::size_t width, const void* data, std::size_t n) {
    Pending& p = pending[ds];
    if (!p.mtype) {  // every rank alike: the dataset's rows before this commit round
      p.mtype = Handle(H5Tcopy(mtype), H5Tclose);
      p.width = width;
      Handle d = open_dataset(ds);
      p.base = extent(d.get(), ds);
    }
    if (owner) {
      const hsize_t first = p.base + p.rows;
      if (!p.mine.empty() && p.mine.back().first + p.mine.back().second == first)
        p.mine.back().second += n;
      else
        p.mine.emplace_back(first, n);
      const auto* b = static_cast<const char*>(data);
      p.bytes.insert(p.bytes.end(), b, b + n * width);
    }
    p.rows += n;
    pending_rows += n;
  }
  // Parallel: every pending append in one collective write per dataset (names in order,
  // the same on every rank), then the pending attributes. Collective.
  void commit() {
    for (auto& [ds, p] : pending) {
      Handle d = open_dataset(ds);
      const hsize_t next = p.base + p.rows;
      check(H5Dset_extent(d.get(), &next), ds, "cannot extend");
      Handle fs(H5Dget_space(d.get()), H5Sclose);
      H5Sselect_none(fs.get());
      hsize_t total = 0;
      for (const auto& [first, n] : p.mine) {
        H5Sselect_hyperslab(fs.get(), H5S_SELECT_OR, &first, nullptr, &n, nullptr);
        total += n;
      }
      hsize_t mdim = std::max<hsize_t>(total, 1);
      Handle ms(H5Screate_simple(1, &mdim, nullptr), H5Sclose);
      if (total == 0) H5Sselect_none(ms.get());
      const char dummy[16] = {};
      check(H5Dwrite(d.get(), p.mtype.get(), ms.get(), fs.get(), xfer(), total ? p.bytes.data() : dummy), ds,
            "append failed");
    }
    pending.clear();
    pending_rows = 0;
    for (auto& [key, a] : pending_attrs) {
      Handle h = attr_for_write(key.first, key.second, a.type.get());
      check(H5Awrite(h.get(), a.mtype.get(), a.bytes.data()), key.first, "attribute write failed");
    }
    pending_attrs.clear();
  }
  void set_attribute(const std::string& obj, const std::string& name, hid_t ftype, hid_t mtype, const void* v,
                     std::size_t bytes) {
    if (parallel) {  // the last value wins at the next commit, as it would written at once
      PendingAttr a{Handle(H5Tcopy(ftype), H5Tclose), Handle(H5Tcopy(mtype), H5Tclose), {}};
      const auto* b = static_cast<const char*>(v);
      a.bytes.assign(b, b + bytes);
      pending_attrs.insert_or_assign({obj, name}, std::move(a));
      return;
    }
    Handle h = attr_for_write(obj, name, ftype);
    check(H5Awrite(h.get(), mtype, v), obj, "attribute write failed");
  }
};

Store::Store(const std::string& path, Mode mode) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->writable = mode != Mode::read;
  if (mode == Mode::create || mode == Mode::create_parallel) {
    Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    H5Pset_obj_track_times(fcpl.get(), 0);  // the root group: no timestamps either
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V110);
    if (mode == Mode::create_parallel) {
#ifdef FORCESCAPE_MPI
      H5Pset_fapl_mpio(fapl.get(), MPI_COMM_WORLD, MPI_INFO_NULL);
      impl_->dxpl = Handle(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
      H5Pset_dxpl_mpio(impl_->dxpl.get(), H5FD_MPIO_COLLECTIVE);
      impl_->parallel = true;
      int rank = 0;
      MPI_Comm_rank(MPI_COMM_WORLD, &rank);
      impl_->owner = rank == 0;  // data every rank has alike is written once, by rank 0
#else
      throw std::logic_error("Store: a parallel store needs the MPI build");
#endif
    }
    impl_->file = Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose);
    if (!impl_->file) throw io::InputError::at(path, "cannot create the HDF5 store");
  } else {
    if (!std::filesystem::exists(path)) throw io::InputError::at(path, "no such store");
    if (H5Fis_hdf5(path.c_str()) <= 0)
      throw io::InputError::at(path, "not an HDF5 file (or a store damaged by a crash)");
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V110);
    impl_->file = Handle(H5Fopen(path.c_str(), mode == Mode::read ? H5F_ACC_RDONLY : H5F_ACC_RDWR,
                                 fapl.get()),
                         H5Fclose);
    if (!impl_->file)
      throw io::InputError::at(path, std::string("cannot open the HDF5 store") +
                                         (mode == Mode::write ? " for writing (is it open in another program? "
                                                                "HDF5 locks a file while it is written)"
                                                              : ""));
  }
}

void Store::set_owner(bool mine) { impl_->owner = mine; }

bool Store::parallel_build() {
#ifdef FORCESCAPE_MPI
  return true;
#else
  return false;
#endif
}

Store::~Store() = default;
Store::Store(Store&&) noexcept = default;
Store& Store::operator=(Store&&) noexcept = default;

const std::string& Store::path() const { return impl_->path; }
bool Store::exists(const std::string& object) const { return impl_->exists(object); }

bool Store::is_group(const std::string& object) const {
  if (!exists(object)) return false;
  H5O_info_t info;
  if (H5Oget_info_by_name2(impl_->file.get(), object.c_str(), &info, H5O_INFO_BASIC,
                           H5P_DEFAULT) < 0)
    return false;
  return info.type == H5O_TYPE_GROUP;
}

std::vector<std::string> Store::list(const std::string& group) const {
  std::vector<std::string> out;
  if (!is_group(group)) return out;
  Handle g(H5Gopen2(impl_->file.get(), group.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g) impl_->fail(group, "cannot open group");
  // Iterated in the file's own order, then sorted: by index (H5Lget_name_by_idx) libhdf5
  // 1.10.8 builds a table of a dense group's links and frees a damaged one's wrongly
  // (SIGSEGV, fuzz finding S3, docs/fuzzing.md).
  hsize_t idx = 0;
  const herr_t r = H5Literate(
      g.get(), H5_INDEX_NAME, H5_ITER_NATIVE, &idx,
      [](hid_t, const char* name, const H5L_info_t*, void* op) -> herr_t {
        static_cast<std::vector<std::string>*>(op)->emplace_back(name);
        return 0;
      },
      &out);
  if (r < 0) impl_->fail(group, "cannot list the group (damaged)");
  std::sort(out.begin(), out.end());
  return out;
}

void Store::remove(const std::string& object) {
  if (exists(object))
    impl_->check(H5Ldelete(impl_->file.get(), object.c_str(), H5P_DEFAULT), object,
                 "cannot remove");
}

void Store::create_group(const std::string& group) { impl_->ensure_group(group); }

void Store::close() {
  if (!impl_->file) return;
  if (impl_->parallel && !impl_->broken) impl_->commit();
  if (impl_->broken) impl_->fail("/", "not closed after a failed write");
  const hid_t id = impl_->file.get();
  impl_->file.release();
  if (H5Fclose(id) < 0) impl_->fail("/", "close failed (the disk may be full)");
}

void Store::flush() {
  journal::crash_point("store: flush");
  if (impl_->parallel) {
    // A parallel file is derived from the journals in one phase and read only once
    // closed: no live view to keep current. Pending rows go out past a bound (the same on
    // every rank), so memory stays bounded.
    if (impl_->pending_rows >= (std::uint64_t{1} << 22)) impl_->commit();
    return;
  }
  impl_->check(H5Fflush(impl_->file.get(), H5F_SCOPE_GLOBAL), "/", "flush failed");
}

template <class T>
void Store::write(const std::string& ds, std::span<const T> values,
                  std::vector<std::uint64_t> shape) {
  if (shape.empty()) shape = {values.size()};
  std::uint64_t total = 1;
  for (auto s : shape) total *= s;
  if (total != values.size()) impl_->fail(ds, "shape does not match the number of values");
  impl_->replace(ds);
  std::vector<hsize_t> dims(shape.begin(), shape.end());
  Handle sp(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle p = impl_->dcpl_untimed();
  Handle d(H5Dcreate2(impl_->file.get(), ds.c_str(), TypeOf<T>::file(), sp.get(), H5P_DEFAULT,
                      p.get(), H5P_DEFAULT),
           H5Dclose);
  if (!d) impl_->fail(ds, "cannot create dataset");
  if (values.empty()) return;
  Handle fs(H5Dget_space(d.get()), H5Sclose), ms(H5Dget_space(d.get()), H5Sclose);
  impl_->unless_owner(fs.get(), ms.get());
  impl_->check(H5Dwrite(d.get(), TypeOf<T>::mem(), ms.get(), fs.get(), impl_->xfer(), values.data()), ds,
               "write failed");
}

template <class T>
std::vector<T> Store::read(const std::string& ds) const {
  auto dims = impl_->dims(ds);
  std::uint64_t total = 1;
  for (auto s : dims) total *= s;
  std::vector<T> out(total);
  Handle d = impl_->open_dataset(ds);
  impl_->check_number_dataset(d.get(), ds);
  if (total > 0)
    impl_->check(H5Dread(d.get(), TypeOf<T>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), ds,
                 "read failed");
  return out;
}

std::vector<std::uint64_t> Store::shape(const std::string& ds) const {
  auto d = impl_->dims(ds);
  return {d.begin(), d.end()};
}

void Store::write_string(const std::string& ds, const std::string& text) {
  journal::crash_point("store: write string");
  impl_->replace(ds);
  Handle t = string_type(text.size());
  Handle sp(H5Screate(H5S_SCALAR), H5Sclose);
  Handle p = impl_->dcpl_untimed();
  Handle d(H5Dcreate2(impl_->file.get(), ds.c_str(), t.get(), sp.get(), H5P_DEFAULT, p.get(),
                      H5P_DEFAULT),
           H5Dclose);
  if (!d) impl_->fail(ds, "cannot create dataset");
  auto buf = pack_fixed({text}, std::max<std::size_t>(text.size(), 1));
  Handle fs(H5Dget_space(d.get()), H5Sclose), ms(H5Screate(H5S_SCALAR), H5Sclose);
  impl_->unless_owner(fs.get(), ms.get());
  impl_->check(H5Dwrite(d.get(), t.get(), ms.get(), fs.get(), impl_->xfer(), buf.data()), ds, "write failed");
}

std::string Store::read_string(const std::string& ds) const {
  Handle d = impl_->open_dataset(ds);
  Handle ft(H5Dget_type(d.get()), H5Tclose);
  if (!ft) impl_->fail(ds, "cannot read its type");
  const std::size_t w = impl_->fixed_width(ft.get(), ds);
  Handle sp(H5Dget_space(d.get()), H5Sclose);
  if (H5Sget_simple_extent_type(sp.get()) != H5S_SCALAR) impl_->fail(ds, "not a single string");
  std::vector<char> buf(w, '\0');
  Handle t = string_type(w);
  impl_->check(H5Dread(d.get(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), ds, "read failed");
  return split_fixed(buf, w, 1)[0];
}

void Store::write_strings(const std::string& ds, const std::vector<std::string>& values) {
  impl_->replace(ds);
  const std::size_t w = longest(values);
  Handle t = string_type(w);
  hsize_t n = values.size();
  Handle sp(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle p = impl_->dcpl_untimed();
  Handle d(H5Dcreate2(impl_->file.get(), ds.c_str(), t.get(), sp.get(), H5P_DEFAULT, p.get(),
                      H5P_DEFAULT),
           H5Dclose);
  if (!d) impl_->fail(ds, "cannot create dataset");
  if (n == 0) return;
  const auto buf = pack_fixed(values, w);
  Handle fs(H5Dget_space(d.get()), H5Sclose), ms(H5Screate_simple(1, &n, nullptr), H5Sclose);
  impl_->unless_owner(fs.get(), ms.get());
  impl_->check(H5Dwrite(d.get(), t.get(), ms.get(), fs.get(), impl_->xfer(), buf.data()), ds, "write failed");
}

std::vector<std::string> Store::read_strings(const std::string& ds) const {
  auto dims = impl_->dims(ds);
  if (dims.size() != 1) impl_->fail(ds, "not a 1D string dataset");
  Handle d = impl_->open_dataset(ds);
  Handle ft(H5Dget_type(d.get()), H5Tclose);
  if (!ft) impl_->fail(ds, "cannot read its type");
  const std::size_t w = impl_->fixed_width(ft.get(), ds);
  if (dims[0] > kMaxStringBytes / w) impl_->fail(ds, "more string bytes than a store holds (damaged)");
  const auto n = static_cast<std::size_t>(dims[0]);
  std::vector<char> buf(n * w, '\0');
  Handle t = string_type(w);
  if (n > 0) impl_->check(H5Dread(d.get(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), ds, "read failed");
  return split_fixed(buf, w, n);
}

template <class T>
void Store::create_extendable(const std::string& ds, std::uint64_t chunk) {
  impl_->create_chunked(ds, TypeOf<T>::file(), chunk);
}

template <class T>
void Store::append(const std::string& ds, std::span<const T> values) {
  journal::crash_point("store: append");
  if (values.empty()) return;
  if (impl_->parallel) {
    impl_->defer(ds, TypeOf<T>::mem(), sizeof(T), values.data(), values.size());
    return;
  }
  auto s = impl_->grow(ds, values.size());
  impl_->check(H5Dwrite(s.d.get(), TypeOf<T>::mem(), s.mspace.get(), s.fspace.get(), impl_->xfer(),
                        values.data()),
               ds, "append failed");
}

void Store::create_extendable_strings(const std::string& ds, std::uint64_t width, std::uint64_t chunk) {
  Handle t = string_type(width);
  impl_->create_chunked(ds, t.get(), chunk);
}

void Store::append_strings(const std::string& ds, const std::vector<std::string>& values) {
  journal::crash_point("store: append strings");
  if (values.empty()) return;
  Handle d = impl_->open_dataset(ds);
  Handle ft(H5Dget_type(d.get()), H5Tclose);
  const std::size_t w = impl_->fixed_width(ft.get(), ds);
  for (const auto& v : values)
    if (v.size() > w)
      impl_->fail(ds, "a string of " + std::to_string(v.size()) + " bytes, longer than the column's " +
                          std::to_string(w));
  d.reset();
  const auto buf = pack_fixed(values, w);
  Handle t = string_type(w);
  if (impl_->parallel) {
    impl_->defer(ds, t.get(), w, buf.data(), values.size());
    return;
  }
  auto s = impl_->grow(ds, values.size());
  impl_->check(H5Dwrite(s.d.get(), t.get(), s.mspace.get(), s.fspace.get(), impl_->xfer(), buf.data()), ds,
               "append failed");
}

std::uint64_t Store::length(const std::string& ds) const {
  auto d = impl_->dims(ds);
  if (d.empty()) return 1;
  const auto it = impl_->pending.find(ds);
  return d[0] + (it == impl_->pending.end() ? 0 : it->second.rows);
}

void Store::truncate(const std::string& ds, std::uint64_t n) {
  Handle d = impl_->open_dataset(ds);
  if (length(ds) < n) impl_->fail(ds, "cannot truncate to more rows than it has");
  hsize_t size = n;
  impl_->check(H5Dset_extent(d.get(), &size), ds, "cannot truncate");
}

template <class T>
std::vector<T> Store::read_range(const std::string& ds, std::uint64_t first,
                                 std::uint64_t count) const {
  std::vector<T> out(count);
  if (count == 0) return out;
  if (first + count > length(ds)) impl_->fail(ds, "read past the end");
  Handle d = impl_->open_dataset(ds);
  impl_->check_number_dataset(d.get(), ds);
  Handle fs(H5Dget_space(d.get()), H5Sclose);
  hsize_t start = first, n = count;
  H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, &start, nullptr, &n, nullptr);
  Handle ms(H5Screate_simple(1, &n, nullptr), H5Sclose);
  impl_->check(H5Dread(d.get(), TypeOf<T>::mem(), ms.get(), fs.get(), H5P_DEFAULT, out.data()), ds,
               "read failed");
  return out;
}

void Store::set_attr(const std::string& obj, const std::string& name, std::int64_t v) {
  journal::crash_point("store: set attribute");
  impl_->set_attribute(obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &v, sizeof v);
}
void Store::set_attr(const std::string& obj, const std::string& name, double v) {
  journal::crash_point("store: set attribute");
  impl_->set_attribute(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v, sizeof v);
}
void Store::set_attr(const std::string& obj, const std::string& name, const std::string& v) {
  journal::crash_point("store: set attribute");
  Handle t = string_type(v.size());
  const auto buf = pack_fixed({v}, std::max<std::size_t>(v.size(), 1));
  impl_->set_attribute(obj, name, t.get(), t.get(), buf.data(), buf.size());
}
bool Store::has_attr(const std::string& obj, const std::string& name) const {
  if (!exists(obj)) return false;
  Handle o = impl_->open_object(obj);
  return H5Aexists(o.get(), name.c_str()) > 0;
}
std::int64_t Store::attr_int(const std::string& obj, const std::string& name) const {
  Handle a = impl_->attr_for_read(obj, name);
  std::int64_t v = 0;
  impl_->check(H5Aread(a.get(), H5T_NATIVE_INT64, &v), obj, "attribute read failed");
  return v;
}
double Store::attr_double(const std::string& obj, const std::string& name) const {
  Handle a = impl_->attr_for_read(obj, name);
  double v = 0;
  impl_->check(H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v), obj, "attribute read failed");
  return v;
}
std::string Store::attr_string(const std::string& obj, const std::string& name) const {
  Handle a = impl_->attr_for_read(obj, name);
  Handle ft(H5Aget_type(a.get()), H5Tclose);
  if (!ft) impl_->fail(obj, "cannot read the type of attribute " + name);
  const std::size_t w = impl_->fixed_width(ft.get(), obj + " attribute " + name);
  Handle sp(H5Aget_space(a.get()), H5Sclose);
  if (H5Sget_simple_extent_type(sp.get()) != H5S_SCALAR) impl_->fail(obj, "attribute " + name + " is not one string");
  std::vector<char> buf(w, '\0');
  Handle t = string_type(w);
  impl_->check(H5Aread(a.get(), t.get(), buf.data()), obj, "attribute read failed");
  return split_fixed(buf, w, 1)[0];
}

#define FORCESCAPE_STORE_INSTANTIATE(T)                                                      \
  template void Store::write<T>(const std::string&, std::span<const T>,                      \
                                std::vector<std::uint64_t>);                                 \
  template std::vector<T> Store::read<T>(const std::string&) const;                          \
  template void Store::create_extendable<T>(const std::string&, std::uint64_t);              \
  template void Store::append<T>(const std::string&, std::span<const T>);                    \
  template std::vector<T> Store::read_range<T>(const std::string&, std::uint64_t,            \
                                               std::uint64_t) const;
FORCESCAPE_STORE_INSTANTIATE(double)
FORCESCAPE_STORE_INSTANTIATE(std::int64_t)
FORCESCAPE_STORE_INSTANTIATE(std::uint32_t)
FORCESCAPE_STORE_INSTANTIATE(std::uint8_t)
#undef FORCESCAPE_STORE_INSTANTIATE

}  // namespace forcescape::pipeline
