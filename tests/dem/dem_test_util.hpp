// Shared helpers of the dem tests: where the real dumps are, reading a reference CSV,
// writing small dump files.
#pragma once
#include <unistd.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "../support/require.hpp"

namespace forcescape::dem::test {

inline std::string shared_dem() { return std::string(FORCESCAPE_SHARED_DATA) + "/dem"; }
inline bool have_shared() { return std::filesystem::exists(shared_dem() + "/README.md"); }

#define FORCESCAPE_REQUIRE_SHARED()                                                    \
  do {                                                                                 \
    if (!::forcescape::dem::test::have_shared())                                       \
      FORCESCAPE_MISSING_DATA() << "real DEM dumps not found at " << ::forcescape::dem::test::shared_dem(); \
  } while (0)

// Rows of a CSV with a header, as name -> text.
inline std::vector<std::map<std::string, std::string>> read_csv(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::map<std::string, std::string>> rows;
  std::string line;
  std::vector<std::string> head;
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string t;
    while (std::getline(ss, t, ',')) out.push_back(t);
    if (!s.empty() && s.back() == ',') out.push_back("");
    return out;
  };
  if (!std::getline(f, line)) return rows;
  head = split(line);
  while (std::getline(f, line)) {
    auto v = split(line);
    std::map<std::string, std::string> r;
    for (std::size_t k = 0; k < head.size(); ++k) r[head[k]] = k < v.size() ? v[k] : "";
    rows.push_back(r);
  }
  return rows;
}

inline std::string temp_path(const std::string& name) {
  // Per process: ctest runs each TEST in its own process, in parallel, and tests reuse
  // file names ("a.dump"), so a shared folder let one test overwrite another's input.
  auto dir = std::filesystem::temp_directory_path() /
             ("forcescape_dem_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

inline std::string write_text(const std::string& name, const std::string& text) {
  const std::string p = temp_path(name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

}  // namespace forcescape::dem::test
