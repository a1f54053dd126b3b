// rrr/model/position_embedding: DINOv2's absolute position embedding, resized to the image.
//
// The checkpoint's pos_embed holds 1 + grid^2 tokens (cls + a grid x grid patch table). For an
// image of h x w patches the patch table is resized exactly as DINOv2 does: bicubic
// (align_corners = false, no antialias) with scale_factor ((h + 0.1) / grid, (w + 0.1) / grid) --
// a scale factor, not a target size, because PyTorch then maps source coordinates with
// grid / (h + 0.1), which differs from grid / h. Skipped only when h * w == grid^2 and the
// image is square (H == W). Computed in float32.
#pragma once

#include <torch/types.h>

namespace rrr {

// pos_embed (1, 1 + grid^2, C) -> (1, 1 + h*w, C).
torch::Tensor InterpolatePositionEmbedding(const torch::Tensor& pos_embed, int64_t grid_h, int64_t grid_w,
                                           bool square_image);

}  // namespace rrr
