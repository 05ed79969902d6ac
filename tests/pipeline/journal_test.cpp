// The run's journal record format (pipeline/src/journal.hpp): every diagram comes back
// exactly as written, whichever compact form each column takes, and a damaged record is
// refused, never read back wrong.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>

#include "../../pipeline/src/journal.hpp"
#include "support.hpp"

using namespace forcescape::pipeline::journal;
using forcescape::topology::PersistencePoint;

namespace {
std::vector<FrameResult> write_and_replay(const std::string& path, const std::vector<FrameResult>& frames,
                                          Replayed* out = nullptr) {
  Header h;
  h.forcescape_version = "test";
  h.description = "d";
  h.frames_total = static_cast<std::int64_t>(frames.size());
  h.chunk = 4;
  auto w = Writer::create(path, h);
  std::vector<const FrameResult*> ptrs;
  for (const auto& f : frames) ptrs.push_back(&f);
  w.append(0, ptrs);
  w.close();
  std::vector<FrameResult> back;
  auto r = replay(path, [&](std::int64_t, std::vector<FrameResult>& fr) {
    for (auto& f : fr) back.push_back(std::move(f));
  });
  if (out) *out = r;
  return back;
}
}  // namespace

// J2: a diagram whose births and deaths are one value each takes no bytes a point in those
// columns; the reader's length bound assumed 12 bytes a point and refused the record.
TEST(Journal, ConstantBirthsAndDeathsReplay) {
  const auto dir = scratch_dir();
  FrameResult f;
  for (int i = 0; i < 100000; ++i) {
    PersistencePoint p;
    p.birth = 200;
    p.death = 100;
    p.birth_cell = i;
    p.death_cell = i + 1;
    f.diagram.points.push_back(p);
  }
  Replayed r;
  const auto back = write_and_replay((dir / "j").string(), {f}, &r);
  EXPECT_EQ(r.damage, "");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].diagram.points, f.diagram.points);
}

TEST(Journal, EveryColumnFormRoundTripsExactly) {
  const auto dir = scratch_dir();
  std::mt19937_64 rng(7);
  std::vector<FrameResult> frames;
  for (int kind = 0; kind < 6; ++kind) {
    FrameResult f;
    f.crc = static_cast<std::uint32_t>(rng());
    f.bytes = 12345 + kind;
    f.width = 640;
    f.height = 480;
    f.measures = {1.5, -0.0, 1e300};
    f.w2 = {std::nan(""), 3.25};
    const int n = kind == 5 ? 0 : 2000;
    for (int i = 0; i < n; ++i) {
      PersistencePoint p;
      p.dim = i < n / 2 ? 0 : 1;
      switch (kind) {
        case 0: p.birth = static_cast<double>(255 - i % 200); p.death = static_cast<double>(i % 50); break;  // uint16 runs
        case 1: p.birth = static_cast<double>(rng() % 65536); p.death = static_cast<double>(rng() % 65536); break;
        case 2: p.birth = std::ldexp(static_cast<double>(rng() % 1000), -3); p.death = -1.5; break;  // doubles
        case 3: p.birth = 70000; p.death = -0.0; break;  // out of uint16, signed zero
        default: p.birth = 5; p.death = 5; break;
      }
      p.birth_cell = kind == 4 ? static_cast<std::int64_t>(rng() >> 1) : static_cast<std::int64_t>(rng() % 1000000);
      p.death_cell = i % 7 == 0 ? -1 : static_cast<std::int64_t>(rng() % 1000000);
      p.essential = i % 97 == 0;
      f.diagram.points.push_back(p);
    }
    if (kind == 0) f.raw = Preview{3, 2, {1, 2, 3, 4, 5, 6}};
    frames.push_back(std::move(f));
  }
  const auto back = write_and_replay((dir / "j").string(), frames);
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    ASSERT_EQ(back[k].diagram.points.size(), frames[k].diagram.points.size()) << k;
    for (std::size_t i = 0; i < frames[k].diagram.points.size(); ++i) {
      const auto &a = frames[k].diagram.points[i], &b = back[k].diagram.points[i];
      EXPECT_EQ(a.dim, b.dim);
      EXPECT_EQ(std::signbit(a.birth), std::signbit(b.birth));
      EXPECT_EQ(std::signbit(a.death), std::signbit(b.death));
      EXPECT_EQ(a, b) << "frame " << k << " point " << i;
    }
    EXPECT_EQ(back[k].crc, frames[k].crc);
    EXPECT_EQ(back[k].measures.size(), 3u);
    EXPECT_TRUE(std::signbit(back[k].measures[1]));
    EXPECT_TRUE(std::isnan(back[k].w2[0]));
  }
  ASSERT_TRUE(back[0].raw);
  EXPECT_EQ(back[0].raw->pixels, frames[0].raw->pixels);
}

TEST(Journal, EveryFlippedByteOfARecordIsFound) {
  const auto dir = scratch_dir();
  FrameResult f;
  for (int i = 0; i < 50; ++i) {
    PersistencePoint p;
    p.birth = 100 + i;
    p.death = i;
    p.birth_cell = i;
    p.death_cell = 2 * i;
    f.diagram.points.push_back(p);
  }
  const auto path = (dir / "j").string();
  Replayed whole;
  write_and_replay(path, {f}, &whole);
  const std::string bytes = read_text(path);
  // Flip each of the last 400 bytes (the frame record and the end of the header) in turn:
  // the record is dropped (or, in the header, the journal refused), never decoded wrong.
  std::size_t found = 0, tried = 0;
  for (std::size_t at = bytes.size() - 1; at + 400 > bytes.size() && at > 0; --at) {
    std::string bad = bytes;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    write_text(path, bad);
    std::size_t frames = 0;
    try {
      const auto r = replay(path, [&](std::int64_t, std::vector<FrameResult>& fr) { frames += fr.size(); });
      ++tried;
      if (frames == 0 && !r.damage.empty()) ++found;
    } catch (const std::exception&) {  // the header itself: refused as a whole
      ++tried;
      ++found;
    }
  }
  EXPECT_EQ(found, tried);
}
