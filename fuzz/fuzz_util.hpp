// Shared pieces of the libFuzzer harnesses: fuzz input -> temp file (the readers take
// paths), splitting one input into several files, and the error-message contract every
// reader must keep (docs/cli.md, "The command contract": one clear line naming the file).
//
// A harness catches only the exceptions its reader documents. Anything else -- an
// uncaught std::out_of_range, std::bad_alloc, a crash, a sanitizer report, a hang or an
// allocation above -malloc_limit_mb -- is a finding.
#pragma once
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

namespace fuzz {

// A per-process file in /dev/shm (RAM), rewritten for every input. `tag` keeps several
// files of one harness apart; `suffix` lets readers that look at the extension see one.
// FORCESCAPE_FUZZ_TMP names a folder that this run alone uses (scripts/fuzz-smoke.sh makes
// one per harness); the names in it carry no process id, so a run's error messages, and
// with them its allocations and its sequence of inputs, are the same on every machine.
inline std::string temp_path(const std::string& tag, const std::string& suffix = "") {
  if (const char* dir = std::getenv("FORCESCAPE_FUZZ_TMP")) return std::string(dir) + "/in-" + tag + suffix;
  return "/dev/shm/forcescape-fuzz-" + std::to_string(::getpid()) + "-" + tag + suffix;
}

// The temp files of this process, removed at a normal exit (fork mode starts a process per
// job; each left its files in /dev/shm). Reachable through a static: not a leak.
inline std::vector<std::string>& temp_files() {
  static auto* files = [] {
    auto* v = new std::vector<std::string>;
    std::atexit([] {
      for (const auto& p : temp_files()) std::remove(p.c_str());
    });
    return v;
  }();
  return *files;
}

inline std::string write_temp(const std::string& tag, std::string_view bytes,
                              const std::string& suffix = "") {
  std::string path = temp_path(tag, suffix);
  auto& files = temp_files();
  if (std::find(files.begin(), files.end(), path) == files.end()) files.push_back(path);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();  // the harness's own failure, not the reader's
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) std::abort();
  std::fclose(f);
  return path;
}

// Splits `in` at each line "%%" (the separator the seed files use between the files of
// one input). Returns exactly n parts (missing parts empty).
inline std::vector<std::string_view> split_parts(std::string_view in, std::size_t n) {
  std::vector<std::string_view> parts;
  constexpr std::string_view sep = "\n%%\n";
  while (parts.size() + 1 < n) {
    auto pos = in.find(sep);
    if (pos == std::string_view::npos) break;
    parts.push_back(in.substr(0, pos + 1));
    in.remove_prefix(pos + sep.size());
  }
  parts.push_back(in);
  while (parts.size() < n) parts.push_back({});
  return parts;
}

// docs/cli.md, "The command contract": bad input gives one clear line naming the file. An empty message, a
// message spanning several lines, or one that does not name any of the files is a finding.
inline void check_message(const char* what, const std::vector<std::string>& files) {
  std::string_view m(what ? what : "");
  if (m.empty()) {
    std::fprintf(stderr, "FINDING: empty error message\n");
    std::abort();
  }
  if (m.find('\n') != std::string_view::npos) {
    std::fprintf(stderr, "FINDING: multi-line error message: %s\n", what);
    std::abort();
  }
  if (files.empty()) return;
  for (const auto& f : files)
    if (m.find(f) != std::string_view::npos) return;
  std::fprintf(stderr, "FINDING: error message does not name the file: %s\n", what);
  std::abort();
}

[[noreturn]] inline void finding(const char* what) {
  std::fprintf(stderr, "FINDING: %s\n", what);
  std::abort();
}

}  // namespace fuzz
