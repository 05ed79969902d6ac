// Out of memory is one line and exit 1, never std::terminate (issue 14): the engine
// says what it was building and about how much it needs, on whichever thread the
// allocation failed; `forcescape-cv diagram image` under a small RLIMIT_AS (in a forked
// child) prints one line naming the file, on a real frame and on a synthetic one.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <functional>
#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "forcescape/common/out_of_memory.hpp"
#include "forcescape/imaging/image_io.hpp"
#include "forcescape/synthetic/packing.hpp"
#include "forcescape/synthetic/photoelastic.hpp"
#include "forcescape/topology/cubical_persistence.hpp"

namespace fc = forcescape::common;
namespace ft = forcescape::topology;
namespace fsyn = forcescape::synthetic;
namespace stdfs = std::filesystem;

namespace {

std::size_t address_space_bytes() {
  std::ifstream in("/proc/self/statm");
  std::size_t pages = 0;
  in >> pages;
  return pages * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

struct ChildResult {
  bool exited = false;
  int code = -1, signal = 0;
  std::string out;  // what the child wrote to the pipe (its stderr for exec)
};

// Runs f in a forked child whose address space is limited to `limit` bytes (0: now +
// `margin`). f returns the text to report and its exit code.
ChildResult in_limited_child(std::size_t limit, std::size_t margin,
                             const std::function<int(int fd)>& f) {
  int fd[2];
  if (pipe(fd) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    rlimit r{};
    r.rlim_cur = r.rlim_max = limit ? limit : address_space_bytes() + margin;
    setrlimit(RLIMIT_AS, &r);
    _exit(f(fd[1]));
  }
  close(fd[1]);
  ChildResult res;
  char buf[4096];
  for (ssize_t n; (n = read(fd[0], buf, sizeof buf)) > 0;) res.out.append(buf, static_cast<std::size_t>(n));
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  res.exited = WIFEXITED(status);
  res.code = res.exited ? WEXITSTATUS(status) : -1;
  res.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  return res;
}

void say(int fd, const std::string& s) {
  const ssize_t w = write(fd, s.data(), s.size());
  (void)w;
}

std::vector<std::uint8_t> frame(std::int64_t side) {
  fsyn::PackingOptions po;
  po.n_particles = side * side / 500;
  fsyn::PhotoelasticOptions ro;
  ro.width = ro.height = side;
  return fsyn::render_photoelastic(fsyn::disk_packing_2d(po), ro).pixels;
}

// The engine's message, whichever pass (thread) ran out.
void expect_engine_message(const std::vector<std::uint8_t>& v, std::int64_t nx, std::int64_t ny,
                           std::int64_t nz, ft::DimSet dims, unsigned threads,
                           const std::string& expected) {
  const ChildResult r = in_limited_child(0, std::size_t(24) << 20, [&](int fd) {
    ft::CubicalOptions o;
    o.dims = dims;
    o.threads = threads;
    try {
      const auto d = ft::cubical_persistence(ft::GridView<std::uint8_t>{v.data(), nx, ny, nz}, o);
      say(fd, "no failure: " + std::to_string(d.points.size()) + " points");
      return 3;
    } catch (const fc::OutOfMemory& e) {
      say(fd, e.what());
      return 1;
    } catch (const std::exception& e) {
      say(fd, std::string("other exception: ") + e.what());
      return 2;
    }
  });
  ASSERT_TRUE(r.exited) << "signal " << r.signal << ": " << r.out;
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(r.out.rfind(expected, 0), 0u) << r.out;
  EXPECT_NE(r.out.find("(needs ~"), std::string::npos) << r.out;
}

TEST(OutOfMemory, EngineSaysWhatItWasBuilding2D) {
  const auto v = frame(2048);
  for (unsigned threads : {1u, 2u})
    expect_engine_message(v, 2048, 2048, 1, {0, 1}, threads,
                          "out of memory building the cubical complex of 2048x2048 pixels");
  expect_engine_message(v, 2048, 2048, 1, {0}, 2,
                        "out of memory building the cubical complex of 2048x2048 pixels");
}

TEST(OutOfMemory, EngineSaysWhatItWasBuilding3D) {
  std::vector<std::uint8_t> v(std::size_t(160) * 160 * 160);
  std::uint64_t x = 5;
  for (auto& b : v) b = static_cast<std::uint8_t>((x = x * 6364136223846793005ull + 1) >> 56);
  for (unsigned threads : {1u, 2u})
    expect_engine_message(v, 160, 160, 160, {0, 1, 2}, threads,
                          "out of memory building the cubical complex of 160x160x160 voxels");
}

TEST(OutOfMemory, MessageFormat) {
  EXPECT_EQ(fc::out_of_memory_message("the cubical complex of 900x840 pixels", 120e6),
            "out of memory building the cubical complex of 900x840 pixels (needs ~120 MB)");
  EXPECT_EQ(fc::out_of_memory_message("x", 3.2e9), "out of memory building x (needs ~3.2 GB)");
  EXPECT_EQ(fc::out_of_memory_message("x", 0), "out of memory building x");
}

// `forcescape-cv diagram image FILE` (default dims 0,1) under address-space limits from
// 460 MB down to 100 MB: every run exits 0 or exits 1 with one line on stderr (never a
// signal: std::terminate is SIGABRT, exit 134), and at some limit that line names the
// file and the complex being built. A limit is skipped when the same command with
// --dims 0 (same decoding, a smaller complex) does not succeed: there the program cannot
// load its image codecs (libgdcm, a dependency of OpenCV's imgcodecs, throws bad_alloc
// from a static initialiser inside dlopen, which no handler of ours can catch).
void scan_limits(const std::string& file, const std::string& built) {
  auto run = [&](std::size_t limit, std::vector<std::string> args) {
    return in_limited_child(limit, 0, [&](int fd) {
      dup2(fd, 2);
      const int null = ::open("/dev/null", O_WRONLY);
      dup2(null, 1);
      std::vector<char*> argv{const_cast<char*>(FORCESCAPE_CV_EXE)};
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(FORCESCAPE_CV_EXE, argv.data());
      return 127;
    });
  };
  int failures = 0, named = 0, scanned = 0;
  for (std::size_t mb = 460; mb >= 100; mb -= 6) {
    const std::size_t limit = mb << 20;
    if (run(limit, {"diagram", "image", file, "--dims", "0", "--out", "/dev/null"}).code != 0) continue;
    ++scanned;
    const ChildResult r = run(limit, {"diagram", "image", file, "--out", "/dev/null"});
    ASSERT_TRUE(r.exited) << mb << " MB: killed by signal " << r.signal << ": " << r.out;
    if (r.code == 0) continue;
    ++failures;
    EXPECT_EQ(r.code, 1) << mb << " MB: " << r.out;
    ASSERT_FALSE(r.out.empty()) << mb << " MB";
    EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << mb << " MB, not one line: " << r.out;
    const std::string want = file + ": out of memory building " + built + " (needs ~";
    if (r.out.find(want) != std::string::npos) ++named;
  }
  EXPECT_GT(scanned, 0) << "the program could not start at any limit";
  EXPECT_GT(failures, 0) << "no limit made the command run out of memory";
  EXPECT_GT(named, 0) << "no out-of-memory line said: " << file << ": out of memory building " << built;
}

TEST(OutOfMemory, DiagramImageOfARealFrameIsOneLine) {
  const std::string file = std::string(FORCESCAPE_SHARED_DATA) + "/photoelastic/pegs2_step09/Step09-0001.jpg";
  if (!stdfs::exists(file)) {
    if (const char* r = std::getenv("FORCESCAPE_REQUIRE_DATA"); r && std::string(r) == "1")
      FAIL() << file << " is missing";
    GTEST_SKIP() << file << " is missing";
  }
  const auto dir = stdfs::temp_directory_path() / ("forcescape_oom_real_" + std::to_string(getpid()));
  stdfs::create_directories(dir);
  const std::string copy = (dir / "Step09-0001.jpg").string();
  stdfs::copy_file(file, copy);
  scan_limits(copy, "the cubical complex of 900x840 pixels");
  stdfs::remove_all(dir);
}

TEST(OutOfMemory, DiagramImageOfASyntheticFrameIsOneLine) {
  const auto dir = stdfs::temp_directory_path() / ("forcescape_oom_" + std::to_string(getpid()));
  stdfs::create_directories(dir);
  const std::string file = (dir / "frame_1200.png").string();
  forcescape::imaging::GreyImage g;
  g.width = g.height = 1200;
  g.bits = 8;
  g.u8 = frame(1200);
  forcescape::imaging::write_png(file, g);
  scan_limits(file, "the cubical complex of 1200x1200 pixels");
  stdfs::remove_all(dir);
}

// Out of memory in a run's frame names the frame file and its number (issue 14: the line
// named only the run description). Three 1200^2 frames; limits 12 MB apart from 460 MB
// down: every failure is one line, exit 1, never a signal, and at least one names a frame
// ("frame_000K.png: frame K: out of memory").
TEST(OutOfMemory, RunNamesTheFrame) {
  const auto dir = stdfs::temp_directory_path() / ("forcescape_oom_run_" + std::to_string(getpid()));
  stdfs::create_directories(dir / "frames");
  for (int k = 0; k < 3; ++k) {
    forcescape::imaging::GreyImage g;
    g.width = g.height = 1200;
    g.bits = 8;
    g.u8 = frame(1200);
    g.u8[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(k);  // three different files
    forcescape::imaging::write_png((dir / "frames" / ("frame_000" + std::to_string(k) + ".png")).string(), g);
  }
  const std::string desc = (dir / "run.toml").string();
  {
    std::ofstream f(desc);
    f << "[run]\nstore = \"s.h5\"\n[frames]\nsource = \"frames/\"\n[compute]\ndims = [0, 1]\nmeasures = [\"tp\"]\n";
  }
  int failures = 0, named = 0;
  for (std::size_t mb = 460; mb >= 100; mb -= 12) {
    const ChildResult r = in_limited_child(mb << 20, 0, [&](int fd) {
      dup2(fd, 2);
      const int null = ::open("/dev/null", O_WRONLY);
      dup2(null, 1);
      std::vector<std::string> args{FORCESCAPE_CV_EXE, "run", desc, "--quiet", "--restart", "--threads", "1",
                                    "--memory-budget", "100G"};
      std::vector<char*> argv;
      for (auto& x : args) argv.push_back(x.data());
      argv.push_back(nullptr);
      execv(FORCESCAPE_CV_EXE, argv.data());
      return 127;
    });
    ASSERT_TRUE(r.exited) << mb << " MB: killed by signal " << r.signal << ": " << r.out;
    if (r.code == 0) continue;
    ++failures;
    EXPECT_EQ(r.code, 1) << mb << " MB: " << r.out;
    EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << mb << " MB, not one line: " << r.out;
    for (int k = 0; k < 3; ++k)
      if (r.out.find("frame_000" + std::to_string(k) + ".png: frame " + std::to_string(k) + ": out of memory") !=
          std::string::npos)
        ++named;
  }
  EXPECT_GT(failures, 0) << "no limit made the run run out of memory";
  EXPECT_GT(named, 0) << "no out-of-memory line named the frame";
  stdfs::remove_all(dir);
}

// Out of memory inside `series dem` names the dump file and the timestep (issue 14: the
// line named no frame, where the run's budget refusal does). A dump pair whose second
// frame holds a 30,000-edge random network (~25,000 H1 classes); the address-space limit
// at which the whole series just succeeds is found by bisection, then limits below it,
// 128 KB apart over 6 MB, make the series fail while reading that frame or while building
// its flag complex: every failure is one line, exit 1, naming c.dump and the frame, and
// at least one names the complex and its timestep. (A limit below what the program needs
// to start is not ours to word: lines that do not start "forcescape series:" are only
// counted.)
TEST(OutOfMemory, SeriesDemNamesTheDumpAndTheTimestep) {
  const auto dir = stdfs::temp_directory_path() / ("forcescape_oom_dem_" + std::to_string(getpid()));
  stdfs::create_directories(dir);
  const std::string atoms = (dir / "a.dump").string(), contacts = (dir / "c.dump").string();
  const int n = 3000;
  {
    std::ofstream a(atoms);
    for (int ts : {0, 1000}) {
      a << "ITEM: TIMESTEP\n" << ts << "\nITEM: NUMBER OF ATOMS\n" << n
        << "\nITEM: BOX BOUNDS pp pp pp\n0 60\n0 60\n0 1\nITEM: ATOMS id x y z\n";
      for (int i = 1; i <= n; ++i) a << i << ' ' << i % 53 << ' ' << i / 53 << " 0\n";
    }
    std::ofstream c(contacts);
    c << "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n3\nITEM: BOX BOUNDS pp pp pp\n0 60\n0 60\n0 1\n"
         "ITEM: ENTRIES c1 c2 c3\n1 2 1\n2 3 2\n1 3 3\n";
    std::mt19937_64 rng(3);
    std::set<std::pair<int, int>> pairs;
    while (pairs.size() < 30000) {
      const int i = static_cast<int>(rng() % n) + 1, j = static_cast<int>(rng() % n) + 1;
      if (i != j) pairs.insert({std::min(i, j), std::max(i, j)});
    }
    c << "ITEM: TIMESTEP\n1000\nITEM: NUMBER OF ENTRIES\n" << pairs.size()
      << "\nITEM: BOX BOUNDS pp pp pp\n0 60\n0 60\n0 1\nITEM: ENTRIES c1 c2 c3\n";
    int k = 0;
    for (const auto& [i, j] : pairs) c << i << ' ' << j << ' ' << 1 + (k++ * 7919) % 1000 << '\n';
  }
  auto run = [&](std::size_t limit) {
    return in_limited_child(limit, 0, [&](int fd) {
      dup2(fd, 2);
      const int null = ::open("/dev/null", O_WRONLY);
      dup2(null, 1);
      std::vector<std::string> args{FORCESCAPE_CV_EXE, "series", "dem", "--atoms", atoms, "--contacts", contacts,
                                    "--columns", "id1=1,id2=2,fn=3", "--memory-budget", "100G",
                                    "--out", (dir / "o.csv").string()};
      std::vector<char*> argv;
      for (auto& x : args) argv.push_back(x.data());
      argv.push_back(nullptr);
      execv(FORCESCAPE_CV_EXE, argv.data());
      return 127;
    });
  };
  std::size_t lo = std::size_t(8) << 20, hi = std::size_t(1) << 30;  // fails at lo, succeeds at hi
  ASSERT_EQ(run(hi).code, 0) << run(hi).out;
  while (hi - lo > (std::size_t(64) << 10)) {
    const std::size_t mid = lo + (hi - lo) / 2;
    (run(mid).code == 0 ? hi : lo) = mid;
  }
  int ours = 0, framed = 0, built = 0;
  for (std::size_t limit = hi - (std::size_t(128) << 10); limit + (std::size_t(6) << 20) > hi; limit -= std::size_t(128) << 10) {
    const ChildResult r = run(limit);
    ASSERT_TRUE(r.exited) << (limit >> 10) << " KB: killed by signal " << r.signal << ": " << r.out;
    if (r.code == 0) continue;
    if (r.out.rfind("forcescape series: ", 0) != 0) continue;  // could not start
    ++ours;
    EXPECT_EQ(r.code, 1) << (limit >> 10) << " KB: " << r.out;
    EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << (limit >> 10) << " KB, not one line: " << r.out;
    if (r.out.rfind("forcescape series: " + contacts + ": timestep 1000: out of memory", 0) == 0 ||
        r.out == "forcescape series: " + contacts + ": the frame after timestep 0: out of memory\n")
      ++framed;
    else
      ADD_FAILURE() << (limit >> 10) << " KB: the line names no frame: " << r.out;
    if (r.out == "forcescape series: " + contacts +
                     ": timestep 1000: out of memory building the flag complex of 30000 edges (dims 0,1)\n")
      ++built;
  }
  EXPECT_GT(ours, 0) << "no limit below " << (hi >> 10) << " KB made the series fail with a line of its own";
  EXPECT_EQ(framed, ours);
  EXPECT_GT(built, 0) << "no limit made the flag complex of timestep 1000 run out of memory";
  stdfs::remove_all(dir);
}

}  // namespace
