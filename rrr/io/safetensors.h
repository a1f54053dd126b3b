// rrr/io/safetensors: reader and writer of the safetensors format (torch-free).
//
// Layout: a little-endian u64 N, an N-byte UTF-8 JSON header
//   {"<name>": {"dtype": "F32", "shape": [...], "data_offsets": [begin, end]}, ...,
//    "__metadata__": {"key": "value", ...}}
// padded with spaces, then the raw little-endian, row-major tensor bytes; offsets are
// relative to the first byte after the header, `end` exclusive.
//
// Checkpoints are untrusted input, so the reader validates everything in its constructor
// (header length within the file and below a cap, well-formed JSON without duplicate keys,
// known dtype, integer shape, offsets inside the data area and non-overlapping, shape x dtype
// size equal to the byte range, string metadata) and throws InputError naming the file and
// the tensor or field; afterwards every accessor is safe. The file is memory-mapped, so
// opening a 1.6 GB checkpoint reads only what is used.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

namespace rrr {

struct SafetensorsTensorInfo {
  std::string name;
  std::string dtype;  // "F32","F16","BF16","F64","I64","I32","I16","I8","U8","BOOL"
  std::vector<int64_t> shape;
  uint64_t begin = 0, end = 0;  // byte offsets in the data area, end exclusive
};

// Bytes per element of a safetensors dtype name; 0 for an unknown name.
size_t SafetensorsDtypeSize(const std::string& dtype);

// Exact (bit-level) IEEE half / bfloat16 to float conversions.
float HalfToFloat(uint16_t bits);
float BFloat16ToFloat(uint16_t bits);

class SafetensorsReader {
 public:
  // Memory-maps `path` and validates it; InputError on any problem.
  explicit SafetensorsReader(const std::string& path);
  // Parses an in-memory copy of a file (fuzzing, embedded data); `source` names it in errors.
  static SafetensorsReader FromBytes(std::string bytes, const std::string& source);

  const std::string& path() const { return path_; }
  const std::vector<SafetensorsTensorInfo>& tensors() const { return tensors_; }  // header order
  const SafetensorsTensorInfo* Find(const std::string& name) const;               // nullptr if absent
  const std::map<std::string, std::string>& metadata() const { return metadata_; }
  // Raw little-endian bytes of a tensor of this reader (info.end - info.begin of them).
  const uint8_t* Data(const SafetensorsTensorInfo& info) const;
  // F32 / F16 / BF16 / F64 converted to float; InputError for other dtypes or a missing name.
  std::vector<float> ReadFloat32(const std::string& name) const;

 private:
  struct Storage;
  SafetensorsReader() = default;
  void Parse();

  std::string path_;
  std::shared_ptr<const Storage> storage_;
  const uint8_t* data_area_ = nullptr;  // first byte after the header
  uint64_t data_size_ = 0;
  std::vector<SafetensorsTensorInfo> tensors_;
  std::unordered_map<std::string, size_t> index_;
  std::map<std::string, std::string> metadata_;
};

// Collects tensors and writes one file atomically (temporary file + rename), header padded
// with spaces to a multiple of 8 so the data area is 8-byte aligned. Tensors are written in
// the order they were added.
class SafetensorsWriter {
 public:
  void Add(const std::string& name, const std::string& dtype, const std::vector<int64_t>& shape, const void* data,
           size_t bytes);
  void AddFloat32(const std::string& name, const std::vector<int64_t>& shape, const float* data);
  void SetMetadata(const std::string& key, const std::string& value);
  void Write(const std::string& path) const;

 private:
  struct Entry {
    std::string name, dtype;
    std::vector<int64_t> shape;
    std::vector<uint8_t> bytes;
  };
  std::vector<Entry> entries_;
  std::unordered_map<std::string, size_t> index_;
  std::map<std::string, std::string> metadata_;
};

}  // namespace rrr
