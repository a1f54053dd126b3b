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
// network does not have are ignored with one warning.
#pragma once

#include <string>
#include <vector>

#include "rrr/model/da3_network.h"
#include "rrr/model/model_config.h"

namespace rrr {

struct CheckpointLoadReport {
  std::string prefix;                    // the detected key prefix ("" for bare names)
  int64_t loaded = 0;                    // parameters filled
  std::vector<std::string> aliased;      // network names filled from a tied / legacy key
  std::vector<std::string> ignored;      // file keys the network does not use
};

CheckpointLoadReport LoadCheckpoint(Da3Network& network, const std::string& path);

// The architecture to build for `checkpoint`: the config file `model_config` when given; else the
// config rrr stored in the checkpoint's metadata (`rrr_model_config`, written by `rrr export` and
// `rrr train`); else R^3-Large, the shape of the released R^3 checkpoints, which carry none.
ModelConfig ResolveCheckpointModelConfig(const std::string& checkpoint, const std::string& model_config);

// The network input size the checkpoint was trained at (metadata `rrr_input_size`, "WxH", written by
// `rrr train` / `rrr export`): true and the sides when stored; false when absent; InputError naming
// the file when malformed.
bool CheckpointInputSize(const std::string& checkpoint, int* width, int* height);

}  // namespace rrr
