// NumPy `.npy` arrays (format versions 1.0, 2.0 and 3.0): the header dictionary (`descr`,
// `fortran_order`, `shape`) and the raw C-order data. Written here rather than taken from a
// library: the format is one header line and a byte block, Debian packages no small reader of it
// (xtensor's xnpy brings the xtensor stack and throws std::runtime_error without the file), and
// every check must name the file (caoa::InputError).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace caoa {

struct NpyArray {
  std::string path;
  std::string descr;           // As in the header, e.g. "<f4", "<u4", "<f8", "|u1".
  std::vector<int64_t> shape;  // Empty for a 0-d array.
  std::vector<uint8_t> data;   // C order, little-endian as `descr` says (big-endian refused).

  int64_t NumElements() const;
  int ItemSize() const;  // From descr.
  // The data as this element type; InputError naming the file unless `descr` is exactly that
  // type ("<f4" for float, "<f8" double, "<u4" uint32_t, "<i4" int32_t, "<i8" int64_t, "|u1"
  // uint8_t) and, when `expected_shape` is not empty, the shape is that (-1 = any extent).
  template <typename T>
  std::vector<T> As(const std::vector<int64_t>& expected_shape = {}) const;
};

// Throws InputError naming `path` for a missing file, a bad magic string or version, a header that
// is not the dictionary NumPy writes, Fortran order, an unknown or big-endian dtype, or a data
// block whose size is not the shape's.
NpyArray ReadNpy(const std::string& path, uint64_t max_bytes = uint64_t{1} << 32);

}  // namespace caoa
