// The process's read files (inputs.hpp).
#include "forcescape/io/inputs.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <utility>

namespace forcescape::io {

namespace {
std::mutex g_mutex;
std::map<std::pair<dev_t, ino_t>, std::string>& noted() {
  static auto* m = new std::map<std::pair<dev_t, ino_t>, std::string>;  // reachable: not a leak
  return *m;
}
}  // namespace

void note_input(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  noted().emplace(std::pair{st.st_dev, st.st_ino}, path);
}

std::optional<std::string> noted_input(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  std::lock_guard<std::mutex> lock(g_mutex);
  const auto it = noted().find({st.st_dev, st.st_ino});
  if (it == noted().end()) return std::nullopt;
  return it->second;
}

bool is_dangling_symlink(const std::string& path) {
  std::error_code ec;
  const auto st = std::filesystem::symlink_status(path, ec);
  if (ec || st.type() != std::filesystem::file_type::symlink) return false;
  return !std::filesystem::exists(path, ec) && (!ec || ec == std::errc::no_such_file_or_directory);
}

std::string cannot_open_reason(const std::string& path, const std::string& fallback) {
  if (is_dangling_symlink(path)) {
    std::error_code ec;
    const std::string target = std::filesystem::read_symlink(path, ec).string();
    return "is a dangling symbolic link (to '" + (ec ? std::string("?") : target) + "', which does not exist)";
  }
  return fallback;
}

}  // namespace forcescape::io
