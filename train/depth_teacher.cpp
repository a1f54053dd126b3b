// train/depth_teacher: see depth_teacher.h.
#include "train/depth_teacher.h"

#include <limits>

#include "rrr/core/error.h"
#include "rrr/model/autocast.h"
#include "rrr/model/checkpoint_loader.h"
#include "rrr/model/model_config.h"

namespace rrr {

DepthTeacher::DepthTeacher(const TrainDepthTeacherOptions& options, const torch::Device& device, bool bf16)
    : options_(options), device_(device), bf16_(bf16) {
  const ModelConfig config = LoadModelConfig(options.model_config);
  network_ = Da3Network(config, torch::TensorOptions().device(device));
  LoadCheckpoint(network_, options.checkpoint);
  network_->eval();
  for (auto& p : network_->parameters()) p.set_requires_grad(false);
}

TeacherDepth DepthTeacher::Predict(const torch::Tensor& images) const {
  RRR_CHECK(images.dim() == 5 && images.size(2) == 3) << "images must be (B,S,3,H,W), got " << images.sizes();
  torch::NoGradGuard no_grad;
  NetworkForwardOptions forward;
  forward.attention = GlobalAttentionMode::kFull;
  forward.compute_depth = true;
  forward.compute_ray = false;
  forward.compute_camera = false;
  NetworkOutput out;
  {
    const BfloatAutocast autocast(bf16_, device_);
    out = network_->forward(images.to(device_), forward);
  }
  RRR_CHECK(out.depth.defined() && out.depth_conf.defined()) << "the teacher network has no depth output";
  TeacherDepth result;
  result.depth = out.depth.to(torch::kFloat32);
  const torch::Tensor conf = out.depth_conf.to(torch::kFloat32);
  const torch::Tensor usable = torch::isfinite(result.depth) & (result.depth > 0) & torch::isfinite(conf);
  // Per-frame confidence threshold, the quantile over that frame's usable pixels only.
  const int64_t batch = conf.size(0), frames = conf.size(1);
  torch::Tensor threshold = torch::empty({batch, frames, 1, 1}, conf.options());
  const torch::Tensor flat_conf = conf.flatten(2), flat_usable = usable.flatten(2);
  for (int64_t b = 0; b < batch; ++b) {
    for (int64_t f = 0; f < frames; ++f) {
      const torch::Tensor values = flat_conf[b][f].masked_select(flat_usable[b][f]);
      threshold[b][f] = values.numel() == 0 ? std::numeric_limits<float>::infinity()
                                            : torch::quantile(values, options_.mask_quantile).item<float>();
    }
  }
  result.mask = usable & (conf >= threshold);
  return result;
}

TeacherDepth DepthTeacher::Targets(const ClipTensors& batch, const std::vector<bool>& use_teacher) const {
  RRR_CHECK(static_cast<int64_t>(use_teacher.size()) == batch.images.size(0))
      << use_teacher.size() << " flags for " << batch.images.size(0) << " clips";
  std::vector<int64_t> clips;
  for (std::size_t b = 0; b < use_teacher.size(); ++b) {
    if (use_teacher[b]) clips.push_back(static_cast<int64_t>(b));
  }
  if (clips.empty()) return {batch.depth, batch.mask};
  TeacherDepth targets{batch.depth.clone(), batch.mask.clone()};
  const torch::Tensor index = torch::tensor(clips, torch::kLong);
  const TeacherDepth teacher = Predict(batch.images.index_select(0, index));
  targets.depth.index_copy_(0, index, teacher.depth.to(targets.depth.device()));
  targets.mask.index_copy_(0, index, teacher.mask.to(targets.mask.device()));
  return targets;
}

}  // namespace rrr
