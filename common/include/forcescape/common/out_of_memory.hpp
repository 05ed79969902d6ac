// OutOfMemory: a std::bad_alloc that says what was being built and how much it needed,
// so "out of memory anywhere is one line" (issue 14). It is a std::bad_alloc, so every
// handler of bad_alloc still catches it; the CLI prints what() and names the input.
//
//   try { ... } catch (const std::bad_alloc& e) {
//     rethrow_out_of_memory(e, "the cubical complex of 900x840 pixels", bytes);
//   }
#pragma once
#include <cstddef>
#include <cstdio>
#include <new>
#include <string>

namespace forcescape::common {

class OutOfMemory : public std::bad_alloc {
 public:
  explicit OutOfMemory(std::string message) noexcept : message_(std::move(message)) {}
  const char* what() const noexcept override { return message_.c_str(); }

 private:
  std::string message_;
};

// "~120 MB", "~3.2 GB", "~640 KB".
inline std::string approx_bytes(double bytes) {
  char buf[32];
  if (bytes >= 10e9)
    std::snprintf(buf, sizeof buf, "~%.0f GB", bytes / 1e9);
  else if (bytes >= 1e9)
    std::snprintf(buf, sizeof buf, "~%.1f GB", bytes / 1e9);
  else if (bytes >= 1e6)
    std::snprintf(buf, sizeof buf, "~%.0f MB", bytes / 1e6);
  else
    std::snprintf(buf, sizeof buf, "~%.0f KB", bytes / 1e3);
  return buf;
}

// "out of memory building <what> (needs ~N MB)"; needs <= 0: no estimate.
inline std::string out_of_memory_message(const std::string& what, double needs_bytes) {
  std::string m = "out of memory building " + what;
  if (needs_bytes > 0) m += " (needs " + approx_bytes(needs_bytes) + ")";
  return m;
}

// Rethrows `e` as it is if it already says what it was building (an OutOfMemory from a
// deeper layer), else as OutOfMemory(out_of_memory_message(what, needs_bytes)). Building
// the message may itself fail for lack of memory: then the original is rethrown.
[[noreturn]] inline void rethrow_out_of_memory(const std::bad_alloc& e, const std::string& what,
                                               double needs_bytes) {
  if (dynamic_cast<const OutOfMemory*>(&e) != nullptr) throw;
  std::string m;
  try {
    m = out_of_memory_message(what, needs_bytes);
  } catch (const std::bad_alloc&) {
    throw;
  }
  throw OutOfMemory(std::move(m));
}

}  // namespace forcescape::common
