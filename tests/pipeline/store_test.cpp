// The HDF5 store wrapper, the PNG encoder and base64, the SVG helpers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "forcescape/imaging/image_io.hpp"
#include "forcescape/io/error.hpp"
#include "forcescape/pipeline/png.hpp"
#include "forcescape/pipeline/export.hpp"
#include "forcescape/pipeline/report.hpp"
#include "forcescape/pipeline/store.hpp"
#include "forcescape/pipeline/store_layout.hpp"
#include "forcescape/plot/svg_plot.hpp"
#include "support.hpp"

using namespace forcescape::pipeline;
using namespace forcescape::plot;

TEST(Store, RoundTripsDatasetsStringsAndAttributes) {
  const auto path = (scratch_dir() / "s.h5").string();
  {
    Store s(path, Store::Mode::create);
    const std::vector<double> v = {1.5, -0.0, std::numeric_limits<double>::quiet_NaN(), 1e300};
    s.write<double>("/a/b/values", v);
    const std::vector<std::int64_t> m = {1, 2, 3, 4, 5, 6};
    s.write<std::int64_t>("/matrix", m, {2, 3});
    s.write_string("/text", "line 1\nline 2 ü");
    s.write_strings("/names", {"a", "", "ccc"});
    s.set_attr("/", "n", std::int64_t{42});
    s.set_attr("/a", "x", 0.125);
    s.set_attr("/a/b/values", "unit", "N");
    s.create_extendable<std::uint32_t>("/ext", 2);
    s.append<std::uint32_t>("/ext", std::vector<std::uint32_t>{7, 8, 9});
    s.append<std::uint32_t>("/ext", std::vector<std::uint32_t>{10});
    s.create_extendable_strings("/files", 6);
    s.append_strings("/files", {"f0.png", "f1.png"});
  }
  Store s(path, Store::Mode::read);
  auto v = s.read<double>("/a/b/values");
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[0], 1.5);
  EXPECT_TRUE(std::signbit(v[1]));
  EXPECT_TRUE(std::isnan(v[2]));
  EXPECT_EQ(v[3], 1e300);
  EXPECT_EQ(s.shape("/matrix"), (std::vector<std::uint64_t>{2, 3}));
  EXPECT_EQ(s.read<std::int64_t>("/matrix")[5], 6);
  EXPECT_EQ(s.read_string("/text"), "line 1\nline 2 ü");
  EXPECT_EQ(s.read_strings("/names"), (std::vector<std::string>{"a", "", "ccc"}));
  EXPECT_EQ(s.attr_int("/", "n"), 42);
  EXPECT_EQ(s.attr_double("/a", "x"), 0.125);
  EXPECT_EQ(s.attr_string("/a/b/values", "unit"), "N");
  EXPECT_EQ(s.read<std::uint32_t>("/ext"), (std::vector<std::uint32_t>{7, 8, 9, 10}));
  EXPECT_EQ(s.read_range<std::uint32_t>("/ext", 1, 2), (std::vector<std::uint32_t>{8, 9}));
  EXPECT_EQ(s.read_strings("/files"), (std::vector<std::string>{"f0.png", "f1.png"}));
  EXPECT_EQ(s.list("/"), (std::vector<std::string>{"a", "ext", "files", "matrix", "names", "text"}));
  EXPECT_TRUE(s.is_group("/a"));
  EXPECT_FALSE(s.exists("/a/missing/deeper"));
  EXPECT_THROW(s.read<double>("/nope"), std::runtime_error);
}

TEST(Store, TruncateAndReplace) {
  const auto path = (scratch_dir() / "s.h5").string();
  Store s(path, Store::Mode::create);
  s.create_extendable<double>("/x");
  s.append<double>("/x", std::vector<double>{1, 2, 3, 4});
  s.truncate("/x", 2);
  EXPECT_EQ(s.length("/x"), 2u);
  s.append<double>("/x", std::vector<double>{9});
  EXPECT_EQ(s.read<double>("/x"), (std::vector<double>{1, 2, 9}));
  EXPECT_THROW(s.truncate("/x", 5), std::runtime_error);
  s.write<double>("/y", std::vector<double>{1});
  s.write<double>("/y", std::vector<double>{2, 3});  // replaces
  EXPECT_EQ(s.read<double>("/y"), (std::vector<double>{2, 3}));
}

TEST(Store, MissingOrForeignFilesAreInputErrors) {
  const auto dir = scratch_dir();
  EXPECT_THROW(Store((dir / "none.h5").string(), Store::Mode::read), forcescape::io::InputError);
  write_text(dir / "text.h5", "not hdf5");
  try {
    Store((dir / "text.h5").string(), Store::Mode::read);
    FAIL();
  } catch (const forcescape::io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not an HDF5 file"), std::string::npos);
  }
}

// Strings are fixed-length from format_version 2 (S2: no global heap): empty strings, UTF-8,
// NULs inside are not allowed to hide (a column's width bounds its strings), a longer
// string than the column holds is refused by name.
TEST(Store, FixedLengthStringsKeepEveryByteAndRefuseOverlong) {
  const auto path = (scratch_dir() / "strings.h5").string();
  {
    Store s(path, Store::Mode::create);
    s.write_string("/empty", "");
    s.write_strings("/mixed", {"", "ü", "a b", std::string(300, 'x')});
    s.set_attr("/", "empty", "");
    s.create_extendable_strings("/col", 4, 2);
    s.append_strings("/col", {"abcd", "", "é"});
    try {
      s.append_strings("/col", {"abcde"});
      ADD_FAILURE() << "accepted a 5-byte string in a 4-byte column";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("/col: a string of 5 bytes, longer than the column's 4"), std::string::npos)
          << e.what();
    }
  }
  Store s(path, Store::Mode::read);
  EXPECT_EQ(s.read_string("/empty"), "");
  EXPECT_EQ(s.read_strings("/mixed"), (std::vector<std::string>{"", "ü", "a b", std::string(300, 'x')}));
  EXPECT_EQ(s.attr_string("/", "empty"), "");
  EXPECT_EQ(s.read_strings("/col"), (std::vector<std::string>{"abcd", "", "é"}));
}

// issue 14: a store of an unknown format_version was exported and reported as if known.
TEST(Store, ReadersRefuseAnUnknownFormatVersion) {
  const auto dir = scratch_dir();
  const auto path = (dir / "v99.h5").string();
  {
    Store s(path, Store::Mode::create);
    s.set_attr("/", "format", kStoreFormat);
    s.set_attr("/", "format_version", std::int64_t{99});
  }
  for (int k = 0; k < 2; ++k) {
    try {
      if (k == 0) export_store_csv(path, (dir / "v99_out").string());
      else render_report(Store(path, Store::Mode::read));
      ADD_FAILURE() << "accepted format_version 99";
    } catch (const forcescape::io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": format_version 99: this forcescape"), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("reads store format_version 2 only"), std::string::npos) << e.what();
    }
  }
}

TEST(Png, GreyAndRgbDecodeToTheSamePixels) {
  const auto dir = scratch_dir();
  std::vector<std::uint8_t> grey(37 * 23);
  for (std::size_t i = 0; i < grey.size(); ++i) grey[i] = static_cast<std::uint8_t>((i * 7919) % 256);
  auto png = encode_png(grey, 37, 23, 1);
  auto img = forcescape::imaging::decode_grey_image(png, "grey.png");
  ASSERT_EQ(img.width, 37);
  ASSERT_EQ(img.height, 23);
  EXPECT_EQ(img.u8, grey);
  // RGB with equal channels decodes to the same grey levels.
  std::vector<std::uint8_t> rgb;
  for (auto g : grey) rgb.insert(rgb.end(), {g, g, g});
  auto img3 = forcescape::imaging::decode_grey_image(encode_png(rgb, 37, 23, 3), "rgb.png",
                                                      forcescape::imaging::Channel::green);
  EXPECT_EQ(img3.u8, grey);
  EXPECT_THROW(encode_png(grey, 36, 23, 1), std::invalid_argument);
}

TEST(Base64, Rfc4648Vectors) {
  auto b = [](const std::string& s) {
    return base64(std::vector<std::uint8_t>(s.begin(), s.end()));
  };
  EXPECT_EQ(b(""), "");
  EXPECT_EQ(b("f"), "Zg==");
  EXPECT_EQ(b("fo"), "Zm8=");
  EXPECT_EQ(b("foo"), "Zm9v");
  EXPECT_EQ(b("foob"), "Zm9vYg==");
  EXPECT_EQ(b("fooba"), "Zm9vYmE=");
  EXPECT_EQ(b("foobar"), "Zm9vYmFy");
}

TEST(Svg, TicksAndEscaping) {
  const auto t5 = nice_ticks(0, 1, 5);
  const std::vector<double> want = {0, 0.2, 0.4, 0.6, 0.8, 1.0};
  ASSERT_EQ(t5.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(t5[i], want[i], 1e-15);
    EXPECT_EQ(tick_label(t5[i]), tick_label(want[i]));
  }
  auto t = nice_ticks(-3.3, 7.1, 6);
  ASSERT_FALSE(t.empty());
  EXPECT_GE(t.front(), -3.3);
  EXPECT_LE(t.back(), 7.1);
  EXPECT_EQ(xml_escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
  Plot p;
  p.lines.push_back({{0, 1, 2}, {1, std::nan(""), 3}, "x<y"});
  const auto svg = render_svg(p);
  EXPECT_NE(svg.find("x&lt;y"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);  // NaN breaks the line, never printed
}
