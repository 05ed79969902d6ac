// OutputFile: the one way the command line writes a plain output (CSV, PNG, HTML; not
// the HDF5 run store). A full disk, /dev/full, a read-only folder or `ulimit -f` is an
// OutputError "<file>: <what failed>: <strerror>", and the previous file stays as it was:
//
//  * a regular file (or a name that does not exist yet) is written to a hidden temporary
//    ".<name>.XXXXXX" in the same folder; commit() flushes, fsyncs and closes it, then
//    renames it over the target. Destroyed without commit() (an exception, an error),
//    the temporary is removed and the target is untouched. A symlinked target is
//    resolved first, so the link stays and the file it points to is replaced.
//  * anything else (a character device such as /dev/full, a FIFO, "-" for stdout) is
//    written in place, with every write and the close checked all the same.
//
// Not thread-safe (one writer per object); separate objects may be used from threads.
#pragma once
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "forcescape/io/error.hpp"

namespace forcescape::io {

// A write, flush, close or rename of an output failed. One line, as InputError.
class OutputError : public std::runtime_error {
 public:
  explicit OutputError(const std::string& msg) : std::runtime_error(detail::one_line(msg)) {}
  // "<file>: <what>: <strerror(err)>"
  static OutputError at(const std::string& file, const std::string& what, int err);
};

class OutputFile {
 public:
  // Opens the temporary (or the target itself, see above). Throws OutputError
  // "<path>: cannot open for writing: <reason>".
  explicit OutputFile(std::string path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // Writes now or buffers (64 KB); throws OutputError at the first failed write.
  void write(std::string_view bytes);
  // For writers on std::ostream: the same buffer, the same OutputError at the first
  // failed write (rethrown by the stream).
  std::ostream& stream();
  // Flush, fsync, close and rename over the target (in-place outputs: flush and close;
  // stdout is flushed only). Throws OutputError; afterwards nothing more can be written.
  void commit();

  const std::string& path() const { return path_; }  // as given
  bool is_stdout() const { return path_ == "-"; }

 private:
  class Buf;
  std::string path_;
  std::unique_ptr<Buf> buf_;
  std::unique_ptr<std::ostream> stream_;
};

}  // namespace forcescape::io
