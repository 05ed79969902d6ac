// 1 vs N threads: the cubical engine (options.threads) and the streamed image series
// (ImageSeriesOptions::threads) must give byte-identical outputs at any thread count,
// on inputs full of ties (8-bit, two-level) and of extreme doubles.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "forcescape/imaging/image_io.hpp"
#include "forcescape/imaging/image_series.hpp"
#include "forcescape/topology/cubical_persistence.hpp"
#include "stress_util.hpp"

using namespace forcescape;
using namespace forcescape::topology;
namespace fs = std::filesystem;

TEST(StressThreads, CubicalIsByteIdenticalAtAnyThreadCount) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> level(0, 5);
  for (std::int64_t nz : {1, 6}) {
    const std::int64_t nx = 64, ny = 48;
    std::vector<std::uint8_t> g(static_cast<std::size_t>(nx * ny * nz));
    for (auto& v : g) v = static_cast<std::uint8_t>(40 * level(rng));  // heavy ties
    std::vector<double> e(g.size());
    std::uniform_int_distribution<int> expo(-300, 300);
    for (auto& v : e) v = std::pow(10.0, expo(rng));
    for (auto conn : {Connectivity::top_cells, Connectivity::vertices}) {
      CubicalOptions o;
      o.connectivity = conn;
      o.dims = nz == 1 ? DimSet{0, 1} : DimSet{0, 1, 2};
      o.threads = 1;
      const std::string ref8 = stress::csv(cubical_persistence(GridView<std::uint8_t>{g.data(), nx, ny, nz}, o));
      const std::string refd = stress::csv(cubical_persistence(GridView<double>{e.data(), nx, ny, nz}, o));
      for (unsigned t : {2u, 3u, 8u, 0u}) {
        o.threads = t;
        EXPECT_EQ(stress::csv(cubical_persistence(GridView<std::uint8_t>{g.data(), nx, ny, nz}, o)), ref8)
            << "threads " << t;
        EXPECT_EQ(stress::csv(cubical_persistence(GridView<double>{e.data(), nx, ny, nz}, o)), refd)
            << "threads " << t;
      }
    }
  }
}

TEST(StressThreads, ImageSeriesIsByteIdenticalAtAnyThreadCount) {
  const fs::path dir = fs::temp_directory_path() / ("forcescape-stress-series-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<std::string> files;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> coin(0, 3);
  for (int k = 0; k < 9; ++k) {
    imaging::GreyImage img;
    img.width = 48;
    img.height = 40;
    img.u8.assign(static_cast<std::size_t>(img.size()), 0);
    for (auto& v : img.u8) v = coin(rng) == 0 ? 200 : (coin(rng) == 0 ? 91 : 0);  // two levels + threshold edge
    files.push_back((dir / ("f" + std::to_string(k) + ".png")).string());
    imaging::write_png(files.back(), img);
  }
  auto run = [&](int threads) {
    auto src = imaging::open_file_list(files, imaging::ChannelMix::of(imaging::Channel::luminance), "stress");
    imaging::ImageSeriesOptions o;
    o.w2 = true;
    o.threads = threads;
    o.progress = false;
    std::ostringstream out;
    imaging::write_series_header(out, true, false);
    imaging::run_image_series(*src, o, [&](const imaging::FrameRow& r) { imaging::write_series_row(out, r, true, false); });
    return out.str();
  };
  const std::string one = run(1);
  EXPECT_GT(std::count(one.begin(), one.end(), '\n'), 9);
  for (int t : {2, 4, 16}) EXPECT_EQ(run(t), one) << "threads " << t;
  fs::remove_all(dir);
}
