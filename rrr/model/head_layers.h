// rrr/model/head_layers: the conv / transposed-conv / linear / layer-norm layers of the heads.
//
// They hold their parameters under the PyTorch names ("weight", "bias") so that state-dict
// keys match the official checkpoints, and allocate them *uninitialised* on the device the
// caller chooses instead of running a random init as torch::nn does: weights always come from
// a checkpoint (or from an explicit initialisation in benchmarks), and a DA3-Large network can
// then be built in no time, even on the meta device just to count and name its parameters.
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

namespace rrr {

// Conv2d: weight (out, in, k, k), optional bias (out); square kernel, stride and padding.
class Conv2dLayerImpl : public torch::nn::Module {
 public:
  Conv2dLayerImpl(int64_t in_channels, int64_t out_channels, int64_t kernel, int64_t stride, int64_t padding, bool bias,
                  const torch::TensorOptions& options);
  torch::Tensor forward(const torch::Tensor& x) const;

  torch::Tensor weight, bias;  // bias undefined when built without one
  int64_t stride, padding;
};
TORCH_MODULE(Conv2dLayer);

// ConvTranspose2d with kernel == stride and no padding (the DPT resize layers): weight (in, out, k, k).
class ConvTranspose2dLayerImpl : public torch::nn::Module {
 public:
  ConvTranspose2dLayerImpl(int64_t in_channels, int64_t out_channels, int64_t kernel, int64_t stride,
                           const torch::TensorOptions& options);
  torch::Tensor forward(const torch::Tensor& x) const;

  torch::Tensor weight, bias;
  int64_t stride;
};
TORCH_MODULE(ConvTranspose2dLayer);

// Linear: weight (out, in), bias (out).
class LinearLayerImpl : public torch::nn::Module {
 public:
  LinearLayerImpl(int64_t in_features, int64_t out_features, const torch::TensorOptions& options);
  torch::Tensor forward(const torch::Tensor& x) const;

  torch::Tensor weight, bias;
};
TORCH_MODULE(LinearLayer);

// LayerNorm over the last dimension, with affine weight and bias.
class LayerNormLayerImpl : public torch::nn::Module {
 public:
  LayerNormLayerImpl(int64_t dim, double eps, const torch::TensorOptions& options);
  torch::Tensor forward(const torch::Tensor& x) const;

  torch::Tensor weight, bias;
  double eps;
};
TORCH_MODULE(LayerNormLayer);

}  // namespace rrr
