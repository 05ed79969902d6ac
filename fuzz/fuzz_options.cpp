// Fuzzes the small text parsers that take user text from the command line and run files:
// dem::ColumnMap (--columns MAP) and its resolution against an ENTRIES header, id lists
// and vectors, weight names, imaging channel mixes, thresholds, ROIs, rescale names, and
// the frame-timestamps file. The first byte picks the parser. All document
// std::invalid_argument (the timestamps file: io::InputError) for bad text.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "forcescape/dem/column_map.hpp"
#include "forcescape/dem/graph_view.hpp"
#include "forcescape/dem/source_options.hpp"
#include "forcescape/imaging/frame_source.hpp"
#include "forcescape/imaging/preprocess.hpp"
#include "forcescape/io/error.hpp"
#include "fuzz_util.hpp"

using namespace forcescape;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    switch (data[0] % 9) {
      case 0: {
        auto m = dem::ColumnMap::parse(text);
        const std::vector<std::string> header{"c_pgl[1]", "c_pgl[2]", "c_pgl[3]", "c_pgl[4]",
                                              "c_pgl[5]", "c_pgl[6]", "c_pgl[7]", "c_pgl[8]"};
        auto idx = m.resolve(header);
        for (int i : idx)
          if (i < -1 || i >= static_cast<int>(header.size())) fuzz::finding("resolved column out of range");
        break;
      }
      case 1: (void)dem::parse_id_list(text, "--walls"); break;
      case 2: (void)dem::parse_vec3(text, "--gravity"); break;
      case 3: (void)dem::weight_from_string(text); break;
      case 4: (void)imaging::ChannelMix::parse(text); break;
      case 5: (void)imaging::Threshold::parse(text); break;
      case 6: {
        auto roi = imaging::Roi::parse(text);
        if (roi.width < 0 || roi.height < 0) fuzz::finding("ROI with negative size accepted");
        break;
      }
      case 7: (void)imaging::parse_rescale(text); (void)imaging::parse_channel(text); break;
      case 8: {
        const std::string path = fuzz::write_temp("times", text, ".txt");
        try {
          auto t = imaging::FrameTimes::from_file(path);
          for (std::int64_t i = 0; i < t.count() && i < 100; ++i) (void)t.at(i);
          if (t.count() >= 0) (void)t.at(t.count());  // one past the end: must throw
          fuzz::finding("FrameTimes::at past the end did not throw");
        } catch (const io::InputError& e) {
          fuzz::check_message(e.what(), {path});
        }
        break;
      }
    }
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
