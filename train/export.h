// train/export: a training checkpoint -> a release safetensors file (`rrr export`). The file
// format and ExportWeights, which the end of `rrr train` calls, are rrr/model/weights_export.h.
#pragma once

#include <cstdint>
#include <string>

#include "rrr/model/weights_export.h"

namespace rrr {

// Rebuilds the network of a training checkpoint (its stored run options name the model config) and
// exports its weights; the optimiser state is not read. Returns the number of tensors written.
int64_t ExportCheckpoint(const std::string& checkpoint_path, const std::string& out_path,
                         ExportDtype dtype = ExportDtype::kF32);

}  // namespace rrr
