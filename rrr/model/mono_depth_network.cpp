// rrr/model/mono_depth_network: composition of the DA3-Metric / DA3-Mono network.
#include "rrr/model/mono_depth_network.h"

#include <torch/torch.h>

#include "rrr/core/error.h"

namespace rrr {

namespace {
constexpr double kSkyThreshold = 0.3;  // compute_sky_mask: non-sky where sky < 0.3
constexpr double kSkyQuantile = 0.99;  // sky pixels take this quantile of the non-sky depth
constexpr int64_t kSkyMinPixels = 10;  // both sets need more than this many pixels
}  // namespace

torch::Tensor FillSkyWithFarDepth(const torch::Tensor& depth, const torch::Tensor& sky, torch::Tensor* fill) {
  RRR_CHECK(depth.sizes() == sky.sizes()) << "depth " << depth.sizes() << " and sky " << sky.sizes();
  *fill = torch::Tensor();
  const torch::Tensor non_sky = sky < kSkyThreshold;
  const int64_t non_sky_count = non_sky.sum().item<int64_t>();
  const int64_t sky_count = non_sky.numel() - non_sky_count;
  if (non_sky_count <= kSkyMinPixels || sky_count <= kSkyMinPixels) return depth;
  // torch.quantile's linear rule, in its float32 arithmetic: rank = q * (n - 1) as a float32 product,
  // then lerp(v[floor(rank)], v[ceil(rank)], rank - floor(rank)).
  const torch::Tensor sorted = std::get<0>(torch::sort(depth.masked_select(non_sky).to(torch::kFloat32)));
  const torch::Tensor rank =
      torch::full({}, static_cast<float>(kSkyQuantile), sorted.options()) * static_cast<float>(non_sky_count - 1);
  const torch::Tensor below = rank.floor(), above = rank.ceil();
  const torch::Tensor v_lo = sorted.index({below.to(torch::kLong)}), v_hi = sorted.index({above.to(torch::kLong)});
  *fill = torch::lerp(v_lo, v_hi, rank - below).to(depth.dtype());
  return torch::where(non_sky, depth, *fill);
}

torch::Tensor CanonicalToMetricDepth(const torch::Tensor& depth, const torch::Tensor& focal_px,
                                     double canonical_focal) {
  RRR_CHECK(canonical_focal > 0) << "canonical focal " << canonical_focal;
  torch::Tensor f = focal_px.to(depth.dtype());
  while (f.dim() < depth.dim()) f = f.unsqueeze(-1);
  return depth * (f / canonical_focal);
}

MonoDepthNetworkImpl::MonoDepthNetworkImpl(const ModelConfig& config, const torch::TensorOptions& to)
    : config_(config) {
  config_.Check();
  if (!config_.mono()) {
    throw InputError("model config", "family",
                     "MonoDepthNetwork builds the da3_mono family, not " + ModelFamilyName(config_.family), "da3_mono");
  }
  config_.head.dim_in = config_.backbone.feature_dim();
  config_.head.patch_size = config_.backbone.patch_size;
  backbone_ = register_module("backbone", Backbone(config_.backbone, to));
  head_ = register_module("head", DptHead(config_.head, to));
}

MonoDepthOutput MonoDepthNetworkImpl::forward(const torch::Tensor& images) const {
  RRR_CHECK(images.dim() == 5) << "images must be (B, S, 3, H, W), got " << images.sizes();
  MonoDepthOutput out;
  BackboneForwardOptions options;
  options.reference_frame = -1;
  out.backbone = backbone_->forward(images, options);
  DptOutput dense = head_->forward(out.backbone.features, images.size(3), images.size(4));
  out.depth_head = dense.depth;
  out.sky = dense.sky;
  out.depth = FillSkyWithFarDepth(dense.depth, dense.sky, &out.sky_depth);
  return out;
}

CheckpointLoadReport LoadCheckpoint(MonoDepthNetwork& network, const std::string& path) {
  return LoadCheckpointInto(*network, network->config().weights_prefix, path);
}

ModelConfig ResolveMonoModelConfig(const std::string& checkpoint, const std::string& model_config) {
  // DA3METRIC-LARGE (da3metric-large.yaml): ViT-L, every block per frame, DPT head of width 256.
  return ResolveCheckpointModelConfig(checkpoint, model_config,
                                      "family: da3_mono\n"
                                      "backbone:\n  alt_start: -1\n  qknorm_start: -1\n  rope_start: -1\n"
                                      "  cat_token: false\n  out_layers: [4, 11, 17, 23]\n"
                                      "head:\n  ray_branch: false\n"
                                      "camera:\n  decoder: none\n",
                                      "the DA3METRIC-LARGE default config");
}

}  // namespace rrr
