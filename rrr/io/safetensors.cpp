// rrr/io/safetensors: validating memory-mapped reader and atomic writer.
#include "rrr/io/safetensors.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>
#include <set>

#include <nlohmann/json.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"

namespace rrr {
namespace {

// A header bigger than this is not a checkpoint (DA3-Large's is ~80 kB); refusing it keeps a
// corrupted length from making us parse gigabytes of tensor data as JSON.
constexpr uint64_t kMaxHeaderBytes = 100ull << 20;
constexpr const char* kMetadataKey = "__metadata__";

using Json = nlohmann::ordered_json;

uint64_t ReadLittleEndianU64(const uint8_t* p) {
  uint64_t value = 0;
  for (int i = 7; i >= 0; --i) value = (value << 8) | p[i];
  return value;
}

std::string Quote(const std::string& s) { return "'" + s + "'"; }

}  // namespace

size_t SafetensorsDtypeSize(const std::string& dtype) {
  static const std::map<std::string, size_t> kSizes = {{"F64", 8}, {"F32", 4}, {"F16", 2}, {"BF16", 2}, {"I64", 8},
                                                       {"I32", 4}, {"I16", 2}, {"I8", 1},  {"U8", 1},   {"BOOL", 1}};
  const auto it = kSizes.find(dtype);
  return it == kSizes.end() ? 0 : it->second;
}

float HalfToFloat(uint16_t h) {
  const uint32_t sign = static_cast<uint32_t>(h & 0x8000u) << 16;
  const uint32_t exponent = (h >> 10) & 0x1fu;
  uint32_t mantissa = h & 0x3ffu;
  uint32_t bits;
  if (exponent == 0x1f) {  // inf / NaN: keep the payload
    bits = sign | 0x7f800000u | (mantissa << 13);
  } else if (exponent != 0) {  // normal
    bits = sign | ((exponent + 112u) << 23) | (mantissa << 13);
  } else if (mantissa == 0) {  // signed zero
    bits = sign;
  } else {  // subnormal half = normal float: shift the mantissa up to its leading one
    int e = 113;
    while ((mantissa & 0x400u) == 0) {
      mantissa <<= 1;
      --e;
    }
    bits = sign | (static_cast<uint32_t>(e) << 23) | ((mantissa & 0x3ffu) << 13);
  }
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

float BFloat16ToFloat(uint16_t h) {
  const uint32_t bits = static_cast<uint32_t>(h) << 16;
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

// The bytes of a file: a read-only mapping or an owned buffer.
struct SafetensorsReader::Storage {
  const uint8_t* data = nullptr;
  uint64_t size = 0;
  void* mapping = nullptr;
  std::string buffer;
  ~Storage() {
    if (mapping != nullptr) ::munmap(mapping, size);
  }
};

SafetensorsReader::SafetensorsReader(const std::string& path) : path_(path) {
  auto storage = std::make_shared<Storage>();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(path, "", std::string("cannot open file: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError(path, "", "not a regular file");
  }
  storage->size = static_cast<uint64_t>(st.st_size);
  if (storage->size > 0) {
    void* mapping = ::mmap(nullptr, storage->size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (mapping == MAP_FAILED) {
      ::close(fd);
      throw InputError(path, "", std::string("cannot map file: ") + std::strerror(errno));
    }
    storage->mapping = mapping;
    storage->data = static_cast<const uint8_t*>(mapping);
  }
  ::close(fd);
  storage_ = storage;
  Parse();
}

SafetensorsReader SafetensorsReader::FromBytes(std::string bytes, const std::string& source) {
  auto storage = std::make_shared<Storage>();
  storage->buffer = std::move(bytes);
  storage->data = reinterpret_cast<const uint8_t*>(storage->buffer.data());
  storage->size = storage->buffer.size();
  SafetensorsReader reader;
  reader.path_ = source;
  reader.storage_ = storage;
  reader.Parse();
  return reader;
}

void SafetensorsReader::Parse() {
  const uint8_t* bytes = storage_->data;
  const uint64_t file_size = storage_->size;
  if (file_size < 8) {
    throw InputError(path_, "header length", "file is " + std::to_string(file_size) + " bytes",
                     "at least 8 bytes (u64 header length)");
  }
  const uint64_t header_size = ReadLittleEndianU64(bytes);
  if (header_size > kMaxHeaderBytes) {
    throw InputError(path_, "header length",
                     "header length " + std::to_string(header_size) + " exceeds the " +
                         std::to_string(kMaxHeaderBytes) + "-byte cap",
                     "a safetensors file");
  }
  if (header_size > file_size - 8) {
    throw InputError(path_, "header length",
                     "header length " + std::to_string(header_size) + " runs past the end of the " +
                         std::to_string(file_size) + "-byte file",
                     "a complete file (truncated?)");
  }
  if (header_size < 2) {
    throw InputError(path_, "header", "header of " + std::to_string(header_size) + " bytes", "a JSON object");
  }
  data_area_ = bytes + 8 + header_size;
  data_size_ = file_size - 8 - header_size;

  // Parse with a callback that rejects duplicate keys (a plain parse keeps the last one,
  // which would let two entries silently shadow each other).
  std::vector<std::set<std::string>> open_objects;
  std::string duplicate;
  const auto callback = [&](int depth, Json::parse_event_t event, Json& parsed) {
    switch (event) {
      case Json::parse_event_t::object_start: open_objects.emplace_back(); break;
      case Json::parse_event_t::object_end:
        if (!open_objects.empty()) open_objects.pop_back();
        break;
      case Json::parse_event_t::key:
        if (!open_objects.empty() && parsed.is_string() &&
            !open_objects.back().insert(parsed.get<std::string>()).second && duplicate.empty()) {
          duplicate = parsed.get<std::string>();
        }
        break;
      default: break;
    }
    return true;
  };
  const char* header_begin = reinterpret_cast<const char*>(bytes + 8);
  Json header = Json::parse(header_begin, header_begin + header_size, callback,
                            /*allow_exceptions=*/false);
  if (header.is_discarded()) {
    throw InputError(path_, "header", "header is not well-formed UTF-8 JSON", "a JSON object");
  }
  if (!duplicate.empty()) {
    throw InputError(path_, "header", "duplicate key " + Quote(duplicate), "unique names");
  }
  if (!header.is_object()) throw InputError(path_, "header", "header is not a JSON object");

  for (auto it = header.begin(); it != header.end(); ++it) {
    const std::string& name = it.key();
    const Json& entry = it.value();
    if (name == kMetadataKey) {
      if (!entry.is_object()) {
        throw InputError(path_, kMetadataKey, "metadata is not an object", "string -> string map");
      }
      for (auto m = entry.begin(); m != entry.end(); ++m) {
        if (!m.value().is_string()) {
          throw InputError(path_, std::string(kMetadataKey) + "." + m.key(), "value is not a string", "a string");
        }
        metadata_[m.key()] = m.value().get<std::string>();
      }
      continue;
    }
    const std::string where = "tensor " + Quote(name);
    if (!entry.is_object()) throw InputError(path_, where, "entry is not an object");
    for (auto f = entry.begin(); f != entry.end(); ++f) {
      if (f.key() != "dtype" && f.key() != "shape" && f.key() != "data_offsets") {
        throw InputError(path_, where, "unknown field " + Quote(f.key()), "dtype, shape, data_offsets");
      }
    }
    SafetensorsTensorInfo info;
    info.name = name;
    const auto dtype_it = entry.find("dtype");
    if (dtype_it == entry.end() || !dtype_it->is_string()) {
      throw InputError(path_, where + " dtype", "missing or not a string", "a dtype name");
    }
    info.dtype = dtype_it->get<std::string>();
    const size_t element_size = SafetensorsDtypeSize(info.dtype);
    if (element_size == 0) {
      throw InputError(path_, where + " dtype", "unknown dtype " + Quote(info.dtype),
                       "F64, F32, F16, BF16, I64, I32, I16, I8, U8 or BOOL");
    }
    const auto shape_it = entry.find("shape");
    if (shape_it == entry.end() || !shape_it->is_array()) {
      throw InputError(path_, where + " shape", "missing or not a list", "a list of integers");
    }
    uint64_t elements = 1;
    bool overflow = false;
    for (const Json& d : *shape_it) {
      if (!d.is_number_unsigned()) {
        throw InputError(path_, where + " shape", "dimension " + d.dump() + " is not an integer",
                         "non-negative integers");
      }
      const uint64_t dim = d.get<uint64_t>();
      if (dim > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) overflow = true;
      if (dim != 0 && elements > std::numeric_limits<uint64_t>::max() / dim) overflow = true;
      if (!overflow) elements *= dim;
      info.shape.push_back(static_cast<int64_t>(dim));
    }
    const auto offsets_it = entry.find("data_offsets");
    if (offsets_it == entry.end() || !offsets_it->is_array() || offsets_it->size() != 2 ||
        !(*offsets_it)[0].is_number_unsigned() || !(*offsets_it)[1].is_number_unsigned()) {
      throw InputError(path_, where + " data_offsets", "missing or malformed", "[begin, end] non-negative integers");
    }
    info.begin = (*offsets_it)[0].get<uint64_t>();
    info.end = (*offsets_it)[1].get<uint64_t>();
    if (info.begin > info.end || info.end > data_size_) {
      throw InputError(path_, where + " data_offsets",
                       "[" + std::to_string(info.begin) + ", " + std::to_string(info.end) + ") is outside the " +
                           std::to_string(data_size_) + "-byte data area",
                       "begin <= end <= data size");
    }
    if (overflow || elements > std::numeric_limits<uint64_t>::max() / element_size ||
        elements * element_size != info.end - info.begin) {
      throw InputError(path_, where,
                       "shape x dtype size does not match the byte range " + std::to_string(info.end - info.begin),
                       "product(shape) * sizeof(dtype) bytes");
    }
    index_[name] = tensors_.size();
    tensors_.push_back(std::move(info));
  }

  // No two tensors may share bytes (zero-sized ones occupy none).
  std::vector<const SafetensorsTensorInfo*> by_offset;
  for (const auto& t : tensors_) {
    if (t.end > t.begin) by_offset.push_back(&t);
  }
  std::sort(by_offset.begin(), by_offset.end(), [](const auto* a, const auto* b) { return a->begin < b->begin; });
  for (size_t i = 1; i < by_offset.size(); ++i) {
    if (by_offset[i]->begin < by_offset[i - 1]->end) {
      throw InputError(path_, "tensor " + Quote(by_offset[i]->name) + " data_offsets",
                       "overlaps tensor " + Quote(by_offset[i - 1]->name), "disjoint byte ranges");
    }
  }
}

const SafetensorsTensorInfo* SafetensorsReader::Find(const std::string& name) const {
  const auto it = index_.find(name);
  return it == index_.end() ? nullptr : &tensors_[it->second];
}

const uint8_t* SafetensorsReader::Data(const SafetensorsTensorInfo& info) const {
  RRR_CHECK(info.begin <= info.end && info.end <= data_size_)
      << "tensor info " << info.name << " does not belong to " << path_;
  return data_area_ + info.begin;
}

std::vector<float> SafetensorsReader::ReadFloat32(const std::string& name) const {
  const SafetensorsTensorInfo* info = Find(name);
  if (info == nullptr) throw InputError(path_, "tensor " + Quote(name), "missing");
  const uint8_t* p = Data(*info);
  const size_t count = (info->end - info->begin) / SafetensorsDtypeSize(info->dtype);
  std::vector<float> out(count);
  if (info->dtype == "F32") {
    if (count > 0) std::memcpy(out.data(), p, count * sizeof(float));
  } else if (info->dtype == "F16" || info->dtype == "BF16") {
    const bool half = info->dtype == "F16";
    for (size_t i = 0; i < count; ++i) {
      const uint16_t bits = static_cast<uint16_t>(p[2 * i] | (p[2 * i + 1] << 8));
      out[i] = half ? HalfToFloat(bits) : BFloat16ToFloat(bits);
    }
  } else if (info->dtype == "F64") {
    for (size_t i = 0; i < count; ++i) {
      double d;
      std::memcpy(&d, p + 8 * i, sizeof d);
      out[i] = static_cast<float>(d);
    }
  } else {
    throw InputError(path_, "tensor " + Quote(name), "dtype " + info->dtype + " is not a float type",
                     "F32, F16, BF16 or F64");
  }
  return out;
}

void SafetensorsWriter::Add(const std::string& name, const std::string& dtype, const std::vector<int64_t>& shape,
                            const void* data, size_t bytes) {
  if (name.empty() || name == kMetadataKey) {
    throw InputError("safetensors writer", Quote(name), "reserved or empty tensor name");
  }
  if (index_.count(name) != 0) throw InputError("safetensors writer", Quote(name), "added twice");
  const size_t element_size = SafetensorsDtypeSize(dtype);
  if (element_size == 0) throw InputError("safetensors writer", Quote(name), "unknown dtype " + dtype);
  uint64_t elements = 1;
  for (int64_t d : shape) {
    if (d < 0) throw InputError("safetensors writer", Quote(name), "negative dimension");
    elements *= static_cast<uint64_t>(d);
  }
  if (elements * element_size != bytes) {
    throw InputError("safetensors writer", Quote(name),
                     "shape needs " + std::to_string(elements * element_size) + " bytes, got " + std::to_string(bytes));
  }
  Entry entry{name, dtype, shape, {}};
  if (bytes > 0) {
    const auto* p = static_cast<const uint8_t*>(data);
    entry.bytes.assign(p, p + bytes);
  }
  index_[name] = entries_.size();
  entries_.push_back(std::move(entry));
}

void SafetensorsWriter::AddFloat32(const std::string& name, const std::vector<int64_t>& shape, const float* data) {
  size_t elements = 1;
  for (int64_t d : shape) elements *= static_cast<size_t>(std::max<int64_t>(d, 0));
  Add(name, "F32", shape, data, elements * sizeof(float));
}

void SafetensorsWriter::SetMetadata(const std::string& key, const std::string& value) { metadata_[key] = value; }

void SafetensorsWriter::Write(const std::string& path) const {
  Json header = Json::object();
  if (!metadata_.empty()) {
    Json meta = Json::object();
    for (const auto& [k, v] : metadata_) meta[k] = v;
    header[kMetadataKey] = meta;
  }
  uint64_t offset = 0;
  for (const auto& e : entries_) {
    Json entry = Json::object();
    entry["dtype"] = e.dtype;
    entry["shape"] = e.shape;
    entry["data_offsets"] = {offset, offset + e.bytes.size()};
    header[e.name] = entry;
    offset += e.bytes.size();
  }
  std::string text;
  try {
    text = header.dump();
  } catch (const nlohmann::json::exception& ex) {
    throw InputError(path, "header", std::string("cannot encode header: ") + ex.what(), "UTF-8 names and metadata");
  }
  text.append((8 - text.size() % 8) % 8, ' ');
  uint8_t length[8];
  for (int i = 0; i < 8; ++i) length[i] = static_cast<uint8_t>((uint64_t{text.size()} >> (8 * i)) & 0xff);
  AtomicFileWriter out(path);
  out.Write(length, sizeof length);
  out.Write(text);
  for (const auto& e : entries_) out.Write(e.bytes.data(), e.bytes.size());
  out.Commit();
}

}  // namespace rrr
