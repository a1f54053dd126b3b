// train/export: a training checkpoint -> release safetensors (see export.h).
#include "train/export.h"

#include <torch/torch.h>

#include "rrr/core/options.h"
#include "rrr/model/da3_network.h"
#include "rrr/model/model_config.h"
#include "rrr/model/weights_export.h"
#include "train/checkpoint.h"
#include "train/train_options.h"

namespace rrr {

int64_t ExportCheckpoint(const std::string& checkpoint_path, const std::string& out_path, ExportDtype dtype) {
  const TrainingState state = ReadCheckpointState(checkpoint_path);
  TrainOptions options;
  ApplyYamlText(VisitOf(options), state.options_yaml, checkpoint_path + " (stored run options)");
  const ModelConfig config = LoadModelConfig(options.model.config);
  Da3Network network(config);
  LoadCheckpoint(checkpoint_path, *network, /*optimizer=*/nullptr);
  return ExportWeights(*network, config, out_path, dtype, options.data.image_width, options.data.image_height);
}

}  // namespace rrr
