// rrr/model/tensor_io: safetensors <-> torch::Tensor.
//
// The one place where checkpoint and fixture bytes become tensors (and back), so that the
// dtype rules (F32 / F16 / BF16 / F64 read as float32) and the error messages naming the file
// and tensor are the same everywhere.
#pragma once

#include <torch/types.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "rrr/io/safetensors.h"

namespace rrr {

// A float32 CPU tensor of the stored shape; InputError if absent or not a float dtype.
torch::Tensor LoadTensorF32(const SafetensorsReader& reader, const std::string& name);

// A tensor of the stored shape and dtype (any dtype SaveTensors writes), bit for bit; InputError if
// absent or of another dtype.
torch::Tensor LoadTensorExact(const SafetensorsReader& reader, const std::string& name);

// Adds one tensor (moved to CPU, made contiguous) to `writer` under its own dtype.
void AddTensor(SafetensorsWriter& writer, const std::string& name, const torch::Tensor& tensor);

// Writes the tensors (any of float32/16, bfloat16, float64, int64/32/16/8, uint8, bool; moved to
// CPU and made contiguous) in the given order, atomically, with string metadata.
void SaveTensors(const std::string& path, const std::vector<std::pair<std::string, torch::Tensor>>& tensors,
                 const std::map<std::string, std::string>& metadata);

}  // namespace rrr
