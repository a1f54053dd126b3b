// rrr/model/rotary_embedding_2d: 2D RoPE tables and rotation.
#include "rrr/model/rotary_embedding_2d.h"

#include <torch/torch.h>

namespace rrr {

RopeTable MakeRopeTable(int64_t grid_h, int64_t grid_w, int64_t head_dim, double base, bool global,
                        const torch::TensorOptions& options) {
  const int64_t n = 1 + grid_h * grid_w;
  auto ipos = torch::zeros({n, 2}, torch::kInt64);
  auto acc = ipos.accessor<int64_t, 2>();
  for (int64_t r = 0; r < grid_h; ++r) {
    for (int64_t c = 0; c < grid_w; ++c) {
      acc[1 + r * grid_w + c][0] = global ? 1 : r + 1;
      acc[1 + r * grid_w + c][1] = global ? 1 : c + 1;
    }
  }
  // Frequencies as the official code computes them, in float32: 1 / base^(arange(0, D, 2) / D).
  const int64_t half = head_dim / 2;  // D
  const auto f32 = torch::TensorOptions().dtype(torch::kFloat32);
  torch::Tensor exponents = torch::arange(0, half, 2, f32) / static_cast<double>(half);
  torch::Tensor inv_freq = 1.0 / torch::pow(base, exponents);  // (D/2)
  torch::Tensor angles_y = ipos.select(1, 0).to(torch::kFloat32).unsqueeze(1) * inv_freq.unsqueeze(0);
  torch::Tensor angles_x = ipos.select(1, 1).to(torch::kFloat32).unsqueeze(1) * inv_freq.unsqueeze(0);
  angles_y = torch::cat({angles_y, angles_y}, -1);  // (N, D)
  angles_x = torch::cat({angles_x, angles_x}, -1);
  const torch::Tensor angles = torch::cat({angles_y, angles_x}, -1);  // (N, d)
  return RopeTable{angles.cos().to(options), angles.sin().to(options)};
}

torch::Tensor ApplyRope(const torch::Tensor& t, const RopeTable& table) {
  const int64_t d = t.size(-1);
  const int64_t quarter = d / 4;
  // rotate-half within each of the two halves: [a, b | c, e] -> [-b, a | -e, c].
  const auto parts = t.split(quarter, -1);
  const torch::Tensor rotated = torch::cat({-parts[1], parts[0], -parts[3], parts[2]}, -1);
  return t * table.cos + rotated * table.sin;
}

}  // namespace rrr
