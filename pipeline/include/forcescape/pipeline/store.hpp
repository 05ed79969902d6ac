// Store: one HDF5 file per run (layout in docs/store.md). A thin, typed wrapper over the
// HDF5 C API, which stays inside store.cpp: groups are created on demand from
// slash-separated paths, datasets are 1D or 2D of double / int64 / uint32 / uint8, or
// (lists of) fixed-length UTF-8 strings; per-frame data lives in extendable chunked 1D datasets that
// the run appends to chunk by chunk, so a run can be resumed from what was flushed.
// No timestamps are written, so the same content gives the same objects.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace forcescape::pipeline {

class Store {
 public:
  // create truncates; write opens for update. create_parallel (the MPI build only): every
  // rank of MPI_COMM_WORLD creates the file together (parallel HDF5 over MPI-IO) and then
  // makes every call in the same order with the same arguments, as HDF5's collective rule
  // asks; data reaches the file only from the rank that set_owner(true), through
  // collective transfers (the other ranks take part with empty selections).
  enum class Mode { create, read, write, create_parallel };
  Store(const std::string& path, Mode mode);
  void set_owner(bool mine);
  static bool parallel_build();  // built with MPI and parallel HDF5
  ~Store();
  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  const std::string& path() const;
  bool exists(const std::string& object) const;          // group or dataset
  std::vector<std::string> list(const std::string& group) const;  // sorted member names
  bool is_group(const std::string& object) const;
  void remove(const std::string& object);
  void create_group(const std::string& group);  // with its parents; no-op if it exists
  void flush();
  // Closes the file, checked (the destructor closes unchecked); nothing may follow.
  void close();

  // Fixed datasets (replace an existing one of the same name). shape = {} means 1D of
  // values.size(); {rows, cols} for a row-major matrix.
  template <class T>
  void write(const std::string& dataset, std::span<const T> values,
             std::vector<std::uint64_t> shape = {});
  template <class T>
  std::vector<T> read(const std::string& dataset) const;
  std::vector<std::uint64_t> shape(const std::string& dataset) const;
  void write_string(const std::string& dataset, const std::string& text);
  std::string read_string(const std::string& dataset) const;
  void write_strings(const std::string& dataset, const std::vector<std::string>& values);
  std::vector<std::string> read_strings(const std::string& dataset) const;

  // Extendable 1D datasets, appended chunk by chunk.
  template <class T>
  void create_extendable(const std::string& dataset, std::uint64_t chunk = 4096);
  template <class T>
  void append(const std::string& dataset, std::span<const T> values);
  // Strings are fixed-length (docs/store.md): a column holds strings of at most `width` bytes
  // (a longer one is refused).
  void create_extendable_strings(const std::string& dataset, std::uint64_t width, std::uint64_t chunk = 1024);
  void append_strings(const std::string& dataset, const std::vector<std::string>& values);
  std::uint64_t length(const std::string& dataset) const;
  void truncate(const std::string& dataset, std::uint64_t n);  // shrink to n rows
  template <class T>
  std::vector<T> read_range(const std::string& dataset, std::uint64_t first,
                            std::uint64_t count) const;

  // Attributes on a group or dataset ("/" is the file).
  void set_attr(const std::string& object, const std::string& name, std::int64_t v);
  void set_attr(const std::string& object, const std::string& name, double v);
  void set_attr(const std::string& object, const std::string& name, const std::string& v);
  void set_attr(const std::string& object, const std::string& name, const char* v) {
    set_attr(object, name, std::string(v));
  }
  bool has_attr(const std::string& object, const std::string& name) const;
  std::int64_t attr_int(const std::string& object, const std::string& name) const;
  double attr_double(const std::string& object, const std::string& name) const;
  std::string attr_string(const std::string& object, const std::string& name) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace forcescape::pipeline
