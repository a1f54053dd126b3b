// train/train_modes: the modes of a training config, as enums (read and written by name only at the
// options boundary, rrr/core/options.h EnumField). Torch-free, so that the losses, the options
// schema and the process-group setup share them.
#pragma once

#include <string>
#include <vector>

namespace rrr {

// Which ordered pairs (i, j) the relative-pose loss averages over (loss.pairs: causal, all).
enum class SupervisedPairs {
  kCausal,  // i < j: past -> current, the frame-causal training of the paper (official triu(1))
  kAll,     // every i != j
};

// Where a dataset's depth supervision comes from (depth_target: ground_truth, teacher).
enum class DepthTarget {
  kGroundTruth,  // the dataset's own depth
  kTeacher,      // the frozen DA3 teacher's depth (loss.depth_teacher)
};

// Which depth fixes a clip's scene scale s, the unit of its translation targets (loss.scene_scale).
enum class SceneScaleSource {
  kClipMean,    // mean over the clip's frames of each frame's median ground-truth depth
  kFirstFrame,  // the median ground-truth depth of the clip's first frame with valid depth: the
                // frame every later frame attends to under frame-causal attention, so the unit of a
                // prediction never depends on frames the network cannot see
};

// How the depth loss removes the scene's scale (loss.depth_normalization).
enum class DepthNormalization {
  kFrameMedian,  // the paper: prediction and target each divided by their own per-frame median
  kSceneScale,   // target divided by the clip's scene scale s, prediction as it is: the network's depth
                 // is then in the unit of its translations, which a metric anchor on depth needs
};

// The network forward's precision (precision: fp32, bf16).
enum class TrainPrecision {
  kFp32,
  kBf16,  // bf16 autocast for the forward; losses and the backward stay fp32
};
// Its names, in enumerator order (the config's spelling, also for messages).
inline const std::vector<std::string>& TrainPrecisionNames() {
  static const std::vector<std::string> names = {"fp32", "bf16"};
  return names;
}

// The c10d back-end asked for (distributed.backend: auto, nccl, gloo).
enum class BackendChoice {
  kAuto,  // NCCL for CUDA ranks when built in, Gloo otherwise
  kNccl,
  kGloo,
};

}  // namespace rrr
