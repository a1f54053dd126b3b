// rrr/reconstruct/metric_network: DA3-Metric on the anchoring frames.
#include "rrr/reconstruct/metric_network.h"

#include <torch/torch.h>

#include "rrr/core/error.h"
#include "rrr/core/log.h"
#include "rrr/model/mono_depth_network.h"

namespace rrr {

MetricDepthNetwork::MetricDepthNetwork(const std::string& checkpoint, const std::string& model_config,
                                       const std::string& device)
    : checkpoint_(checkpoint) {
  const ModelConfig config = ResolveMonoModelConfig(checkpoint, model_config);
  if (!config.mono()) {
    throw InputError(model_config.empty() ? checkpoint : model_config, "family",
                     "'" + ModelFamilyName(config.family) + "' is not a metric-depth network", "da3_mono (DA3-Metric)");
  }
  network_ = std::make_shared<MonoDepthNetworkImpl>(config, torch::TensorOptions().device(torch::Device(device)));
  MonoDepthNetwork holder(network_);
  const CheckpointLoadReport report = LoadCheckpoint(holder, checkpoint);
  RRR_LOG(kInfo) << checkpoint << ": metric-depth network, " << report.loaded << " tensors loaded (prefix '"
                 << report.prefix << "')";
  network_->eval();
}

MetricDepthNetwork::~MetricDepthNetwork() = default;

std::vector<std::vector<float>> MetricDepthNetwork::Predict(const std::vector<torch::Tensor>& images,
                                                            const std::vector<double>& focal_px,
                                                            MetricNetworkDepth rule) const {
  RRR_CHECK(!images.empty() && images.size() == focal_px.size())
      << images.size() << " images, " << focal_px.size() << " focal lengths";
  torch::NoGradGuard no_grad;
  const torch::Tensor clip = torch::cat(images, 1).to(torch::kFloat32);  // (1, K, 3, H, W): one sky quantile
  torch::Tensor depth = network_->forward(clip).depth;                   // (1, K, H, W)
  if (rule == MetricNetworkDepth::kFocal) {
    const torch::Tensor f = torch::tensor(focal_px, torch::kFloat64).to(depth.device()).unsqueeze(0);  // (1, K)
    depth = CanonicalToMetricDepth(depth, f);
  }
  depth = depth.to(torch::kCPU).contiguous();
  std::vector<std::vector<float>> maps;
  for (int64_t k = 0; k < depth.size(1); ++k) {
    const torch::Tensor d = depth.select(1, k).select(0, 0).contiguous();
    maps.emplace_back(d.data_ptr<float>(), d.data_ptr<float>() + d.numel());
  }
  return maps;
}

}  // namespace rrr
