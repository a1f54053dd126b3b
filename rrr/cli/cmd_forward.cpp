// rrr forward: one network forward on a parity-case input file, written under the reference key
// names (data/parity/README.md), so anyone can check the port against the official code.
#include <torch/torch.h>

#include <cstdio>
#include <thread>

#include "rrr/cli/commands.h"
#include "rrr/model/forward_export.h"

namespace rrr::cli {

void RegisterForward(CLI::App& app) {
  auto args = std::make_shared<ForwardExportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "forward",
      "Run the DA3 / R^3 network on the images of a safetensors input file and write every output under the "
      "parity fixtures' key names (see data/parity/README.md)");
  cmd->add_option("--model-config", args->model_config, "model config (configs/model/*.yaml or a case's model.json)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--weights", args->weights, "safetensors checkpoint (DA3 'model.*', R^3 'da3.*' / 'model.*' / bare)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--inputs", args->inputs,
                  "safetensors holding 'images' (da3) or 'images_imagenet_normalized' (r3), (B,S,3,H,W), "
                  "ImageNet-normalised; 'cond_extrinsics' / 'cond_intrinsics' for --condition")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "output safetensors file (written atomically)")->required();
  AddEnumOption(cmd, "--attention", args->attention, GlobalAttentionModeNames(),
                "global-block attention: full (bidirectional) or causal (frame f sees frames <= f)");
  cmd->add_flag("--condition", args->condition,
                "da3 only: also run with cond_extrinsics / cond_intrinsics fed to the camera encoder and write the "
                "posecond/ keys");
  cmd->add_option("--frames", args->frames, "use only the first N views of the input (0 = all)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--device", args->device, "where the forward runs: cpu, cuda or cuda:N")->capture_default_str();
  AddEnumOption(cmd, "--precision", args->precision, NetworkPrecisionNames(),
                "fp32, or bf16 (autocast on the device: products in bf16, norms and reductions in fp32)");
  cmd->callback([args] {
    const auto written = RunForwardExport(*args);
    std::printf("wrote %zu tensors to %s\n", written.size(), args->out.c_str());
    for (const auto& [name, shape] : written) {
      std::printf("  %s [", name.c_str());
      for (size_t i = 0; i < shape.size(); ++i) std::printf("%s%lld", i ? ", " : "", static_cast<long long>(shape[i]));
      std::printf("]\n");
    }
  });
}

}  // namespace rrr::cli
