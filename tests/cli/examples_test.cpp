// Every examples/*.toml parses (pipeline::load_run_description) and plans
// (pipeline::make_plan: its inputs listed, the work decided) -- issue 14, item 6. Examples
// on ../shared/data are planned on the real data (missing: skipped, or a failure with
// FORCESCAPE_REQUIRE_DATA=1); the others (the demo's and the template's relative paths)
// are planned in a scratch copy where their inputs are made: the bundled frame three
// times (or as many symbolic links to it as the example's heat-map window needs: the plan
// lists files, it decodes none), a signal CSV with the columns the example names.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../support/require.hpp"
#include "forcescape/pipeline/plan.hpp"
#include "forcescape/pipeline/run_description.hpp"

namespace fs = std::filesystem;
namespace fp = forcescape::pipeline;

namespace {

std::vector<fs::path> examples() {
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(FORCESCAPE_EXAMPLES_DIR))
    if (e.path().extension() == ".toml") v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

bool under(const std::string& path, const fs::path& dir) {
  const auto p = fs::weakly_canonical(path).string(), d = fs::weakly_canonical(dir).string();
  return p.compare(0, d.size(), d) == 0;
}

// The inputs the description reads.
std::vector<std::string> inputs(const fp::RunDescription& d) {
  std::vector<std::string> v;
  if (d.frames) v.push_back(d.frames->source);
  if (d.dem) v.insert(v.end(), {d.dem->atoms, d.dem->contacts});
  for (const auto& s : d.signals) v.push_back(s.file);
  return v;
}

// Frames the example needs: 3, or up to the end of its heat-map window.
std::int64_t frames_needed(const fp::RunDescription& d) {
  return d.heatmap ? std::max<std::int64_t>(3, d.heatmap->first + d.heatmap->second) : 3;
}

// Makes the frames folder and signal files of a description that are not there.
void make_inputs(const fp::RunDescription& d) {
  if (d.frames && !fs::exists(d.frames->source)) {
    ASSERT_EQ(d.frames->source.back(), '/') << "expected a folder: " << d.frames->source;
    fs::create_directories(d.frames->source);
    const fs::path first = fs::path(d.frames->source) / "frame_000001.png";
    fs::copy_file(FORCESCAPE_BUNDLED_FRAME, first);
    char name[32];
    for (std::int64_t k = 2; k <= frames_needed(d); ++k) {
      std::snprintf(name, sizeof name, "frame_%06lld.png", static_cast<long long>(k));
      fs::create_symlink(first, fs::path(d.frames->source) / name);
    }
  }
  ASSERT_FALSE(d.dem && !fs::exists(d.dem->atoms)) << "no synthetic stand-in for " << d.dem->atoms;
  for (const auto& s : d.signals) {
    if (fs::exists(s.file)) continue;
    // every signal of the file: their columns
    std::vector<std::string> cols;
    for (const auto& t : d.signals)
      if (t.file == s.file)
        for (const auto& c : {t.time_column, t.value_column})
          if (!c.empty() && std::find(cols.begin(), cols.end(), c) == cols.end()) cols.push_back(c);
    fs::create_directories(fs::path(s.file).parent_path());
    std::ofstream f(s.file);
    for (std::size_t i = 0; i < cols.size(); ++i) f << (i ? "," : "") << cols[i];
    f << "\n";
    for (int r = 0; r < 200; ++r)
      for (std::size_t i = 0; i < cols.size(); ++i)
        f << (i ? "," : "") << (i == 0 ? r / 100.0 : 1.0 + 0.01 * ((r * 7 + static_cast<int>(i)) % 13))
          << (i + 1 == cols.size() ? "\n" : "");
  }
}

}  // namespace

TEST(Examples, EveryExampleParsesAndPlans) {
  const auto files = examples();
  ASSERT_GE(files.size(), 4u) << FORCESCAPE_EXAMPLES_DIR;
  const fs::path shared = FORCESCAPE_SHARED_DATA;
  // (tmpfs when there is one: 12,600 links on a busy disk took 20 s of waiting)
  const fs::path scratch = (fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path()) /
                           ("forcescape_examples_test_" + std::to_string(::getpid()));
  fs::remove_all(scratch);
  std::vector<std::string> missing;
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    fp::RunDescription d;
    ASSERT_NO_THROW(d = fp::load_run_description(f.string()));
    EXPECT_FALSE(d.store.empty());
    const auto in = inputs(d);
    ASSERT_FALSE(in.empty());
    const bool real = std::any_of(in.begin(), in.end(), [&](const auto& p) { return under(p, shared); });
    if (real) {
      bool present = true;
      for (const auto& p : in) {
        const auto dir = fs::path(p).parent_path();  // a glob's folder
        if (!fs::exists(p) && !fs::exists(dir)) present = false, missing.push_back(p);
      }
      if (!present) continue;
      fp::Plan plan;
      ASSERT_NO_THROW(plan = fp::make_plan(d));
      EXPECT_GT(plan.work_frames(), 0);
      continue;
    }
    // a scratch copy at the same depth, so that "../x" stays inside the scratch folder
    const fs::path copy = scratch / "examples" / f.filename();
    fs::create_directories(copy.parent_path());
    fs::copy_file(f, copy);
    ASSERT_NO_THROW(d = fp::load_run_description(copy.string()));
    for (const auto& p : inputs(d)) ASSERT_TRUE(under(p, scratch)) << p;
    make_inputs(d);
    if (HasFatalFailure()) return;
    fp::Plan plan;
    ASSERT_NO_THROW(plan = fp::make_plan(d));
    EXPECT_EQ(plan.input, "frames");
    EXPECT_EQ(plan.files.size(), static_cast<std::size_t>(frames_needed(d)));
    EXPECT_EQ(plan.work_frames(), frames_needed(d));
    EXPECT_FALSE(fp::format_plan(plan, d).empty());
  }
  fs::remove_all(scratch);
  if (!missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    FORCESCAPE_MISSING_DATA() << "examples on ../shared/data not planned: " << list;
  }
}
