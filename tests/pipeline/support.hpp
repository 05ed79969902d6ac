// Helpers for the pipeline tests: a scratch folder per test, a shell runner, whole-file
// reads, and "the same content" for two stores (their CSV exports, byte for byte).
#pragma once
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "forcescape/pipeline/export.hpp"

namespace fs = std::filesystem;

inline fs::path scratch_dir(const std::string& name = "") {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  // The pid too: two build trees' suites (Release and sanitized, or two engineers) may run
  // the same test at the same time, and one removed the other's folder.
  fs::path p = fs::temp_directory_path() / "forcescape_pipeline_tests" /
               (std::string(info->test_suite_name()) + "." + info->name() + (name.empty() ? "" : "." + name) +
                "." + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

// Exit status of a shell command; stdout+stderr in `output`.
inline int run_shell(const std::string& cmd, std::string* output = nullptr) {
  const fs::path log = fs::temp_directory_path() / ("forcescape_pipeline_cmd_" + std::to_string(::getpid()) + ".log");
  const int rc = std::system((cmd + " > '" + log.string() + "' 2>&1").c_str());
  if (output) *output = read_text(log);
  fs::remove(log);
  if (rc == -1 || !WIFEXITED(rc)) return -1;
  return WEXITSTATUS(rc);
}

// file name -> contents of a store's CSV export, without the files that name the run's
// own paths (run.toml holds the store path; plan.txt prints it).
inline std::map<std::string, std::string> export_contents(const fs::path& store, const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& f : forcescape::pipeline::export_store_csv(store.string(), dir.string())) {
    const auto name = fs::path(f).filename().string();
    if (name == "run.toml" || name == "plan.txt") continue;
    out[name] = read_text(f);
  }
  return out;
}

inline void expect_same_exports(const std::map<std::string, std::string>& a,
                                const std::map<std::string, std::string>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, text] : a) {
    auto it = b.find(name);
    ASSERT_NE(it, b.end()) << name;
    EXPECT_TRUE(text == it->second) << name << " differs";
  }
}
