// rrr/model/weights_export: a network's weights -> a release safetensors file (what `rrr export`,
// the end of `rrr train` and `network_bench --write-checkpoint` write).
//
// Only the network's parameters go in (no optimiser state, no step), under the official R^3 key
// names: `da3.` + the DepthAnything3Net state-dict name, the prefix of the official R3 wrapper's
// state dict (docs/r3_official.md a.6; its loader strips `net.` / `module.`, maps `model.` and adds
// `da3.`, so `da3.*` is taken as is). The tied DualDPT aux LayerNorm is stored once, under
// `head.scratch.output_conv2_aux.0.2.*`, as safetensors' save_file keeps a shared tensor (rrr's
// loader aliases the other three names to it). The model config goes into the metadata
// (`rrr_model_config`, YAML) so the file says what network it holds, and the training input size
// (`rrr_input_size`, "WxH").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace torch::nn {
class Module;
}  // namespace torch::nn

namespace rrr {

struct ModelConfig;

// The stored dtype of exported weights (f32, f16, bf16; metadata rrr_dtype).
enum class ExportDtype { kF32, kF16, kBf16 };
const std::vector<std::string>& ExportDtypeNames();  // in enumerator order

// Writes `network`'s parameters (see the header comment) atomically to `path` in `dtype`; a
// training input size (> 0) is recorded as `rrr_input_size` = "WxH", the size evaluation defaults
// to. Returns the number of tensors written.
int64_t ExportWeights(const torch::nn::Module& network, const ModelConfig& config, const std::string& path,
                      ExportDtype dtype = ExportDtype::kF32, int input_width = 0, int input_height = 0);

}  // namespace rrr
