// Is an HDF5 number type sound enough to hand to libhdf5's conversions? The one check
// behind the store (pipeline/src/store.cpp) and the H5MD plugin (dem/plugin/), the two
// translation units that link HDF5; nothing else of common/ touches HDF5, and only they
// include this header.
//
// libhdf5 1.10.8 trusts a stored type when it converts values: a damaged precision,
// offset or float field made its conversion read past its buffer (SIGBUS in
// H5T__bit_copy: fuzz finding H3), and a damaged size sized its conversion buffer
// (0xFFFFFFFF bytes: finding S4). Integers and floats of 1, 2, 4 or 8 bytes whose bit
// fields lie inside their bytes pass; anything else is refused before H5Dread/H5Aread.
#pragma once
#include <hdf5.h>

#include <cstddef>

namespace forcescape::common {

inline bool sane_hdf5_number_type(hid_t t) {
  const H5T_class_t c = H5Tget_class(t);
  if (c != H5T_INTEGER && c != H5T_FLOAT) return false;
  const std::size_t size = H5Tget_size(t);
  if (size != 1 && size != 2 && size != 4 && size != 8) return false;
  const std::size_t bits = 8 * size, precision = H5Tget_precision(t);
  const int offset = H5Tget_offset(t);
  if (precision == 0 || offset < 0 || static_cast<std::size_t>(offset) + precision > bits) return false;
  if (c == H5T_FLOAT) {
    std::size_t spos = 0, epos = 0, esize = 0, mpos = 0, msize = 0;
    if (H5Tget_fields(t, &spos, &epos, &esize, &mpos, &msize) < 0) return false;
    if (spos >= bits || esize == 0 || esize > 32 || epos + esize > bits || msize == 0 || mpos + msize > bits)
      return false;
  }
  return true;
}

}  // namespace forcescape::common
