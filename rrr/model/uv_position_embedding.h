// rrr/model/uv_position_embedding: the DPT heads' additive UV sin/cos position embedding.
//
// DA3's DualDPT adds 0.1 * [sincos(C/2, u) | sincos(C/2, v)] to a (N, C, ph, pw) feature map
// after each projection and before the output convolutions. u and v span an aspect-correct
// rectangle normalised by its diagonal (u in +-(a/sqrt(a^2+1))(pw-1)/pw, v in
// +-(1/sqrt(a^2+1))(ph-1)/ph, a = W/H of the *image*), and sincos(D, p) = [sin(p w_k), cos(p w_k)]
// with w_k = 100^(-k/(D/2)), k < D/2. Computed in float32 with the same operations as the
// official code, so the result matches it to the last bit or two.
#pragma once

#include <torch/types.h>

namespace rrr {

// The embedding is separable: channels [0, C/2) depend on the column only (u), [C/2, C) on the row
// only (v). These are the two factors, already scaled by `ratio`: u (C/2, pw), v (C/2, ph).
struct UvEmbeddingAxes {
  torch::Tensor u, v;
};
UvEmbeddingAxes UvPositionEmbeddingAxes(int64_t channels, int64_t ph, int64_t pw, int64_t image_width,
                                        int64_t image_height, const torch::TensorOptions& options, double ratio = 0.1);

// The (C, ph, pw) embedding (already scaled by `ratio`) for a map of that size in an image of
// image_width x image_height pixels. C must be a multiple of 4.
torch::Tensor UvPositionEmbedding(int64_t channels, int64_t ph, int64_t pw, int64_t image_width, int64_t image_height,
                                  const torch::TensorOptions& options, double ratio = 0.1);

// x + UvPositionEmbedding(...) broadcast over the batch, bit for bit, computed from the two axes
// without materialising the embedding; x is (N, C, ph, pw).
torch::Tensor AddUvPositionEmbedding(const torch::Tensor& x, int64_t image_width, int64_t image_height,
                                     double ratio = 0.1);

}  // namespace rrr
