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

torch::Tensor UvPositionEmbedding(int64_t channels, int64_t ph, int64_t pw, int64_t image_width,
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
  // meshgrid(indexing="xy") gives (ph, pw) grids: u varies along columns, v along rows.
  const torch::Tensor u = xs.view({1, pw}).expand({ph, pw});
  const torch::Tensor v = ys.view({ph, 1}).expand({ph, pw});
  const torch::Tensor emb_u = SinCos(channels / 2, u);  // (ph*pw, C/2)
  const torch::Tensor emb_v = SinCos(channels / 2, v);
  torch::Tensor emb = torch::cat({emb_u, emb_v}, -1).view({ph, pw, channels}) * ratio;
  return emb.permute({2, 0, 1});
}

torch::Tensor AddUvPositionEmbedding(const torch::Tensor& x, int64_t image_width, int64_t image_height,
                                     double ratio) {
  RRR_CHECK(x.dim() == 4) << "expected (N, C, h, w), got " << x.sizes();
  const torch::Tensor pe =
      UvPositionEmbedding(x.size(1), x.size(2), x.size(3), image_width, image_height, x.options(), ratio);
  return x + pe.unsqueeze(0);
}

}  // namespace rrr
