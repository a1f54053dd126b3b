// rrr/reconstruct/metric_network: a metric-depth network (DA3-Metric, rrr/model/mono_depth_network.h)
// as the metric-depth source of the reconstructor (`rrr reconstruct --metric-checkpoint FILE`).
//
// It runs only on the frames that anchor a segment -- the stream's first frame and, at each
// reset, bridge[0] or every bridge frame (stream.metric.pool) -- in one call per anchoring, on
// the frames' own network inputs (the R^3 resolution, as the official code does), in fp32.
// stream.metric.network_depth picks the output rule: "focal" = canonical depth * f / 300 with f
// the mean of the frame's fx and fy in network pixels (the known intrinsics when given, else the
// R^3 focal head's), DA3's metric rule; "raw" = the network's depth as metres (official R^3).
#pragma once

#include <torch/types.h>

#include <memory>
#include <string>
#include <vector>

#include "rrr/stream/stream_options.h"

namespace rrr {

class MonoDepthNetworkImpl;

class MetricDepthNetwork {
 public:
  // Loads `checkpoint` (architecture: `model_config` when given, else the file's rrr metadata, else
  // DA3METRIC-LARGE) onto `device`; InputError naming the file for a wrong or damaged checkpoint.
  MetricDepthNetwork(const std::string& checkpoint, const std::string& model_config, const std::string& device);
  ~MetricDepthNetwork();

  // Metric depth of each frame on its network grid (H x W, row-major). images: the frames' network
  // inputs, each (1, 1, 3, H, W) ImageNet-normalised; focal_px: mean focal per frame.
  std::vector<std::vector<float>> Predict(const std::vector<torch::Tensor>& images, const std::vector<double>& focal_px,
                                          MetricNetworkDepth rule) const;

  const std::string& checkpoint() const { return checkpoint_; }

 private:
  std::string checkpoint_;
  std::shared_ptr<MonoDepthNetworkImpl> network_;
};

}  // namespace rrr
