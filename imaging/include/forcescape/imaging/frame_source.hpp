// Frame sequences: a folder of numbered frames (ordered by the numbers in their names,
// "f2" before "f10"), a glob, a multi-page TIFF or a video file, each frame reduced to
// one grey channel: red, green, blue, a linear mix such as "green-red/2" (PeGS), or
// luminance. Frame times from a rate or a timestamps file.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "forcescape/imaging/image_io.hpp"

namespace forcescape::imaging {

// grey = round(wr R + wg G + wb B), saturated to the depth's range; or luminance.
struct ChannelMix {
  bool luminance = true;
  double red = 0, green = 0, blue = 0;
  // "luminance", "red", "green", "blue" (or r/g/b), or a linear combination of them:
  // "green-red/2", "0.7*green+0.3*blue", "2g - r". Throws std::invalid_argument.
  static ChannelMix parse(const std::string& text);
  static ChannelMix of(Channel c);
  // The single channel this mix is, if it is one (fast path).
  std::optional<Channel> single() const;
};

GreyImage read_grey_image(const std::string& path, const ChannelMix& mix);

// "frame2.png" < "frame10.png": digit runs compare as numbers, the rest bytewise.
bool natural_less(std::string_view a, std::string_view b);

// Image files of a folder (by extension; hidden files skipped), naturally sorted.
// Throws io::InputError when the folder is missing or holds no images.
std::vector<std::string> list_frame_folder(const std::string& dir);
// Files matching a shell glob, naturally sorted. Throws io::InputError when none match.
std::vector<std::string> expand_glob(const std::string& pattern);
bool is_glob(const std::string& spec);

// The bit depth (8 or 16) a frame file decodes to, from its header alone where the
// format says it (PNG IHDR, TIFF BitsPerSample, PNM maxval; JPEG, BMP, WebP, Sun raster
// decode to 8 bits); 0 when the header does not tell (another format, a damaged or
// short header): the caller decodes, or lets the frame's own read refuse it.
int header_bit_depth(const std::string& path);

// One bit depth per series (issue 14.1), checked before any frame is computed: the frames
// `selected` (indices into `files`, in order) must all have the depth of the first one
// that has one. Headers only (header_bit_depth); a file whose header does not tell is
// decoded. Throws io::InputError "<file>: frame i: 16-bit, but the series is 8-bit
// (frame j, <name>): mixed bit depths ..." naming the first frame that differs.
void check_one_bit_depth(const std::vector<std::string>& files, const std::vector<std::int64_t>& selected);

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Number of frames, or -1 when not known before reading (videos).
  virtual std::int64_t size() const = 0;
  // True when read(i) may be called concurrently and in any order; otherwise frames
  // are read by one thread at a time in order 0, 1, 2, ... (after rewind()).
  virtual bool random_access() const = 0;
  // The file column of frame i (the frame's file name, or the container's).
  virtual std::string name(std::int64_t i) const = 0;
  // The file frame i comes from, as given (for error messages).
  virtual std::string path(std::int64_t i) const { return name(i); }
  // Frame i; std::nullopt past the end. Throws io::InputError "<file>: frame i: <what>"
  // on a frame that cannot be decoded.
  virtual std::optional<GreyImage> read(std::int64_t i) = 0;
  // Back to frame 0 (a second pass, e.g. for a global rescale).
  virtual void rewind() {}
  virtual std::string description() const = 0;
};

// FRAMES as in `forcescape series images`: a folder, a quoted glob, a multi-page TIFF
// (.tif/.tiff) or a video (any other single file OpenCV's videoio opens).
std::unique_ptr<FrameSource> open_frames(const std::string& spec, const ChannelMix& mix);
std::unique_ptr<FrameSource> open_file_list(std::vector<std::string> files, const ChannelMix& mix,
                                            std::string description);
std::unique_ptr<FrameSource> open_tiff_stack(const std::string& path, const ChannelMix& mix);
std::unique_ptr<FrameSource> open_video(const std::string& path, const ChannelMix& mix);

// Frame times: i / rate, or the i-th number of a timestamps file (one per line, or the
// first field of a CSV line; a header line, blank lines and '#' comments are skipped).
class FrameTimes {
 public:
  static FrameTimes from_rate(double hz);
  static FrameTimes from_file(const std::string& path);
  // Throws io::InputError when the file has fewer entries than frame i needs.
  double at(std::int64_t i) const;
  std::int64_t count() const;  // -1 for a rate

 private:
  double rate_ = 0;
  std::vector<double> times_;
  std::string file_;
};

}  // namespace forcescape::imaging
