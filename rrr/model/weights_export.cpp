// rrr/model/weights_export: see weights_export.h.
#include "rrr/model/weights_export.h"

#include <torch/torch.h>

#include <map>
#include <utility>
#include <vector>

#include "rrr/core/enum_names.h"
#include "rrr/core/error.h"
#include "rrr/core/options.h"
#include "rrr/model/model_config.h"
#include "rrr/model/tensor_io.h"

namespace rrr {
namespace {

// The aux LayerNorm copies 1..3 are the same tensor as copy 0 (see checkpoint_loader.h).
bool IsTiedAuxCopy(const std::string& name) {
  static const std::string kStem = "head.scratch.output_conv2_aux.";
  if (name.compare(0, kStem.size(), kStem) != 0) return false;
  const std::string rest = name.substr(kStem.size());
  return rest.size() > 4 && rest[0] >= '1' && rest[0] <= '3' && rest.compare(1, 3, ".2.") == 0;
}

torch::Dtype DtypeOf(ExportDtype dtype) {
  switch (dtype) {
    case ExportDtype::kF16: return torch::kFloat16;
    case ExportDtype::kBf16: return torch::kBFloat16;
    case ExportDtype::kF32: break;
  }
  return torch::kFloat32;
}

}  // namespace

const std::vector<std::string>& ExportDtypeNames() {
  static const std::vector<std::string> names = {"f32", "f16", "bf16"};
  return names;
}

int64_t ExportWeights(const torch::nn::Module& network, const ModelConfig& config, const std::string& path,
                      ExportDtype dtype, int input_width, int input_height) {
  torch::NoGradGuard no_grad;
  std::vector<std::pair<std::string, torch::Tensor>> tensors;
  for (const auto& item : network.named_parameters(/*recurse=*/true)) {
    if (IsTiedAuxCopy(item.key())) continue;
    tensors.emplace_back("da3." + item.key(), item.value().detach().to(torch::kCPU, DtypeOf(dtype)).contiguous());
  }
  ModelConfig copy = config;
  std::map<std::string, std::string> metadata = {
      {"format", "pt"}, {"rrr_model_config", ToYaml(copy)}, {"rrr_dtype", EnumName(dtype, ExportDtypeNames())}};
  if (input_width > 0 && input_height > 0) {
    metadata["rrr_input_size"] = std::to_string(input_width) + "x" + std::to_string(input_height);
  }
  SaveTensors(path, tensors, metadata);
  return static_cast<int64_t>(tensors.size());
}

}  // namespace rrr
