// forcescape: the command-line front end. Dispatches to one short function per
// subcommand; every error becomes one line on stderr and exit code 1 (usage: 2).
//
// Compiled twice (cli/CMakeLists.txt, docs/cli.md): into the light `forcescape`, which
// links neither OpenCV nor HDF5 and so starts in milliseconds, and with
// FORCESCAPE_CLI_FULL into the full `forcescape-cv`. The one table below says which
// commands need the full binary; the light one execv()s forcescape-cv (found next to
// /proc/self/exe) with the same argv for those, so output, exit codes and messages are
// the full binary's.
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "args.hpp"
#include "commands.hpp"
#include "forcescape/common/out_of_memory.hpp"
#include "forcescape/io/budget.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/version.hpp"

namespace {

constexpr const char* kUsage = R"(forcescape - topology of granular force networks

usage: forcescape <command> [options]      (forcescape <command> --help for details)

commands:
  demo          synthesise a slider experiment and run the whole pipeline on it
  run           run an analysis described in a file (frames or dumps to store + report)
  export        write the contents of a run's HDF5 store as CSV files
  diagram       persistence diagram of one image, edge list or DEM frame
  distance      Wasserstein / bottleneck distance between two diagrams
  preprocess    the photoelastic pipeline (threshold, rescale, closing) on one image
  series        per-frame total persistence (and W2) of an image sequence or DEM run
  measures      classical DEM measures per frame
  xcorr         lag cross-correlation of two series (R's ccf convention)
  movcorr       moving-window correlation of two series
  events        slip events from a velocity series
  epoch         event-aligned (superposed-epoch) averages of a series

  --version     print the version

every command also takes --memory-budget SIZE (e.g. 8G; default a quarter of this
machine's memory, or FORCESCAPE_MEMORY_BUDGET): a complex, frame or line estimated
above it is refused with one line before it is built (io/budget.hpp)
)";

namespace cli = forcescape::cli;

#ifndef FORCESCAPE_FULL_EXE_NAME
#define FORCESCAPE_FULL_EXE_NAME "forcescape-cv"
#endif
#ifdef FORCESCAPE_CLI_FULL
#define FORCESCAPE_FULL_ONLY(fn) fn
#else
#define FORCESCAPE_FULL_ONLY(fn) nullptr  // not linked into the light binary
#endif

struct Command {
  const char* name;
  const char* kind;  // second word (diagram image, series dem), or nullptr: any / none
  bool needs_full;   // needs imaging (OpenCV) or pipeline (HDF5): forcescape-cv only
  int (*run)(const cli::Argv&);
};

// First match wins: an entry with a kind before the catch-all of the same name (help,
// unknown kind). Errors are prefixed with the name alone ("forcescape diagram: ...").
constexpr Command kCommands[] = {
    {"demo", nullptr, true, FORCESCAPE_FULL_ONLY(cli::cmd_demo)},
    {"diagram", "image", true, FORCESCAPE_FULL_ONLY(cli::cmd_diagram_image)},
    {"diagram", "graph", false, cli::cmd_diagram_graph},
    {"diagram", "dem", false, cli::cmd_diagram_dem},
    {"diagram", nullptr, false, cli::cmd_diagram},
    {"distance", nullptr, false, cli::cmd_distance},
    {"preprocess", nullptr, true, FORCESCAPE_FULL_ONLY(cli::cmd_preprocess)},
    {"series", "images", true, FORCESCAPE_FULL_ONLY(cli::cmd_series_images)},
    {"series", "dem", false, cli::cmd_series_dem},
    {"series", nullptr, false, cli::cmd_series},
    {"measures", nullptr, false, cli::cmd_measures},
    {"xcorr", nullptr, false, cli::cmd_xcorr},
    {"movcorr", nullptr, false, cli::cmd_movcorr},
    {"events", nullptr, false, cli::cmd_events},
    {"epoch", nullptr, false, cli::cmd_epoch},
    {"run", nullptr, true, FORCESCAPE_FULL_ONLY(cli::cmd_run)},
    {"export", nullptr, true, FORCESCAPE_FULL_ONLY(cli::cmd_export)},
};

// Light binary: exactly the needs_full entries are missing. Full binary: none is.
constexpr bool table_is_consistent() {
  for (const Command& c : kCommands) {
#ifdef FORCESCAPE_CLI_FULL
    if (c.run == nullptr) return false;
#else
    if ((c.run == nullptr) != c.needs_full) return false;
#endif
  }
  return true;
}
static_assert(table_is_consistent(), "kCommands: a needs_full entry without FORCESCAPE_FULL_ONLY");

#ifndef FORCESCAPE_CLI_FULL
// Replaces this process by forcescape-cv from the directory of this executable, with
// the same argv; returns only on failure, after one line on stderr.
int exec_full_binary(const char* command, char** argv) {
  std::string path;
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n > 0) {
    self[n] = '\0';
    std::string dir(self);
    dir.erase(dir.rfind('/') + 1);  // readlink gives an absolute path
    path = dir + FORCESCAPE_FULL_EXE_NAME;
    execv(path.c_str(), argv);
  }
  const int err = n > 0 ? errno : ENOENT;
  if (path.empty()) path = FORCESCAPE_FULL_EXE_NAME " (cannot read /proc/self/exe)";
  std::fprintf(stderr,
               "forcescape %s: this command needs the full front end %s (with OpenCV and HDF5), "
               "which cannot be started: %s\n",
               command, path.c_str(), std::strerror(err));
  return err == ENOENT ? 127 : 126;
}
#endif

// Results printed on stdout count only once they are delivered: a full disk, /dev/full
// or a closed file would otherwise lose them with exit 0. One line, exit 1 (unless the
// command failed already and said so).
int finish_stdout(int rc) {
  errno = 0;
  bool failed = std::fflush(stdout) != 0 || std::ferror(stdout) != 0;
  int err = errno;
  // close(2) of a duplicate reports what closing stdout would (a file on NFS), while
  // stdout itself stays open for what runs after main (atexit handlers: HDF5's).
  if (const int fd = failed ? -1 : ::dup(STDOUT_FILENO); fd >= 0 && ::close(fd) != 0) {
    failed = true;
    err = errno;
  }
  if (!failed || rc != 0) return rc;
  std::fprintf(stderr, "forcescape: cannot write to standard output: %s\n",
               std::strerror(err != 0 ? err : EIO));
  return 1;
}

// --memory-budget SIZE / --memory-budget=SIZE, taken out of the command's arguments
// (every command has it, so it is not in each command's option list).
void take_memory_budget(cli::Argv& rest) {
  for (std::size_t i = 0; i < rest.size(); ++i) {
    std::string value;
    std::size_t n = 0;
    if (rest[i] == "--memory-budget") {
      if (i + 1 >= rest.size()) throw cli::UsageError("option --memory-budget needs a value (e.g. 8G)");
      value = rest[i + 1];
      n = 2;
    } else if (rest[i].rfind("--memory-budget=", 0) == 0) {
      value = rest[i].substr(16);
      n = 1;
    } else {
      continue;
    }
    try {
      forcescape::io::set_memory_budget(forcescape::io::parse_memory_size(value));
    } catch (const std::invalid_argument& e) {
      throw cli::UsageError(std::string("--memory-budget: ") + e.what());
    }
    rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(i), rest.begin() + static_cast<std::ptrdiff_t>(i + n));
    --i;
  }
}

// The input a message should name when the engine's does not (issue 14.6: "out of
// memory", "wasserstein: point with birth < death", "cannot create std::vector larger
// than max_size()" named no file). Candidates are the arguments that exist on disk (not
// the value of an --out-like option), the first of them is the one named; a message that
// already names one of them (in full or by its file name) is left as it is.
std::string input_prefix(const cli::Argv& rest, const std::string& message) {
  // A message that starts with a file ("<path>: ..." or "<path>:<line>: ..."): named.
  if (const auto colon = message.find(':'); colon != std::string::npos && colon > 0) {
    struct stat st {};
    if (lstat(message.substr(0, colon).c_str(), &st) == 0) return "";
  }
  std::vector<std::string> inputs;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const std::string& a = rest[i];
    if (a.empty() || a[0] == '-') continue;
    // Any argument the message names (an output, a missing file): it says where already.
    const auto slash = a.find_last_of('/');
    const std::string base = slash == std::string::npos ? a : a.substr(slash + 1);
    if (a.size() > 2 && (message.find(a) != std::string::npos ||
                         (base.size() > 2 && message.find(base) != std::string::npos)))
      return "";
    if (i > 0 && (rest[i - 1] == "--out" || rest[i - 1] == "--matching" || rest[i - 1] == "--report" ||
                  rest[i - 1] == "--preview-dir"))
      continue;
    struct stat st {};
    if (stat(a.c_str(), &st) == 0 && (S_ISREG(st.st_mode) || S_ISDIR(st.st_mode))) inputs.push_back(a);
  }
  if (inputs.empty()) return "";
  return inputs.front() + ": ";
}

int run(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  std::string name = argv[1];
  if (name == "--version") {
    std::printf("forcescape %s\n", forcescape::version);
    return 0;
  }
  for (const Command& c : kCommands) {
    if (name != c.name) continue;
    if (c.kind != nullptr && (argc < 3 || std::strcmp(argv[2], c.kind) != 0)) continue;
#ifndef FORCESCAPE_CLI_FULL
    if (c.needs_full) return exec_full_binary(c.name, argv);
#endif
    cli::Argv rest(argv + (c.kind ? 3 : 2), argv + argc);
    try {
      take_memory_budget(rest);
      return c.run(rest);
    } catch (const cli::UsageError& e) {
      std::fprintf(stderr, "forcescape %s: %s\n", c.name, e.what());
      return 2;
    } catch (const forcescape::io::InputError& e) {
      std::fprintf(stderr, "forcescape %s: %s%s\n", c.name, input_prefix(rest, e.what()).c_str(), e.what());
      return 1;
    } catch (const std::bad_alloc& e) {
      // One line: the input, and what was being built when the engine says so
      // (forcescape::common::OutOfMemory).
      const bool said = dynamic_cast<const forcescape::common::OutOfMemory*>(&e) != nullptr;
      const std::string what = said ? e.what() : "out of memory";
      std::fprintf(stderr, "forcescape %s: %s%s\n", c.name, input_prefix(rest, what).c_str(), what.c_str());
      return 1;
    } catch (const std::length_error& e) {
      // "cannot create std::vector larger than max_size()": a size from the input.
      std::fprintf(stderr, "forcescape %s: %sout of memory (a size from the input is too large: %s)\n", c.name,
                   input_prefix(rest, "").c_str(), e.what());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "forcescape %s: %s%s\n", c.name, input_prefix(rest, e.what()).c_str(), e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "forcescape: unknown command '%s' (forcescape --help lists them)\n",
               name.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  // Past `ulimit -f` a write fails with EFBIG, reported like any full disk, instead of
  // the default SIGXFSZ killing the process with the output half written.
  std::signal(SIGXFSZ, SIG_IGN);
  return finish_stdout(run(argc, argv));
}
