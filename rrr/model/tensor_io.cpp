// rrr/model/tensor_io: safetensors <-> torch::Tensor.
#include "rrr/model/tensor_io.h"

#include <torch/torch.h>

#include <cstring>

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
}  // namespace

void SaveTensors(const std::string& path,
                 const std::vector<std::pair<std::string, torch::Tensor>>& tensors,
                 const std::map<std::string, std::string>& metadata) {
  SafetensorsWriter writer;
  for (const auto& [name, tensor] : tensors) {
    const torch::Tensor t = tensor.detach().to(torch::kCPU).contiguous();
    writer.Add(name, DtypeName(t, name), t.sizes().vec(), t.data_ptr(), t.numel() * t.element_size());
  }
  for (const auto& [key, value] : metadata) writer.SetMetadata(key, value);
  writer.Write(path);
}

}  // namespace rrr
