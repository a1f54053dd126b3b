// rrr/model/head_layers: parameter-holding layers without random initialisation.
#include "rrr/model/head_layers.h"

#include <torch/torch.h>

#include "rrr/model/cpu_kernels.h"

namespace rrr {

Conv2dLayerImpl::Conv2dLayerImpl(int64_t in_channels, int64_t out_channels, int64_t kernel, int64_t stride_,
                                 int64_t padding_, bool with_bias, const torch::TensorOptions& options)
    : stride(stride_), padding(padding_) {
  weight = register_parameter("weight", torch::empty({out_channels, in_channels, kernel, kernel}, options));
  if (with_bias) bias = register_parameter("bias", torch::empty({out_channels}, options));
}

torch::Tensor Conv2dLayerImpl::forward(const torch::Tensor& x) const {
  return torch::conv2d(x, weight, bias, {stride, stride}, {padding, padding});
}

ConvTranspose2dLayerImpl::ConvTranspose2dLayerImpl(int64_t in_channels, int64_t out_channels, int64_t kernel,
                                                   int64_t stride_, const torch::TensorOptions& options)
    : stride(stride_) {
  weight = register_parameter("weight", torch::empty({in_channels, out_channels, kernel, kernel}, options));
  bias = register_parameter("bias", torch::empty({out_channels}, options));
}

torch::Tensor ConvTranspose2dLayerImpl::forward(const torch::Tensor& x) const {
  return torch::conv_transpose2d(x, weight, bias, {stride, stride});
}

LinearLayerImpl::LinearLayerImpl(int64_t in_features, int64_t out_features, const torch::TensorOptions& options) {
  weight = register_parameter("weight", torch::empty({out_features, in_features}, options));
  bias = register_parameter("bias", torch::empty({out_features}, options));
}

torch::Tensor LinearLayerImpl::forward(const torch::Tensor& x) const {
  if (CpuLinearApplies(x, weight)) return CpuLinear(x, weight, bias);  // both cores, one pool (cpu_kernels.h)
  return torch::linear(x, weight, bias);
}

LayerNormLayerImpl::LayerNormLayerImpl(int64_t dim, double eps_, const torch::TensorOptions& options) : eps(eps_) {
  weight = register_parameter("weight", torch::empty({dim}, options));
  bias = register_parameter("bias", torch::empty({dim}, options));
}

torch::Tensor LayerNormLayerImpl::forward(const torch::Tensor& x) const {
  // Under bf16 autocast a bf16 input meets fp32 weights; normalise in the weights' precision, as
  // CUDA autocast does for layer_norm (LibTorch 1.13's CPU kernel rejects mixed dtypes).
  if (x.scalar_type() != weight.scalar_type())
    return torch::layer_norm(x.to(weight.scalar_type()), {weight.size(0)}, weight, bias, eps);
  return torch::layer_norm(x, {weight.size(0)}, weight, bias, eps);
}

}  // namespace rrr
