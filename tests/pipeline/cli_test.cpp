// The command-line front end of the main job: `forcescape demo` (the README's first
// command), `forcescape run` (plan, dry run, errors, kill and resume), `forcescape
// export`, the store read with h5py as docs/store.md shows, and the report rendered by
// headless Chromium (the screenshot must show plots, not a blank page).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <regex>
#include <thread>

#include "forcescape/common/split.hpp"
#include "forcescape/imaging/image_io.hpp"
#include "forcescape/pipeline/store.hpp"
#include "forcescape/pipeline/store_layout.hpp"
#include "support.hpp"
#include "../support/require.hpp"

namespace {

const std::string kExe = FORCESCAPE_EXE;

// The demo once for the suite (small, to keep the tests quick).
const fs::path& demo_dir() {
  static const fs::path dir = [] {
    // One directory per process: ctest runs each TEST in its own process, in parallel,
    // and a shared directory was removed by one test while another read it.
    fs::path d = fs::temp_directory_path() / "forcescape_pipeline_tests" /
                 ("cli_demo_" + std::to_string(::getpid()));
    fs::remove_all(d);
    return d;
  }();
  return dir;
}

std::string demo_output() {
  static std::string out;
  static int rc = -2;
  if (rc == -2) rc = run_shell(kExe + " demo --out '" + demo_dir().string() + "' --frames 120 --size 128", &out);
  EXPECT_EQ(rc, 0) << out;
  return out;
}

}  // namespace

TEST(CliDemo, WritesStoreAndReportAndPrintsThePeak) {
  const auto out = demo_output();
  EXPECT_TRUE(fs::exists(demo_dir() / "demo.h5"));
  EXPECT_TRUE(fs::exists(demo_dir() / "report.html"));
  EXPECT_NE(out.find("store:  " + (demo_dir() / "demo.h5").string()), std::string::npos) << out;
  EXPECT_NE(out.find("report: " + (demo_dir() / "report.html").string()), std::string::npos);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("spring force vs TP0: r = ([-0-9.]+) at lag (-?[0-9]+) frames")))
      << out;
  // TP follows the spring force in the synthetic frames: strong, near lag 0.
  EXPECT_GT(std::stod(m[1]), 0.5);
  EXPECT_LE(std::abs(std::stoi(m[2])), 3);
  // The printed peak is the stored one.
  forcescape::pipeline::Store s((demo_dir() / "demo.h5").string(), forcescape::pipeline::Store::Mode::read);
  EXPECT_EQ(s.attr_int("/correlation/force__tp0", "peak_lag"), std::stoi(m[2]));
}

TEST(CliDemo, DefaultOutputFolder) {
  const auto dir = scratch_dir();
  std::string out;
  ASSERT_EQ(run_shell("cd '" + dir.string() + "' && " + kExe + " demo --frames 60 --size 64 --quiet", &out), 0) << out;
  EXPECT_TRUE(fs::exists(dir / "forcescape-demo" / "demo.h5"));
  EXPECT_TRUE(fs::exists(dir / "forcescape-demo" / "report.html"));
}

TEST(CliRun, DryRunPrintsThePlanOnly) {
  demo_output();
  const auto dir = scratch_dir();
  auto text = read_text(demo_dir() / "demo.toml");
  text.replace(text.find("store = \"demo.h5\""), 17, "store = \"" + (dir / "dry.h5").string() + "\"");
  text.replace(text.find("source = \"frames/\""), 18, "source = \"" + (demo_dir() / "frames").string() + "/\"");
  text.replace(text.find("file = \"slider.csv\""), 19, "file = \"" + (demo_dir() / "slider.csv").string() + "\"");
  text.replace(text.find("file = \"slider.csv\""), 19, "file = \"" + (demo_dir() / "slider.csv").string() + "\"");
  write_text(dir / "dry.toml", text);
  std::string out;
  ASSERT_EQ(run_shell(kExe + " run '" + (dir / "dry.toml").string() + "' --dry-run", &out), 0) << out;
  EXPECT_NE(out.find("persistence dims 0,1"), std::string::npos) << out;
  EXPECT_NE(out.find("heat map"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "dry.h5"));
}

TEST(CliRun, BadDescriptionIsOneLineWithFileAndLine) {
  const auto dir = scratch_dir();
  write_text(dir / "bad.toml", "[run]\nstore = \"x.h5\"\n[frames]\nsource = \"f/\"\nrate = \"fast\"\n");
  std::string out;
  EXPECT_EQ(run_shell(kExe + " run '" + (dir / "bad.toml").string() + "'", &out), 1);
  EXPECT_NE(out.find("bad.toml:5: frames.rate must be a number"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  write_text(dir / "nofr.toml", "[run]\nstore = \"x.h5\"\n[frames]\nsource = \"missing/\"\n");
  EXPECT_EQ(run_shell(kExe + " run '" + (dir / "nofr.toml").string() + "'", &out), 1);
  EXPECT_NE(out.find("missing"), std::string::npos) << out;
  EXPECT_EQ(run_shell(kExe + " run", &out), 2);
  EXPECT_EQ(run_shell(kExe + " run a.toml --bogus", &out), 2);
}

TEST(CliRun, KilledHalfwayAndResumedGivesTheSameStore) {
  const auto dir = scratch_dir();
  // A demo big enough to be killed in the middle; then the same run uninterrupted.
  std::string out;
  ASSERT_EQ(run_shell(kExe + " demo --out '" + (dir / "a").string() + "' --frames 200 --size 128 --quiet", &out), 0) << out;
  // A smaller analysis than the demo's keeps the four runs below quick.
  auto text = read_text(dir / "a" / "demo.toml");
  text.replace(text.find("heatmap = [0, 90]"), 17, "heatmap = [0, 30]");
  text.replace(text.find("surrogates = 99"), 15, "surrogates = 19");
  write_text(dir / "a" / "demo.toml", text);
  const std::string desc = (dir / "a" / "demo.toml").string();

  fs::remove(dir / "a" / "demo.h5");  // the demo's own complete store must not be polled
  // Polling the store being written (demo.h5.partial: demo.h5 appears only when the run is
  // complete): HDF5 would refuse to open a file another process holds for writing (its
  // file lock); the run flushes after every chunk, so the frames_done marker read here is
  // one the run has written.
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 1);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(kExe.c_str(), kExe.c_str(), "run", desc.c_str(), "--restart", "--quiet", "--threads", "1",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until some frames are stored, then SIGTERM.
  bool killed = false;
  for (int i = 0; i < 600; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) break;  // finished before we could kill it
    try {
      forcescape::pipeline::Store s((dir / "a" / "demo.h5.partial").string(), forcescape::pipeline::Store::Mode::read);
      const auto done = forcescape::pipeline::frames_done(s);
      // Killed while frames are computed or, on a fast machine, in the analysis after them.
      if (done >= 48 && s.attr_int("/", "complete") == 0) {
        kill(pid, SIGTERM);
        killed = true;
        break;
      }
    } catch (...) {
    }
  }
  int status = 0;
  if (killed) waitpid(pid, &status, 0);
  unsetenv("HDF5_USE_FILE_LOCKING");
  ASSERT_TRUE(killed) << "the run finished before it could be interrupted";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  std::int64_t stored = 0;
  EXPECT_FALSE(fs::exists(dir / "a" / "demo.h5"));
  {
    forcescape::pipeline::Store s((dir / "a" / "demo.h5.partial").string(), forcescape::pipeline::Store::Mode::read);
    stored = forcescape::pipeline::frames_done(s);
    EXPECT_EQ(s.attr_int("/", "complete"), 0);
  }
  EXPECT_GT(stored, 0);
  EXPECT_LE(stored, 200);
  ASSERT_EQ(run_shell(kExe + " run '" + desc + "'", &out), 0) << out;
  EXPECT_NE(out.find("resuming"), std::string::npos) << out;
  EXPECT_NE(out.find("run: " + std::to_string(200 - stored) + " frames computed, " + std::to_string(stored) +
                     " found in the store"),
            std::string::npos)
      << out;

  // The uninterrupted run of the same description in another folder.
  fs::create_directories(dir / "b");
  fs::copy(dir / "a" / "frames", dir / "b" / "frames");
  fs::copy_file(dir / "a" / "slider.csv", dir / "b" / "slider.csv");
  write_text(dir / "b" / "demo.toml", text);
  ASSERT_EQ(run_shell(kExe + " run '" + (dir / "b" / "demo.toml").string() + "' --quiet", &out), 0) << out;
  auto ea = export_contents(dir / "a" / "demo.h5", dir / "ea");
  auto eb = export_contents(dir / "b" / "demo.h5", dir / "eb");
  ea.erase("inputs.csv");  // names the two folders' files; their checksums are compared below
  eb.erase("inputs.csv");
  expect_same_exports(ea, eb);
  forcescape::pipeline::Store sa((dir / "a" / "demo.h5").string(), forcescape::pipeline::Store::Mode::read);
  forcescape::pipeline::Store sb((dir / "b" / "demo.h5").string(), forcescape::pipeline::Store::Mode::read);
  EXPECT_EQ(sa.read<std::uint32_t>("/frames/crc32"), sb.read<std::uint32_t>("/frames/crc32"));
  EXPECT_EQ(sa.read_string("/run/description"), sb.read_string("/run/description"));

  // At the same path the killed-and-resumed store is the uninterrupted one, byte for byte.
  const auto resumed = read_text(dir / "a" / "demo.h5");
  ASSERT_EQ(run_shell(kExe + " run '" + desc + "' --restart --quiet", &out), 0) << out;
  EXPECT_TRUE(read_text(dir / "a" / "demo.h5") == resumed) << "resumed store differs from an uninterrupted run";
}

TEST(CliExport, WritesCsvThatReadsBack) {
  demo_output();
  const auto dir = scratch_dir();
  std::string out;
  ASSERT_EQ(run_shell(kExe + " export '" + (demo_dir() / "demo.h5").string() + "' --out '" + dir.string() + "'", &out), 0) << out;
  for (const char* f : {"series.csv", "diagrams.csv", "heatmap_dim0.csv", "correlations.csv",
                        "correlation_force__tp0.csv", "events.csv", "aligned_tp0.csv", "inputs.csv", "run.toml"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const auto series = read_text(dir / "series.csv");
  EXPECT_EQ(series.rfind("frame,index,time,file,mean_lifespan0,mean_lifespan1,n0,n1,tp0,tp1,w2_0,w2_1,force,velocity\n", 0), 0u)
      << series.substr(0, 200);
  EXPECT_EQ(std::count(series.begin(), series.end(), '\n'), 121);
  // The diagram CSV is the contract's format: `forcescape distance` reads it.
  ASSERT_EQ(run_shell(kExe + " distance '" + (dir / "diagrams.csv").string() + "' '" +
                          (dir / "diagrams.csv").string() + "' --dim 0", &out), 0) << out;
  EXPECT_EQ(std::stod(out), 0.0);
  EXPECT_EQ(run_shell(kExe + " export /nonexistent.h5 --out '" + dir.string() + "'", &out), 1);
  EXPECT_NE(out.find("/nonexistent.h5: no such store"), std::string::npos) << out;
}

// One table, every path (issue 15): the run's stored events, exported, are the rows
// `forcescape events` writes for the same velocity and time columns.
TEST(CliExport, EventsTableIsTheEventsCommandsTable) {
  demo_output();
  const auto dir = scratch_dir();
  std::string out;
  ASSERT_EQ(run_shell(kExe + " export '" + (demo_dir() / "demo.h5").string() + "' --out '" + dir.string() + "'", &out), 0) << out;
  ASSERT_EQ(run_shell(kExe + " events '" + (dir / "series.csv").string() +
                          "' --column velocity --time-column time --out '" + (dir / "cli_events.csv").string() +
                          "' 2>/dev/null", &out), 0) << out;
  const auto stored = read_text(dir / "events.csv"), cli = read_text(dir / "cli_events.csv");
  EXPECT_EQ(stored.rfind("event,start,end,peak,start_time,end_time,duration,size,peak_velocity,truncated\n", 0), 0u)
      << stored.substr(0, 200);
  EXPECT_GT(std::count(stored.begin(), stored.end(), '\n'), 1) << "the demo has slip events";
  EXPECT_EQ(stored, cli);
}

// [events] raw, merge_fraction, min_size_fraction reach the run's detector (issue 16.4):
// the demo's description with raw = true stores what `events --raw` gives, and with
// min_size_fraction = 1 what `events --min-size-fraction 1` gives: the largest of the
// demo's two slips alone.
TEST(CliRun, EventsKeysAreTheEventsCommandsOptions) {
  demo_output();
  const std::string text = read_text(demo_dir() / "demo.toml");
  for (const auto& [key, option] : {std::pair<std::string, std::string>{"raw = true", "--raw"},
                                    {"min_size_fraction = 1.0\nmerge_fraction = 0.2",
                                     "--min-size-fraction 1 --merge-fraction 0.2"}}) {
    // The demo's folder again (frames and signals linked, its store copied): only [events]
    // changes, so the run recomputes no frame (a second look), it only re-detects.
    const auto dir = scratch_dir();
    fs::create_directory_symlink(demo_dir() / "frames", dir / "frames");
    fs::create_symlink(demo_dir() / "slider.csv", dir / "slider.csv");
    fs::copy_file(demo_dir() / "demo.h5", dir / "demo.h5");
    std::string t = text;
    const auto ev = t.find("[events]\n");
    ASSERT_NE(ev, std::string::npos);
    t.insert(ev + 9, key + "\n");
    const auto desc = dir / "demo.toml";
    write_text(desc, t);
    std::string out;
    ASSERT_EQ(run_shell(kExe + " run '" + desc.string() + "' 2>&1", &out), 0) << out;
    EXPECT_NE(out.find("0 frames computed"), std::string::npos) << out;
    ASSERT_EQ(run_shell(kExe + " export '" + (dir / "demo.h5").string() + "' --out '" + (dir / "e").string() + "'", &out), 0)
        << out;
    ASSERT_EQ(run_shell(kExe + " events '" + (dir / "e" / "series.csv").string() + "' --column velocity --time-column time " +
                            option + " --out '" + (dir / "cli.csv").string() + "' 2>/dev/null", &out), 0)
        << out;
    const std::string stored = read_text(dir / "e" / "events.csv");
    EXPECT_EQ(stored, read_text(dir / "cli.csv")) << key;
    EXPECT_EQ(std::count(stored.begin(), stored.end(), '\n'), option == "--raw" ? 3 : 2) << key << ": " << stored;
  }
}

namespace {
// A CSV as columns by header name (fields kept as text; common::split_fields).
std::map<std::string, std::vector<std::string>> csv_columns(const std::string& text) {
  std::map<std::string, std::vector<std::string>> out;
  std::vector<std::string_view> names;
  bool header = true;
  for (const std::string_view line : forcescape::common::split_fields(text, '\n')) {
    if (line.empty()) continue;
    const auto fields = forcescape::common::split_fields(line, ',');
    if (header) names = fields;
    else
      for (std::size_t k = 0; k < fields.size() && k < names.size(); ++k)
        out[std::string(names[k])].emplace_back(fields[k]);
    header = false;
  }
  return out;
}
}  // namespace

namespace {
// Runs a DEM description whose [dem] table is `dem` with classical measures and dim 0,
// exports it, runs `measures ARGS`, and checks that every stored classical series is the
// measures command's column of that name, frame for frame. Returns how many compared.
int compare_run_with_measures(const fs::path& dir, const std::string& dem, const std::string& measures_args) {
  write_text(dir / "r.toml", "[run]\nstore = \"" + (dir / "r.h5").string() + "\"\n[dem]\n" + dem +
                                 "[compute]\ndims = [0]\nclassical = true\n");
  std::string out;
  EXPECT_EQ(run_shell(kExe + " run '" + (dir / "r.toml").string() + "' --quiet", &out), 0) << out;
  EXPECT_EQ(run_shell(kExe + " export '" + (dir / "r.h5").string() + "' --out '" + (dir / "e").string() + "'", &out), 0) << out;
  EXPECT_EQ(run_shell(kExe + " measures " + measures_args + " --out '" + (dir / "m.csv").string() + "' 2>/dev/null", &out), 0)
      << out;
  const auto stored = csv_columns(read_text(dir / "e" / "series.csv"));
  const auto cli = csv_columns(read_text(dir / "m.csv"));
  int compared = 0;
  for (const auto& [name, values] : stored) {
    if (name == "frame" || name == "index" || name == "time" || name == "file" || name == "timestep" ||
        name.rfind("n0", 0) == 0 || name.rfind("tp0", 0) == 0 || name.rfind("mean_lifespan0", 0) == 0)
      continue;
    auto it = cli.find(name);
    if (it == cli.end()) {
      ADD_FAILURE() << "stored series '" << name << "' is not a column of `measures`";
      continue;
    }
    EXPECT_EQ(values.size(), it->second.size()) << name;
    for (std::size_t i = 0; i < values.size() && i < it->second.size(); ++i) {
      if (values[i].empty() || it->second[i].empty())
        EXPECT_EQ(values[i].empty(), it->second[i].empty()) << name << " frame " << i;
      else
        EXPECT_EQ(std::stod(values[i]), std::stod(it->second[i])) << name << " frame " << i;
    }
    ++compared;
  }
  EXPECT_GT(stored.count("tp0"), 0u);
  return compared;
}
}  // namespace

// One table, every path (issue 15): the classical measures a DEM run stores are the
// columns `forcescape measures dem` writes for the same frames, value for value.
TEST(CliExport, ClassicalMeasuresInTheStoreAreTheMeasuresCommandsColumns) {
  const fs::path data = fs::path(FORCESCAPE_SHARED_DATA) / "dem" / "B_shear";
  if (!fs::exists(data / "B_shear_particles.dump")) FORCESCAPE_MISSING_DATA() << "no shared DEM data at " << data;
  const std::string atoms = (data / "B_shear_particles.dump").string(), contacts = (data / "B_shear_contacts.dump").string();
  const std::string columns = "id1=2,id2=3,fn=5,fnx=6,fny=7,fnz=8,ftx=9,fty=10,ftz=11,ft=12";
  EXPECT_EQ(compare_run_with_measures(scratch_dir(),
                                      "atoms = \"" + atoms + "\"\ncontacts = \"" + contacts + "\"\ncolumns = \"" + columns +
                                          "\"\nwall_types = [3, 4]\nmu = 0.5\n",
                                      "dem --atoms '" + atoms + "' --contacts '" + contacts + "' --columns " + columns +
                                          " --wall-types 3,4 --mu 0.5"),
            16)
      << "classical series compared (mu > 0: 14 + sliding_fraction, mobile_ratio)";
}


// Issue 16: a run reads every DEM source `measures` reads (dem::FrameSource), with the
// same numbers: in-house CSV tables, PeGS2 solutions, contacts detected from geometry.
TEST(CliRun, CsvSourceGivesTheMeasuresCommandsNumbers) {
  const auto dir = scratch_dir();
  std::string parts = "frame,id,type,x,y,z,radius\n", cons = "frame,id1,id2,fn\n";
  for (int f = 0; f < 4; ++f) {
    for (int i = 1; i <= 6; ++i)
      parts += std::to_string(f) + "," + std::to_string(i) + ",1," + std::to_string(0.9 * i + 0.01 * f) + "," +
               std::to_string(0.1 * (i % 2)) + ",0,0.5\n";
    for (int i = 1; i < 6; ++i)
      cons += std::to_string(f) + "," + std::to_string(i) + "," + std::to_string(i + 1) + "," +
              std::to_string(1.0 + 0.37 * i + 0.11 * f * i) + "\n";
    if (f % 2) cons += std::to_string(f) + ",1,3,0.25\n";
  }
  write_text(dir / "p.csv", parts);
  write_text(dir / "c.csv", cons);
  const std::string p = (dir / "p.csv").string(), c = (dir / "c.csv").string();
  EXPECT_EQ(compare_run_with_measures(dir, "format = \"csv\"\nparticles = \"" + p + "\"\ncontacts = \"" + c +
                                               "\"\ncolumns = \"id1=id1,id2=id2,fn=fn\"\n",
                                      "csv --particles '" + p + "' --contacts '" + c + "' --columns id1=id1,id2=id2,fn=fn"),
            14);
}

TEST(CliRun, Pegs2SourceGivesTheMeasuresCommandsNumbers) {
  const fs::path data = fs::path(FORCESCAPE_SHARED_DATA) / "photoelastic" / "pegs2_step09" / "pegs2_solution_luedkej";
  if (!fs::exists(data / "Adjacency_list.txt")) FORCESCAPE_MISSING_DATA() << "no PeGS2 solution at " << data;
  const std::string p = (data / "particle_positions.txt").string(), c = (data / "Adjacency_list.txt").string();
  EXPECT_EQ(compare_run_with_measures(scratch_dir(), "format = \"pegs2\"\nparticles = \"" + p + "\"\ncontacts = \"" + c + "\"\n",
                                      "pegs2 --positions '" + p + "' --adjacency '" + c + "'"),
            14);
}

TEST(CliRun, DetectedContactsGiveTheMeasuresCommandsNumbers) {
  const fs::path data = fs::path(FORCESCAPE_SHARED_DATA) / "dem" / "B_shear";
  if (!fs::exists(data / "B_shear_particles.dump")) FORCESCAPE_MISSING_DATA() << "no shared DEM data at " << data;
  const std::string a = (data / "B_shear_particles.dump").string();
  EXPECT_EQ(compare_run_with_measures(scratch_dir(), "atoms = \"" + a + "\"\ndetect_contacts = true\nforce_model = \"hertz\"\nkn = 2e5\n",
                                      "dem --atoms '" + a + "' --detect-contacts --force-model hertz --kn 2e5"),
            15);  // with pe_elastic (the detection's Hertzian stiffness, as `measures`)
}

// The dynamic measures of a run (compute.dynamic) are those of `measures dem`, one frame
// later: the run's frame j holds the change from j - 1 to j (like its w2 series),
// `measures` writes the change from t to t + 1 at row t.
TEST(CliRun, DynamicMeasuresAreTheMeasuresCommandsOneFrameLater) {
  const fs::path data = fs::path(FORCESCAPE_SHARED_DATA) / "dem" / "B_shear";
  if (!fs::exists(data / "B_shear_particles.dump")) FORCESCAPE_MISSING_DATA() << "no shared DEM data at " << data;
  const auto dir = scratch_dir();
  const std::string atoms = (data / "B_shear_particles.dump").string(), contacts = (data / "B_shear_contacts.dump").string();
  const std::string columns = "id1=2,id2=3,fn=5,fnx=6,fny=7,fnz=8,ftx=9,fty=10,ftz=11,ft=12";
  write_text(dir / "r.toml", "[run]\nstore = \"" + (dir / "r.h5").string() + "\"\nchunk = 3\n[dem]\natoms = \"" + atoms +
                                 "\"\ncontacts = \"" + contacts + "\"\ncolumns = \"" + columns +
                                 "\"\n[compute]\ndims = [0]\ndynamic = true\n");
  std::string out;
  ASSERT_EQ(run_shell(kExe + " run '" + (dir / "r.toml").string() + "' --quiet", &out), 0) << out;
  ASSERT_EQ(run_shell(kExe + " export '" + (dir / "r.h5").string() + "' --out '" + (dir / "e").string() + "'", &out), 0) << out;
  ASSERT_EQ(run_shell(kExe + " measures dem --atoms '" + atoms + "' --contacts '" + contacts + "' --columns " + columns +
                          " --out '" + (dir / "m.csv").string() + "' 2>/dev/null", &out), 0) << out;
  const auto run = csv_columns(read_text(dir / "e" / "series.csv"));
  const auto cli = csv_columns(read_text(dir / "m.csv"));
  int defined = 0;
  for (const char* name : {"broken_ratio", "mean_fn_broken", "percolation_lr", "percolation_tb"}) {
    ASSERT_TRUE(run.count(name) && cli.count(name)) << name;
    const auto& r = run.at(name);
    const auto& c = cli.at(name);
    ASSERT_EQ(r.size(), c.size()) << name;
    EXPECT_TRUE(r[0].empty()) << name << ": the first frame has no previous one";
    for (std::size_t j = 1; j < r.size(); ++j) {
      EXPECT_EQ(r[j].empty(), c[j - 1].empty()) << name << " frame " << j;
      if (!r[j].empty() && !c[j - 1].empty()) {
        EXPECT_EQ(std::stod(r[j]), std::stod(c[j - 1])) << name << " frame " << j;
        ++defined;
      }
    }
  }
  EXPECT_GE(defined, 14) << "defined dynamic values compared";
}

TEST(CliRun, DemSourceMistakesAreOneLine) {
  const auto dir = scratch_dir();
  struct Case {
    std::string dem, expect;
  };
  const Case cases[] = {
      {"format = \"hdf\"\natoms = \"a\"\n", "dem.format must be dump, csv, pegs2 or h5md"},
      {"format = \"csv\"\natoms = \"a\"\ncontacts = \"c\"\n", "[dem] needs particles = \"...\" (the csv source's particle file)"},
      {"atoms = \"a\"\ncontacts = \"c\"\ndetect_contacts = true\n", "dem.detect_contacts replaces dem.contacts"},
      {"atoms = \"a\"\ncolumns = \"id1=1,id2=2,fn=3\"\n", "[dem] needs contacts = \"...\" (or detect_contacts = true)"},
      {"atoms = \"a\"\ncontacts = \"c\"\ncolumns = \"id1=1,id2=2,fn=3\"\nkn = 5\n", "dem.kn without detect_contacts is for the classical measures"},
      {"format = \"pegs2\"\nparticles = \"a\"\ncontacts = \"c\"\ncolumns = \"id1=1\"\n", "PeGS2 files have fixed columns"},
      {"format = \"pegs2\"\nparticles = \"a\"\ndetect_contacts = true\n", "only a dump's or an H5MD file's contacts are detected"},
      {"format = \"h5md\"\nfile = \"a\"\ncontacts = \"c\"\n", "dem.contacts: an H5MD file holds its contacts"},
      {"atoms = \"a\"\ncontacts = \"c\"\ncolumns = \"id1=1,id2=2,fn=3\"\nh5md_contacts = \"c\"\n",
       "dem.h5md_contacts applies to format = \"h5md\""},
      {"format = \"csv\"\nparticles = \"a\"\ncontacts = \"c\"\ncolumns = \"id1=1,id2=2,fn=3\"\nparticle_columns = \"id\"\n",
       "'id' is not name=header"},
      {"atoms = \"a\"\ncontacts = \"c\"\ncolumns = \"id1=1,id2=2,fn=3\"\nframe_column = \"f\"\n", "dem.frame_column applies to format = \"csv\""},
  };
  for (const auto& c : cases) {
    write_text(dir / "bad.toml", "[run]\nstore = \"" + (dir / "x.h5").string() + "\"\n[dem]\n" + c.dem);
    std::string out;
    EXPECT_EQ(run_shell(kExe + " run '" + (dir / "bad.toml").string() + "' --dry-run 2>&1", &out), 1) << c.dem;
    EXPECT_NE(out.find(c.expect), std::string::npos) << c.dem << " -> " << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  }
}

TEST(CliExport, StoreReadsWithH5pyAsDocumented) {
  demo_output();
  std::string out;
  const std::string cmd = std::string(FORCESCAPE_PYTHON) + " -c 'import h5py' 2>/dev/null";
  if (run_shell(cmd) != 0) FORCESCAPE_MISSING_ORACLE() << "python3-h5py not installed for " << FORCESCAPE_PYTHON;
  ASSERT_EQ(run_shell(std::string(FORCESCAPE_PYTHON) + " '" + FORCESCAPE_READ_STORE_PY + "' '" +
                          (demo_dir() / "demo.h5").string() + "'", &out), 0) << out;
  forcescape::pipeline::Store s((demo_dir() / "demo.h5").string(), forcescape::pipeline::Store::Mode::read);
  auto off = s.read<std::int64_t>("/diagrams/dim1/offsets");
  // The script prints the number of dim-1 points of frame 10 and the peak lag.
  EXPECT_NE(out.find("frame 10 has " + std::to_string(off[11] - off[10]) + " dim-1 points"), std::string::npos) << out;
  EXPECT_NE(out.find("peak r(force, tp0) at lag " + std::to_string(s.attr_int("/correlation/force__tp0", "peak_lag"))),
            std::string::npos)
      << out;
}

TEST(Report, SelfContainedAndRendersWithPlotsInChromium) {
  demo_output();
  const auto html = read_text(demo_dir() / "report.html");
  // Self-contained: no script, no stylesheet link, nothing fetched.
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(std::regex_search(html, std::regex("(src|href)=['\"]https?:")), false);
  int svgs = 0;
  for (std::size_t p = html.find("<svg "); p != std::string::npos; p = html.find("<svg ", p + 1)) ++svgs;
  EXPECT_GE(svgs, 12);  // series, correlations, diagrams, heat map, event averages
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);

  std::string which;
  if (run_shell("command -v chromium", &which) != 0) FORCESCAPE_MISSING_ORACLE() << "chromium not installed (apt-get install chromium)";
  const auto dir = scratch_dir();
  const auto shot = dir / "report.png";
  std::string out;
  const int rc = run_shell("timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                           "--disable-background-networking --disable-component-update --disable-sync "
                           "--user-data-dir='" + (dir / "profile").string() + "' --screenshot='" + shot.string() +
                               "' --window-size=1400,3000 'file://" + (demo_dir() / "report.html").string() + "'",
                           &out);
  ASSERT_EQ(rc, 0) << out;
  ASSERT_TRUE(fs::exists(shot)) << out;
  auto img = forcescape::imaging::read_grey_image(shot.string());
  ASSERT_EQ(img.width, 1400);
  ASSERT_EQ(img.height, 3000);
  // Every 500-pixel band of the page holds drawing (plots, images, text), not just the
  // page background; and the page as a whole has many grey levels (images, colours).
  std::vector<int> levels(256, 0);
  for (std::int64_t band = 0; band < 6; ++band) {
    std::int64_t ink = 0;
    for (std::int64_t y = band * 500; y < (band + 1) * 500; ++y)
      for (std::int64_t x = 0; x < img.width; ++x) {
        const auto v = img.u8[static_cast<std::size_t>(x + img.width * y)];
        ++levels[v];
        ink += v < 200;
      }
    EXPECT_GT(static_cast<double>(ink) / (500.0 * 1400.0), 0.01) << "band " << band << " is blank";
  }
  EXPECT_GT(std::count_if(levels.begin(), levels.end(), [](int c) { return c > 50; }), 100);
}
