// io::OutputFile (every plain output of the command line) and the interrupt flag:
// written aside and renamed only after every write, the fsync and the close succeeded;
// a full disk (/dev/full, RLIMIT_FSIZE as `ulimit -f` sets it) or a missing folder is one
// OutputError naming the file and strerror, and the previous file stays as it was.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "forcescape/io/interrupt.hpp"
#include "forcescape/io/output_file.hpp"

namespace fio = forcescape::io;
namespace fsys = std::filesystem;

namespace {

class TempDir {
 public:
  TempDir() {
    path_ = fsys::temp_directory_path() /
            ("forcescape_output_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fsys::remove_all(path_);
    fsys::create_directories(path_);
  }
  ~TempDir() { fsys::remove_all(path_); }
  std::string path(const std::string& name) const { return (path_ / name).string(); }
  // Every name in the folder, sorted: a temporary left behind shows up here.
  std::string listing() const {
    std::set<std::string> names;
    for (const auto& e : fsys::directory_iterator(path_)) names.insert(e.path().filename().string());
    std::string out;
    for (const auto& n : names) out += n + " ";
    return out;
  }

 private:
  fsys::path path_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// The message of the OutputError thrown by f, or "" (and a failure).
template <class F>
std::string output_error(F&& f) {
  try {
    f();
  } catch (const fio::OutputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected OutputError, got: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected OutputError, nothing thrown";
  return "";
}

}  // namespace

TEST(OutputFile, CommitReplacesTheTargetAndLeavesNoTemporary) {
  TempDir t;
  const auto p = t.path("out.csv");
  spit(p, "previous\n");
  {
    fio::OutputFile f(p);
    f.write("a,b\n");
    f.stream() << 1 << ',' << 2.5 << '\n';
    EXPECT_EQ(slurp(p), "previous\n") << "the target changes only at commit";
    f.commit();
  }
  EXPECT_EQ(slurp(p), "a,b\n1,2.5\n");
  EXPECT_EQ(t.listing(), "out.csv ");
}

TEST(OutputFile, WithoutCommitThePreviousFileStaysAndTheTemporaryGoes) {
  TempDir t;
  const auto p = t.path("out.csv");
  spit(p, "previous\n");
  {
    fio::OutputFile f(p);
    f.write(std::string(200000, 'x'));  // past the buffer: really written to the temporary
  }
  EXPECT_EQ(slurp(p), "previous\n");
  EXPECT_EQ(t.listing(), "out.csv ");
  {
    fio::OutputFile f(t.path("new.csv"));  // no previous file: none afterwards
    f.write("x\n");
  }
  EXPECT_EQ(t.listing(), "out.csv ");
}

TEST(OutputFile, LargeOutputIsWrittenWhole) {
  TempDir t;
  std::string big;
  for (int i = 0; i < 100000; ++i) big += std::to_string(i) + '\n';
  fio::OutputFile f(t.path("big.csv"));
  for (std::size_t i = 0; i < big.size(); i += 7000) f.write(std::string_view(big).substr(i, 7000));
  f.commit();
  EXPECT_EQ(slurp(t.path("big.csv")), big);
}

TEST(OutputFile, DevFullIsOneErrorNamingTheFileAndTheReason) {
  // A character device is written in place (never renamed over), every write checked.
  const std::string msg = output_error([] {
    fio::OutputFile f("/dev/full");
    f.write("timestep,tp0\n1,0.5\n");
    f.commit();
  });
  EXPECT_EQ(msg, "/dev/full: write failed: No space left on device");
  struct stat st {};
  ASSERT_EQ(::stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  // The same through the stream interface (diagram CSV, series rows).
  const std::string msg2 = output_error([] {
    fio::OutputFile f("/dev/full");
    f.stream() << std::string(300000, 'y');
    f.commit();
  });
  EXPECT_EQ(msg2, "/dev/full: write failed: No space left on device");
}

TEST(OutputFile, FileSizeLimitIsEfbigAndThePreviousFileStays) {
  // What `ulimit -f` does to a command: with SIGXFSZ ignored (cli/main.cpp) a write past
  // the limit fails with EFBIG instead of killing the process.
  TempDir t;
  const auto p = t.path("out.csv");
  spit(p, "previous\n");
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 10 * 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string msg = output_error([&] {
    fio::OutputFile f(p);
    for (int i = 0; i < 1000; ++i) f.write(std::string(99, 'r') + '\n');
    f.commit();
  });
  ::setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_EQ(msg, p + ": write failed: File too large");
  EXPECT_EQ(slurp(p), "previous\n");
  EXPECT_EQ(t.listing(), "out.csv ");
}

TEST(OutputFile, MissingFolderOrAFolderAsTargetIsOneError) {
  TempDir t;
  const auto p = t.path("no/such/folder/out.csv");
  EXPECT_EQ(output_error([&] { fio::OutputFile f(p); }),
            p + ": cannot open for writing: No such file or directory");
  EXPECT_EQ(output_error([&] { fio::OutputFile f(t.path("")); }),
            t.path("") + ": cannot open for writing: Is a directory");
}

TEST(OutputFile, ReadOnlyFolderIsOneErrorAndThePreviousFileStays) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes into a 0555 folder (tests/cli covers it with a read-only mount)";
  TempDir t;
  const auto dir = t.path("ro");
  fsys::create_directories(dir);
  spit(dir + "/out.csv", "previous\n");
  ::chmod(dir.c_str(), 0555);
  const std::string msg = output_error([&] {
    fio::OutputFile f(dir + "/out.csv");
    f.write("new\n");
    f.commit();
  });
  ::chmod(dir.c_str(), 0755);
  EXPECT_EQ(msg, dir + "/out.csv: cannot open for writing: Permission denied");
  EXPECT_EQ(slurp(dir + "/out.csv"), "previous\n");
}

TEST(OutputFile, KeepsTheModeOfTheFileItReplaces) {
  TempDir t;
  const auto p = t.path("out.csv");
  spit(p, "previous\n");
  ::chmod(p.c_str(), 0640);
  fio::OutputFile f(p);
  f.write("new\n");
  f.commit();
  struct stat st {};
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);

  const mode_t mask = ::umask(022);
  ::umask(mask);
  fio::OutputFile g(t.path("fresh.csv"));
  g.commit();
  ASSERT_EQ(::stat(t.path("fresh.csv").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0666u & ~mask) << "a new file: as if opened in place, not mkstemp's 0600";
}

TEST(OutputFile, ASymlinkStaysAndTheFileItPointsToIsReplaced) {
  TempDir t;
  spit(t.path("real.csv"), "previous\n");
  fsys::create_symlink(t.path("real.csv"), t.path("link.csv"));
  fio::OutputFile f(t.path("link.csv"));
  f.write("new\n");
  f.commit();
  EXPECT_TRUE(fsys::is_symlink(t.path("link.csv")));
  EXPECT_EQ(slurp(t.path("real.csv")), "new\n");
  EXPECT_EQ(t.listing(), "link.csv real.csv ");
}

TEST(OutputFile, AFifoIsWrittenInPlace) {
  TempDir t;
  const auto p = t.path("pipe");
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = slurp(p); });
  {
    fio::OutputFile f(p);
    f.write("through the pipe\n");
    f.commit();
  }
  reader.join();
  EXPECT_EQ(got, "through the pipe\n");
  EXPECT_EQ(t.listing(), "pipe ");
}

TEST(Interrupt, FirstSignalOnlySetsTheFlag) {
  const std::atomic<bool>* stop = fio::install_interrupt_handler();
  ASSERT_NE(stop, nullptr);
  EXPECT_FALSE(stop->load());
  std::raise(SIGTERM);  // the process goes on
  EXPECT_TRUE(stop->load());
  EXPECT_EQ(fio::install_interrupt_handler(), stop);
}

TEST(Interrupt, SecondSignalEndsTheProcess) {
  EXPECT_EXIT(
      {
        fio::install_interrupt_handler();
        std::raise(SIGINT);
        std::raise(SIGINT);
        std::_Exit(0);  // not reached
      },
      ::testing::KilledBySignal(SIGINT), "");
}
