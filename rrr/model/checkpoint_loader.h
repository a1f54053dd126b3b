// rrr/model/checkpoint_loader: loading DA3 and R^3 safetensors checkpoints into Da3Network.
//
// Key conventions accepted (the network's own names are the DepthAnything3Net ones,
// backbone.pretrained.* / head.* / cam_dec.* / cam_enc.*):
//  * DA3 files: prefix `model.` (the DepthAnything3 wrapper);
//  * R^3 files: `da3.` (the R3 wrapper), `model.`, `net.` / `module.` (+ `da3.` / `model.`), or bare;
//    the prefix is detected as the one that names the most network parameters (ties go to the
//    config's weights_prefix).
//  * The DualDPT aux LayerNorm (head.scratch.output_conv2_aux.{0..3}.2) is one tied module:
//    files store it once under `.0.2.` (safetensors keeps the alphabetically first name) or all
//    four copies; absent `.1.2.`-`.3.2.` entries are aliased to `.0.2.`.
//  * Legacy R^3 files with only cam_dec.fc_rel_conf get it copied into fc_rel_conf_t.
//  * F32 / F16 / BF16 / F64 tensors are converted to the parameter's dtype.
// Every missing key and every shape mismatch is reported by name in one InputError; keys the
// network does not have are ignored with one warning. LoadInitialization is the cross-family
// variant for starting a training run.
#pragma once

#include <string>
#include <vector>

#include "rrr/model/da3_network.h"
#include "rrr/model/model_config.h"

namespace rrr {

struct CheckpointLoadReport {
  std::string prefix;                // the detected key prefix ("" for bare names)
  int64_t loaded = 0;                // parameters filled
  std::vector<std::string> aliased;  // network names filled from a tied / legacy key
  std::vector<std::string> ignored;  // file keys the network does not use
};

CheckpointLoadReport LoadCheckpoint(Da3Network& network, const std::string& path);

// The same for any module whose parameter names are the file's keys after a prefix
// (`configured_prefix` wins ties in the prefix detection); used for the DA3-Metric network.
CheckpointLoadReport LoadCheckpointInto(torch::nn::Module& network, const std::string& configured_prefix,
                                        const std::string& path);

// What LoadInitialization did, by network tensor name (file keys for `unused`).
struct InitializationReport {
  std::string path;
  std::string prefix;                    // the detected key prefix of the file
  std::vector<std::string> loaded;       // filled from the file (tied / legacy aliases included)
  std::vector<std::string> initialized;  // absent from the file: kept at the network's initial values
  std::vector<std::string> unused;       // file keys the network does not have (e.g. DA3's cam_enc.* for R^3)
  std::vector<std::string> aliased;      // the loaded names that came from a tied / legacy key
};

// Starts a network from a checkpoint of either family (the trainer's model.init_checkpoint): an
// R^3 network from DA3 weights, a DA3 network from an R^3 file, or the same family. Tensors both
// have are loaded exactly (names mapped as LoadCheckpoint maps them); the tensors only one
// family has -- R^3's relative pair head and absolute FoV head (cam_dec.rel_backbone, fc_rel_*,
// fc_abs_fov), DA3's camera encoder (cam_enc.*) -- keep the network's initial values when the
// file lacks them. Any other missing tensor and every shape mismatch is an InputError naming it.
InitializationReport LoadInitialization(Da3Network& network, const std::string& path);

// The architecture to build for `checkpoint`: the config file `model_config` when given; else the
// config rrr stored in the checkpoint's metadata (`rrr_model_config`, written by `rrr export` and
// `rrr train`); else R^3-Large, the shape of the released R^3 checkpoints, which carry none.
ModelConfig ResolveCheckpointModelConfig(const std::string& checkpoint, const std::string& model_config);
// The same rule with another architecture for files without metadata: `fallback_yaml` (a model config's
// text), named `fallback_name` in errors (the DA3-Metric network's, ResolveMonoModelConfig).
ModelConfig ResolveCheckpointModelConfig(const std::string& checkpoint, const std::string& model_config,
                                         const std::string& fallback_yaml, const std::string& fallback_name);

// The network input size the checkpoint was trained at (metadata `rrr_input_size`, "WxH", written by
// `rrr train` / `rrr export`): true and the sides when stored; false when absent; InputError naming
// the file when malformed.
bool CheckpointInputSize(const std::string& checkpoint, int* width, int* height);

}  // namespace rrr
