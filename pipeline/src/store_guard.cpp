// StoreLock and check_outputs (store_guard.hpp).
#include "store_guard.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <utility>

#include "forcescape/io/error.hpp"

namespace forcescape::pipeline {

namespace fs = std::filesystem;

StoreLock::StoreLock(const std::string& store) : path_(lock_path(store)) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw io::InputError::at(path_, std::string("cannot create the store's lock file: ") + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      char buf[32] = {};
      const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
      ::close(fd);
      if (e != EWOULDBLOCK)
        throw io::InputError::at(path_, std::string("cannot lock the store: ") + std::strerror(e));
      std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("?");
      while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
      throw io::InputError::at(store, "another forcescape run (process " + pid +
                                          ") is writing this store; wait for it or stop it (lock " +
                                          path_ + ")");
    }
    // The holder before us may have removed the file between our open and our lock: the
    // lock only counts on the file that is still at the path.
    struct stat a {}, b {};
    if (::fstat(fd, &a) == 0 && ::stat(path_.c_str(), &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino) {
      const std::string pid = std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
        const int e = errno;
        ::close(fd);
        throw io::InputError::at(path_, std::string("cannot write the store's lock file: ") + std::strerror(e));
      }
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
  throw io::InputError::at(path_, "cannot lock the store (its lock file keeps changing)");
}

StoreLock::~StoreLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // before unlocking: a waiting run then sees it gone and retries
  ::close(fd_);
}

namespace {
struct Key {
  dev_t dev;
  ino_t ino;
  bool operator<(const Key& o) const { return std::pair(dev, ino) < std::pair(o.dev, o.ino); }
};
bool key_of(const std::string& path, Key& k, bool& is_dir) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;  // follows symlinks
  k = {st.st_dev, st.st_ino};
  is_dir = S_ISDIR(st.st_mode);
  return true;
}
std::string normal(const std::string& p) {
  std::error_code ec;
  auto c = fs::weakly_canonical(fs::absolute(p), ec);
  return ec ? fs::absolute(p).lexically_normal().string() : c.string();
}
}  // namespace

void check_outputs(const std::vector<RolePath>& inputs, const std::vector<RolePath>& outputs) {
  std::map<Key, const RolePath*> in;
  for (const auto& i : inputs) {
    Key k{};
    bool dir = false;
    if (key_of(i.path, k, dir)) in.emplace(k, &i);
  }
  std::map<Key, const RolePath*> out_keys;
  std::map<std::string, const RolePath*> out_paths;
  for (const auto& o : outputs) {
    Key k{};
    bool dir = false;
    if (key_of(o.path, k, dir)) {
      if (dir) throw io::InputError::at(o.path, o.role + " would be written over a folder; choose a file path");
      if (auto it = in.find(k); it != in.end())
        throw io::InputError::at(o.path, o.role + " would overwrite an input of the run (" + it->second->role +
                                             ", " + it->second->path + "); choose another path");
      if (auto [it, fresh] = out_keys.emplace(k, &o); !fresh)
        throw io::InputError::at(o.path, o.role + " and " + it->second->role + " are the same file (" +
                                             it->second->path + "); choose another path");
    }
    if (auto [it, fresh] = out_paths.emplace(normal(o.path), &o); !fresh)
      throw io::InputError::at(o.path, o.role + " and " + it->second->role + " are the same path; choose another");
  }
}

}  // namespace forcescape::pipeline
