// rrr/io/npy: NumPy .npy arrays (format versions 1.0, 2.0 and 3.0), read and written.
//
// Depth maps, confidences and camera matrices travel between rrr and the Python world
// (CUT3R, the official R^3 demo, evaluation scripts) as .npy files, so we read what numpy
// writes and write what numpy reads, byte for byte: the header is laid out exactly as
// numpy.lib.format does (sorted dict keys, 64-byte alignment, growth-axis padding).
// Only little-endian (or byte-order-free) numeric and bool dtypes are accepted; big-endian,
// object, structured and string dtypes are rejected with an InputError naming the file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rrr {

// A NumPy array held as raw bytes. C (row-major) order unless fortran_order.
struct NpyArray {
  std::string dtype;           // numpy descr: "<f4", "<f8", "|u1", "<u2", "<i4", "<i8", "|b1", ...
  std::vector<int64_t> shape;  // empty for a 0-d array (one element)
  bool fortran_order = false;
  std::vector<uint8_t> data;  // raw little-endian bytes, size = NumElements() * itemsize

  // Product of the shape (1 for a 0-d array).
  int64_t NumElements() const;
  // Bytes per element of dtype; InputError for an unsupported dtype.
  int64_t ItemSize() const;
  // Element values converted from any numeric or bool dtype, in storage order (InputError
  // for a non-numeric dtype).
  std::vector<float> ToFloat32() const;
  std::vector<double> ToFloat64() const;
};

NpyArray MakeNpyFloat32(const std::vector<int64_t>& shape, const float* values);
NpyArray MakeNpyFloat64(const std::vector<int64_t>& shape, const double* values);

// Parses the bytes of a .npy file; `source` names it in error messages.
NpyArray ParseNpy(const std::string& bytes, const std::string& source);
// The bytes of a .npy file: version 1.0, or 2.0 if the header needs more than 65535 bytes.
std::string SerializeNpy(const NpyArray& array);

NpyArray ReadNpy(const std::string& path);
void WriteNpy(const std::string& path, const NpyArray& array);  // atomic

}  // namespace rrr
