// A TIFF page's strip or tile buffer, read from its directory (IFD) before OpenCV sees
// the file (fuzz finding F11). OpenCV's TIFF decoder allocates one buffer of
// width x RowsPerStrip (or TileWidth x TileLength) x 4 bytes for the 8-bit path, taking
// RowsPerStrip as written even when it exceeds the image's height: a 213-byte TIFF
// declaring 8199 x 6 pixels in strips of 23,536 rows made it ask for 772 MB. The cap on
// decoded images (mat_convert.hpp, F1) does not see that buffer, which is not a cv::Mat.
// Classic TIFF only (BigTIFF directories are not read: OpenCV bounds those at 1 GB).
// Also the byte readers of TIFF headers, shared with the bit-depth probe of
// frame_source.cpp.
#pragma once
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace forcescape::imaging::detail {

// A TIFF's 16- and 32-bit fields, little-endian ("II") or big-endian ("MM").
inline std::uint32_t tiff_u16(const unsigned char* p, bool le) {
  return le ? (p[0] | (std::uint32_t{p[1]} << 8)) : ((std::uint32_t{p[0]} << 8) | p[1]);
}
inline std::uint32_t tiff_u32(const unsigned char* p, bool le) {
  return le ? (tiff_u16(p, true) | (tiff_u16(p + 2, true) << 16)) : ((tiff_u16(p, false) << 16) | tiff_u16(p + 2, false));
}
// n bytes at off; false if the file has fewer.
inline bool read_at(std::ifstream& in, std::uint64_t off, unsigned char* buf, std::size_t n) {
  in.clear();
  in.seekg(static_cast<std::streamoff>(off));
  in.read(reinterpret_cast<char*>(buf), static_cast<std::streamsize>(n));
  return in.gcount() == static_cast<std::streamsize>(n);
}

// What is wrong with the strip or tile buffer the first page's directory declares, or
// nothing: "damaged TIFF: declares 8199 x 6 pixels in strips of 23536 rows (OpenCV would
// allocate 8199 x 23536 x 4 bytes to decode them; the limit is 512 MiB)". Files that are
// not classic TIFF, or whose directory cannot be read, are left to the decoder (nothing).
// A file whose strips are no taller than its image (every writer's) is never refused:
// such a buffer is at most the decoded image, which F1's cap bounds at 2^26 pixels.
std::optional<std::string> tiff_buffer_problem(const std::vector<std::uint8_t>& bytes);

// The same for every page of a multi-page TIFF file (the directory chain followed from
// the header, at most `pages` pages; the vector has `pages` entries).
std::vector<std::optional<std::string>> tiff_file_buffer_problems(const std::string& path, std::int64_t pages);

// A DICOM file ("DICM" after its 128-byte preamble) is not handed to OpenCV: its DICOM
// decoder (GDCM) aborts the whole process on a damaged one (an assertion in
// gdcm::Reader, fuzz finding F12: a 135-byte file killed `forcescape diagram image`
// with SIGABRT). No camera of a photoelastic set-up writes DICOM. The message, or
// nothing when the bytes are not DICOM.
std::optional<std::string> dicom_problem(const std::uint8_t* data, std::size_t size);

}  // namespace forcescape::imaging::detail
