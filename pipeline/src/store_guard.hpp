// What protects a run's files before anything is written (docs/store.md): one writer per
// store (an advisory lock held for the run's whole life), and no output that is one of
// the run's inputs or another of its outputs.
#pragma once
#include <string>
#include <vector>

namespace forcescape::pipeline {

// STORE.lock: the lock file of a store.
inline std::string lock_path(const std::string& store) { return store + ".lock"; }

// flock() on STORE.lock, which holds the owner's process id. A second run on the same
// store is refused (io::InputError naming the holder's pid). Released, and the lock
// file removed, by the destructor; a killed run's lock is released by the kernel.
class StoreLock {
 public:
  explicit StoreLock(const std::string& store);
  ~StoreLock();
  StoreLock(const StoreLock&) = delete;
  StoreLock& operator=(const StoreLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

struct RolePath {
  std::string role;  // as the message names it: "the store", "signal 'force'", ...
  std::string path;
};

// Throws io::InputError when an output is an input (same device and inode, through
// symlinks and hard links), two outputs are the same file, or an output is a folder.
void check_outputs(const std::vector<RolePath>& inputs, const std::vector<RolePath>& outputs);

}  // namespace forcescape::pipeline
