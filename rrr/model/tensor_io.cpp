// rrr/model/tensor_io: safetensors <-> torch::Tensor.
#include "rrr/model/tensor_io.h"

#include <torch/torch.h>

#include <cstring>
#include <map>

#include "rrr/core/error.h"

namespace rrr {

torch::Tensor LoadTensorF32(const SafetensorsReader& reader, const std::string& name) {
  const SafetensorsTensorInfo* info = reader.Find(name);
  if (info == nullptr) throw InputError(reader.path(), "tensor '" + name + "'", "missing");
  torch::Tensor out = torch::empty(info->shape, torch::kFloat32);
  if (info->dtype == "F32") {
    if (out.numel() > 0) std::memcpy(out.data_ptr<float>(), reader.Data(*info), out.numel() * 4);
  } else {
    const std::vector<float> values = reader.ReadFloat32(name);
    if (!values.empty()) std::memcpy(out.data_ptr<float>(), values.data(), values.size() * 4);
  }
  return out;
}

namespace {
const char* DtypeName(const torch::Tensor& t, const std::string& name) {
  switch (t.scalar_type()) {
    case torch::kFloat32: return "F32";
    case torch::kFloat16: return "F16";
    case torch::kBFloat16: return "BF16";
    case torch::kFloat64: return "F64";
    case torch::kInt64: return "I64";
    case torch::kInt32: return "I32";
    case torch::kInt16: return "I16";
    case torch::kInt8: return "I8";
    case torch::kUInt8: return "U8";
    case torch::kBool: return "BOOL";
    default:
      throw InputError("safetensors writer", "tensor '" + name + "'",
                       std::string("unsupported dtype ") + c10::toString(t.scalar_type()));
  }
}
const std::map<std::string, torch::ScalarType>& TypesByName() {
  static const std::map<std::string, torch::ScalarType> types = {
      {"F32", torch::kFloat32}, {"F16", torch::kFloat16}, {"BF16", torch::kBFloat16}, {"F64", torch::kFloat64},
      {"I64", torch::kInt64},   {"I32", torch::kInt32},   {"I16", torch::kInt16},     {"I8", torch::kInt8},
      {"U8", torch::kUInt8},    {"BOOL", torch::kBool}};
  return types;
}
}  // namespace

torch::Tensor LoadTensorExact(const SafetensorsReader& reader, const std::string& name) {
  const SafetensorsTensorInfo* info = reader.Find(name);
  if (info == nullptr) throw InputError(reader.path(), "tensor '" + name + "'", "missing");
  const auto type = TypesByName().find(info->dtype);
  if (type == TypesByName().end()) {
    throw InputError(reader.path(), "tensor '" + name + "' dtype", info->dtype, "a dtype rrr writes");
  }
  torch::Tensor out = torch::empty(info->shape, type->second);
  if (out.numel() > 0) std::memcpy(out.data_ptr(), reader.Data(*info), out.nbytes());
  return out;
}

void AddTensor(SafetensorsWriter& writer, const std::string& name, const torch::Tensor& tensor) {
  const torch::Tensor t = tensor.detach().to(torch::kCPU).contiguous();
  writer.Add(name, DtypeName(t, name), t.sizes().vec(), t.data_ptr(), t.numel() * t.element_size());
}

void SaveTensors(const std::string& path, const std::vector<std::pair<std::string, torch::Tensor>>& tensors,
                 const std::map<std::string, std::string>& metadata) {
  SafetensorsWriter writer;
  for (const auto& [name, tensor] : tensors) AddTensor(writer, name, tensor);
  for (const auto& [key, value] : metadata) writer.SetMetadata(key, value);
  writer.Write(path);
}

}  // namespace rrr
