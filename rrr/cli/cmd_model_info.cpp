// rrr model-info: parameters of a DA3 / R^3 network per module and in total, from its model
// config alone (the network is built on the meta device: no weights, no memory).
#include <torch/torch.h>

#include <iostream>

#include "rrr/cli/commands.h"
#include "rrr/core/enum_names.h"
#include "rrr/model/da3_network.h"
#include "rrr/model/mono_depth_network.h"
#include "rrr/model/model_config.h"
#include "rrr/model/parameter_summary.h"

namespace rrr::cli {

void RegisterModelInfo(CLI::App& app) {
  struct Args {
    std::string model_config;
    int depth = 2;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "model-info", "Parameter counts of the network a model config describes, per module and in total");
  cmd->add_option("--model-config", args->model_config, "model config (configs/model/*.yaml or a parity model.json)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--depth", args->depth, "module levels to list (1: backbone, head, cam_dec, cam_enc)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print one JSON object (with total_params) instead of a table");
  cmd->callback([args] {
    const ModelConfig config = LoadModelConfig(args->model_config);
    const torch::TensorOptions meta = torch::TensorOptions().device(torch::kMeta);
    const ParameterSummary summary = config.mono() ? SummarizeParameters(*MonoDepthNetwork(config, meta), args->depth)
                                                   : SummarizeParameters(*Da3Network(config, meta), args->depth);
    if (args->json) {
      std::cout << ParameterSummaryJson(
                       summary, {{"model_config", args->model_config}, {"family", ModelFamilyName(config.family)}})
                << std::endl;
    } else {
      std::cout << args->model_config << " (family " << ModelFamilyName(config.family) << ", decoder "
                << EnumName(config.camera.decoder, CameraDecoderKindNames()) << ")\n"
                << ParameterSummaryTable(summary);
    }
  });
}

}  // namespace rrr::cli
