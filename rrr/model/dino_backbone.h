// rrr/model/dino_backbone: DA3's modified DINOv2 ViT (`backbone.pretrained`), with the
// local / global alternation, the camera token, out-layer taps and the R^3 features.
//
// Per frame: patch embed, prepend cls, add the interpolated pos_embed. Then for block i:
//  * i == alt_start - 1: memory_select_feat = mean over patches of the block's *input*
//    (R^3 keyframe novelty feature, no norm);
//  * i == alt_start: token 0 of every frame is overwritten by the camera token --
//    camera_token[0] (reference) for the reference frame, camera_token[1] for the others -- or
//    by the camera encoder's tokens when given;
//  * global blocks (i >= alt_start, i odd) attend across frames (full or frame-causal, optionally
//    against a KV cache); all others per frame, and their output is kept as local_x;
//  * out layers: feature = [local_x | norm(x)] of the patch tokens; camera token = token 0 of
//    [local_x | x], not normalised (only the last out layer's is kept);
//  * block alt_start - 1 and alt_start outputs, after the final norm, patches only, are exported
//    (the pre-global frame tokens used for keyframe novelty).
// RoPE: local positions (r + 1, c + 1), global ones all (1, 1), token 0 at (0, 0), from
// rope_start on; QK-norm from qknorm_start on. alt_start -1 (DA3-Metric / Mono): every block per
// frame, no camera token, no pre-global outputs; cat_token false: an out layer's feature is norm(x)
// alone (C wide) and the camera token output x's token 0. Reference-view reordering is not implemented:
// the reference is the first frame (DA3's "first" strategy; R^3 disables reordering).
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include <vector>

#include "rrr/model/attention.h"
#include "rrr/model/kv_cache.h"
#include "rrr/model/model_config.h"
#include "rrr/model/patch_embed.h"
#include "rrr/model/transformer_block.h"

namespace rrr {

struct BackboneForwardOptions {
  GlobalAttentionMode attention = GlobalAttentionMode::kFull;
  // (B, S, C) tokens replacing the camera token at alt_start (camera encoder), or undefined.
  torch::Tensor cam_tokens;
  // Index of the frame (within this call) that gets the reference camera token; -1: none
  // (a streaming step of a frame other than the stream's first).
  int64_t reference_frame = 0;
  // Streaming: the frames' keys / values are appended to (and attend over) this cache.
  FrameKVCache* cache = nullptr;
  std::vector<int64_t> frame_ids;  // ids of the S frames for the cache (default 0..S-1 after the held ones)
  bool commit_to_cache = true;     // keep the frames in the cache after the call
  // Training: run every block through CheckpointedCall (rrr/model/activation_checkpoint.h), so
  // the backward pass recomputes it instead of keeping its activations. Ignored with a cache.
  bool checkpoint_blocks = false;
};

struct BackboneOutput {
  std::vector<torch::Tensor> features;    // per out layer (B, S, h*w, 2C) [local | norm(global)]
  torch::Tensor camera_token;             // (B, S, 2C) token 0 of the last out layer, not normalised
  torch::Tensor frame_tokens_pre_global;  // (B, S, h*w, C) norm(output of block alt_start - 1)
  torch::Tensor frame_tokens_alt_start;   // (B, S, h*w, C) norm(output of block alt_start)
  torch::Tensor memory_select_feat;       // (B, S, C) mean over patches of block alt_start - 1's input
  int64_t grid_h = 0, grid_w = 0;
};

class DinoVisionTransformerImpl : public torch::nn::Module {
 public:
  DinoVisionTransformerImpl(const BackboneOptions& options, const torch::TensorOptions& tensor_options);

  // images: (B, S, 3, H, W), ImageNet-normalised, H and W multiples of the patch size.
  BackboneOutput forward(const torch::Tensor& images, const BackboneForwardOptions& options) const;

  const BackboneOptions& options() const { return options_; }

  PatchEmbed patch_embed{nullptr};
  torch::Tensor cls_token, camera_token, pos_embed;
  std::vector<Block> blocks;
  LayerNormLayer norm{nullptr};

 private:
  BackboneOptions options_;
};
TORCH_MODULE(DinoVisionTransformer);

// The `backbone` wrapper holding the ViT as `pretrained` (as in the official state dict).
class BackboneImpl : public torch::nn::Module {
 public:
  BackboneImpl(const BackboneOptions& options, const torch::TensorOptions& tensor_options);
  BackboneOutput forward(const torch::Tensor& images, const BackboneForwardOptions& options) const {
    return pretrained->forward(images, options);
  }
  DinoVisionTransformer pretrained{nullptr};
};
TORCH_MODULE(Backbone);

}  // namespace rrr
