// rrr/model/rotary_embedding_2d: DA3's 2D rotary position embedding (RoPE).
//
// Every token has an integer (y, x) position. Of each head's d channels the first d/2 are
// rotated by y and the last d/2 by x; within a half of D = d/2 channels the frequencies are
// base^(-2k/D), k < D/2, the angle table is repeated twice (D entries) and the rotation is
// "rotate-half": t * cos + [-t2, t1] * sin. Position rules (official _prepare_rope):
//  * per-frame ("local") blocks: patch (r, c) -> (r + 1, c + 1), token 0 -> (0, 0);
//  * cross-frame ("global") blocks: every patch -> (1, 1), token 0 -> (0, 0), so RoPE marks only
//    patch vs camera token there and cached keys of any frame stay valid for any query frame.
#pragma once

#include <torch/types.h>

namespace rrr {

// cos / sin of every token of one frame, (N, head_dim), N = 1 + grid_h * grid_w.
struct RopeTable {
  torch::Tensor cos, sin;
  bool defined() const { return cos.defined(); }
};

// The table of a frame of grid_h x grid_w patches; `global` selects the (1, 1) rule.
RopeTable MakeRopeTable(int64_t grid_h, int64_t grid_w, int64_t head_dim, double base, bool global,
                        const torch::TensorOptions& options);

// Applies the rotation to t (..., F, N, head_dim) for a table of N tokens: any number of leading
// dims, the token axis second to last (frames of a global sequence are a separate axis F or
// folded into the leading dims).
torch::Tensor ApplyRope(const torch::Tensor& t, const RopeTable& table);

}  // namespace rrr
