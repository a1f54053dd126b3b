// rrr/model/position_embedding: bicubic pos-embed interpolation (DINOv2 rule).
#include "rrr/model/position_embedding.h"

#include <torch/torch.h>

#include <cmath>

#include "rrr/core/error.h"

namespace rrr {

torch::Tensor InterpolatePositionEmbedding(const torch::Tensor& pos_embed, int64_t grid_h, int64_t grid_w,
                                           bool square_image) {
  const int64_t n = pos_embed.size(1) - 1;
  const int64_t dim = pos_embed.size(2);
  if (grid_h * grid_w == n && square_image) return pos_embed;
  const int64_t m = static_cast<int64_t>(std::lround(std::sqrt(static_cast<double>(n))));
  RRR_CHECK(m * m == n) << "pos_embed holds " << n << " patch tokens, not a square grid";
  const torch::Tensor pe = pos_embed.to(torch::kFloat32);
  const torch::Tensor cls = pe.narrow(1, 0, 1);
  const torch::Tensor grid = pe.narrow(1, 1, n).reshape({1, m, m, dim}).permute({0, 3, 1, 2});
  constexpr double kOffset = 0.1;  // DINOv2's interpolate_offset
  const std::vector<double> scale = {(static_cast<double>(grid_h) + kOffset) / static_cast<double>(m),
                                     (static_cast<double>(grid_w) + kOffset) / static_cast<double>(m)};
  namespace F = torch::nn::functional;
  torch::Tensor resized =
      F::interpolate(grid, F::InterpolateFuncOptions()
                               .scale_factor(scale)
                               .mode(torch::kBicubic)
                               .align_corners(false)
                               .recompute_scale_factor(false));  // use the factor itself (PyTorch's default), silently
  RRR_CHECK(resized.size(2) == grid_h && resized.size(3) == grid_w)
      << "pos-embed interpolation gave " << resized.sizes() << " for a " << grid_h << "x" << grid_w << " grid";
  resized = resized.permute({0, 2, 3, 1}).reshape({1, grid_h * grid_w, dim});
  return torch::cat({cls, resized}, 1).to(pos_embed.dtype());
}

}  // namespace rrr
