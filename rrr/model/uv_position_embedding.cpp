// rrr/model/uv_position_embedding: DA3 head_utils create_uv_grid + position_grid_to_embed.
#include "rrr/model/uv_position_embedding.h"

#include <torch/torch.h>

#include <cmath>

#include "rrr/core/error.h"

namespace rrr {
namespace {

// make_sincos_pos_embed(D, pos): (M, D) = [sin(pos * omega) | cos(pos * omega)], omega_k = 100^(-k/(D/2)).
torch::Tensor SinCos(int64_t dim, const torch::Tensor& pos) {
  torch::Tensor omega = torch::arange(dim / 2, pos.options().dtype(torch::kFloat32));
  omega = omega / (static_cast<double>(dim) / 2.0);
  // Python's `1.0 / 100 ** omega` is reciprocal(pow(tensor(100.), omega)) * 1.0.
  omega = torch::reciprocal(torch::pow(torch::scalar_tensor(100.0, omega.options()), omega));
  const torch::Tensor out = torch::outer(pos.reshape({-1}), omega);
  return torch::cat({torch::sin(out), torch::cos(out)}, 1);
}

}  // namespace

UvEmbeddingAxes UvPositionEmbeddingAxes(int64_t channels, int64_t ph, int64_t pw, int64_t image_width,
                                        int64_t image_height, const torch::TensorOptions& options, double ratio) {
  RRR_CHECK(channels % 4 == 0) << "UV position embedding needs a multiple of 4 channels, got " << channels;
  RRR_CHECK(ph > 0 && pw > 0 && image_width > 0 && image_height > 0);
  // create_uv_grid(pw, ph, aspect_ratio=W/H): the spans in double, the linspace in the map's dtype.
  const double aspect = static_cast<double>(image_width) / static_cast<double>(image_height);
  const double diag = std::pow(aspect * aspect + 1.0, 0.5);
  const double span_x = aspect / diag;
  const double span_y = 1.0 / diag;
  const double right_x = span_x * static_cast<double>(pw - 1) / static_cast<double>(pw);
  const double bottom_y = span_y * static_cast<double>(ph - 1) / static_cast<double>(ph);
  const torch::Tensor xs = torch::linspace(-right_x, right_x, pw, options);
  const torch::Tensor ys = torch::linspace(-bottom_y, bottom_y, ph, options);
  // The official code embeds the (ph, pw) meshgrid element by element; u only varies along columns
  // and v along rows, so embedding the pw column values and the ph row values gives the same
  // numbers (same operations on the same floats, then the same * ratio).
  UvEmbeddingAxes axes;
  axes.u = (SinCos(channels / 2, xs) * ratio).t();  // (C/2, pw)
  axes.v = (SinCos(channels / 2, ys) * ratio).t();  // (C/2, ph)
  return axes;
}

torch::Tensor UvPositionEmbedding(int64_t channels, int64_t ph, int64_t pw, int64_t image_width, int64_t image_height,
                                  const torch::TensorOptions& options, double ratio) {
  const UvEmbeddingAxes axes = UvPositionEmbeddingAxes(channels, ph, pw, image_width, image_height, options, ratio);
  const int64_t half = channels / 2;
  return torch::cat(
      {axes.u.view({half, 1, pw}).expand({half, ph, pw}), axes.v.view({half, ph, 1}).expand({half, ph, pw})}, 0);
}

torch::Tensor AddUvPositionEmbedding(const torch::Tensor& x, int64_t image_width, int64_t image_height, double ratio) {
  RRR_CHECK(x.dim() == 4) << "expected (N, C, h, w), got " << x.sizes();
  const int64_t c = x.size(1), ph = x.size(2), pw = x.size(3), half = c / 2;
  const UvEmbeddingAxes axes = UvPositionEmbeddingAxes(c, ph, pw, image_width, image_height, x.options(), ratio);
  // Two broadcast additions instead of a materialised (C, ph, pw) embedding: at the head's full
  // resolution that tensor cost more time to build (sin, cos, cat, scale) than the convolution
  // after it, on every frame.
  const torch::Tensor u = axes.u.view({1, half, 1, pw}), v = axes.v.view({1, half, ph, 1});
  if (torch::GradMode::is_enabled() && x.requires_grad()) {  // out= has no autograd
    return torch::cat({x.narrow(1, 0, half) + u, x.narrow(1, half, half) + v}, 1);
  }
  torch::Tensor out = torch::empty(x.sizes(), x.options().memory_format(torch::MemoryFormat::Contiguous));
  torch::Tensor out_u = out.narrow(1, 0, half), out_v = out.narrow(1, half, half);
  at::add_out(out_u, x.narrow(1, 0, half), u);
  at::add_out(out_v, x.narrow(1, half, half), v);
  return out;
}

}  // namespace rrr
