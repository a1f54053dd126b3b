// train/depth_teacher: the frozen DA3 network whose depth supervises real-world clips.
//
// The paper (§3.4, "Depth Loss") supervises the depth head with ground truth on synthetic data and
// with the depth of a frozen pretrained DA3 on real-world sequences, the supervised pixels chosen by
// the teacher's confidence. The teacher sees each clip's preprocessed views at once (DA3's full
// multi-view attention), in eval mode and without gradients. Which pixels count is not stated by the
// paper; rrr keeps, per frame, the pixels whose teacher confidence is at or above the frame's
// `mask_quantile` quantile (0.3: the least confident 30% are left out) and whose depth is positive
// and finite. The depth loss normalises every frame by its own median, so the teacher's arbitrary
// depth scale does not matter; translation targets keep the ground-truth scene scale
// (docs/training.md, "Scene scale").
#pragma once

#include <torch/torch.h>

#include <vector>

#include "rrr/model/da3_network.h"
#include "train/clip_batch.h"
#include "train/train_options.h"

namespace rrr {

struct TeacherDepth {
  torch::Tensor depth;  // (B, S, H, W) float32
  torch::Tensor mask;   // (B, S, H, W) bool: supervised pixels
};

class DepthTeacher {
 public:
  // Builds the network of options.model_config (family da3) on `device` and loads options.checkpoint;
  // with `bf16` its forward runs under bf16 autocast (the run's precision), its outputs in fp32.
  DepthTeacher(const TrainDepthTeacherOptions& options, const torch::Device& device, bool bf16 = false);

  // Depth and supervision mask for (B, S, 3, H, W) ImageNet-normalised images.
  TeacherDepth Predict(const torch::Tensor& images) const;

  // The depth targets of a micro-batch: ground truth (`batch.depth`, `batch.mask`) for the clips
  // whose `use_teacher` entry is false, the teacher's for the others.
  TeacherDepth Targets(const ClipTensors& batch, const std::vector<bool>& use_teacher) const;

 private:
  TrainDepthTeacherOptions options_;
  torch::Device device_;
  bool bf16_ = false;
  Da3Network network_{nullptr};
};

}  // namespace rrr
