// rrr/model/dino_backbone: the DA3 / R^3 ViT forward.
#include "rrr/model/dino_backbone.h"

#include <torch/torch.h>

#include <algorithm>

#include "rrr/core/error.h"
#include "rrr/model/activation_checkpoint.h"
#include "rrr/model/position_embedding.h"
#include "rrr/model/rotary_embedding_2d.h"

namespace rrr {

DinoVisionTransformerImpl::DinoVisionTransformerImpl(const BackboneOptions& o, const torch::TensorOptions& to)
    : options_(o) {
  const int64_t c = o.embed_dim;
  patch_embed = register_module("patch_embed", PatchEmbed(o.patch_size, 3, c, to));
  cls_token = register_parameter("cls_token", torch::empty({1, 1, c}, to));
  if (o.cross_frame()) camera_token = register_parameter("camera_token", torch::empty({1, 2, c}, to));
  pos_embed =
      register_parameter("pos_embed", torch::empty({1, 1 + int64_t{o.pos_embed_grid} * o.pos_embed_grid, c}, to));
  auto list = register_module("blocks", torch::nn::ModuleList());
  for (int i = 0; i < o.depth; ++i) {
    BlockOptions bo;
    bo.dim = c;
    bo.num_heads = o.num_heads;
    bo.mlp_hidden = o.mlp_hidden();
    bo.qk_norm = o.HasQkNorm(i);
    bo.norm_eps = o.block_norm_eps;
    bo.qk_norm_eps = o.qk_norm_eps;
    blocks.push_back(Block(bo, to));
    list->push_back(blocks.back());
  }
  norm = register_module("norm", LayerNormLayer(c, o.final_norm_eps, to));
}

BackboneOutput DinoVisionTransformerImpl::forward(const torch::Tensor& images, const BackboneForwardOptions& fo) const {
  const BackboneOptions& o = options_;
  RRR_CHECK(images.dim() == 5 && images.size(2) == 3) << "images must be (B, S, 3, H, W), got " << images.sizes();
  const int64_t b = images.size(0), s = images.size(1), img_h = images.size(3), img_w = images.size(4);
  const int64_t p = o.patch_size;
  if (img_h % p != 0 || img_w % p != 0 || img_h == 0 || img_w == 0) {
    throw InputError("images", "shape",
                     std::to_string(img_h) + "x" + std::to_string(img_w) + " is not a multiple of the patch size " +
                         std::to_string(p),
                     "H and W multiples of the patch");
  }
  const int64_t gh = img_h / p, gw = img_w / p, n = 1 + gh * gw, c = o.embed_dim;

  torch::Tensor x = patch_embed->forward(images.reshape({b * s, 3, img_h, img_w}));
  x = torch::cat({cls_token.expand({b * s, 1, c}), x}, 1);
  x = x + InterpolatePositionEmbedding(pos_embed, gh, gw, img_h == img_w);
  x = x.view({b, s, n, c});

  const bool use_rope = o.HasRope(o.depth - 1);
  RopeTable rope_local, rope_global;
  if (use_rope) {
    rope_local = MakeRopeTable(gh, gw, o.head_dim(), o.rope_freq, /*global=*/false, x.options());
    rope_global = MakeRopeTable(gh, gw, o.head_dim(), o.rope_freq, /*global=*/true, x.options());
  }

  FrameKVCache* cache = fo.cache;
  // Streaming steps (a cache) are inference: nothing to checkpoint.
  const bool checkpoint = fo.checkpoint_blocks && cache == nullptr && torch::GradMode::is_enabled();
  if (cache != nullptr) {
    std::vector<int64_t> ids = fo.frame_ids;
    if (ids.empty()) {
      int64_t next = 0;
      for (int64_t id : cache->frame_ids()) next = std::max(next, id + 1);
      for (int64_t f = 0; f < s; ++f) ids.push_back(next + f);
    }
    RRR_CHECK(static_cast<int64_t>(ids.size()) == s) << ids.size() << " frame ids for " << s << " frames";
    cache->BeginStep(ids, n, o.NumGlobalBlocks());
  }

  BackboneOutput out;
  out.grid_h = gh;
  out.grid_w = gw;
  const int last_out = o.out_layers.back();
  torch::Tensor local_x = x;
  int global_index = 0;
  try {
    for (int i = 0; i < o.depth; ++i) {
      if (o.cross_frame() && i == o.alt_start - 1) {
        out.memory_select_feat = x.narrow(2, 1, n - 1).mean(2);
      }
      if (o.cross_frame() && i == o.alt_start) {
        // In place, as the official code does: local_x (the same tensor) sees the token too.
        // When training, autograd has saved x for the pre-global outputs above; write into a copy
        // so their saved tensors are not modified in place.
        if (torch::GradMode::is_enabled()) {
          x = x.clone();
          local_x = x;
        }
        if (fo.cam_tokens.defined()) {
          RRR_CHECK(fo.cam_tokens.dim() == 3 && fo.cam_tokens.size(0) == b && fo.cam_tokens.size(1) == s)
              << "cam_tokens must be (B, S, C)";
          x.select(2, 0).copy_(fo.cam_tokens);
        } else {
          x.select(2, 0).copy_(camera_token.select(1, 1).unsqueeze(1).expand({b, s, c}));
          if (fo.reference_frame >= 0 && fo.reference_frame < s) {
            x.select(2, 0).select(1, fo.reference_frame).copy_(camera_token.select(1, 0).expand({b, c}));
          }
        }
      }
      const bool rope_here = o.HasRope(i);
      if (o.IsGlobalBlock(i)) {
        FrameLayout layout;
        layout.frames = s;
        layout.tokens_per_frame = n;
        layout.mode = fo.attention;
        layout.cache = cache != nullptr ? &cache->layer(global_index) : nullptr;
        if (checkpoint) {
          const Block block = blocks[i];
          const RopeTable rope = rope_here ? rope_global : RopeTable();
          x = CheckpointedCall(
                  [block, rope, layout](const torch::Tensor& in) {
                    return block->forward(in, rope.defined() ? &rope : nullptr, &layout);
                  },
                  x.reshape({b, s * n, c}))
                  .view({b, s, n, c});
        } else {
          x = blocks[i]
                  ->forward(x.reshape({b, s * n, c}), rope_here ? &rope_global : nullptr, &layout)
                  .view({b, s, n, c});
        }
        ++global_index;
      } else {
        if (checkpoint) {
          const Block block = blocks[i];
          const RopeTable rope = rope_here ? rope_local : RopeTable();
          x = CheckpointedCall(
                  [block, rope](const torch::Tensor& in) {
                    return block->forward(in, rope.defined() ? &rope : nullptr, nullptr);
                  },
                  x.reshape({b * s, n, c}))
                  .view({b, s, n, c});
        } else {
          x = blocks[i]
                  ->forward(x.reshape({b * s, n, c}), rope_here ? &rope_local : nullptr, nullptr)
                  .view({b, s, n, c});
        }
        local_x = x;
      }
      if (std::find(o.out_layers.begin(), o.out_layers.end(), i) != o.out_layers.end()) {
        if (o.cat_token) {
          out.features.push_back(torch::cat({local_x.narrow(2, 1, n - 1), norm->forward(x.narrow(2, 1, n - 1))}, -1));
          if (i == last_out) out.camera_token = torch::cat({local_x.select(2, 0), x.select(2, 0)}, -1);
        } else {
          out.features.push_back(norm->forward(x.narrow(2, 1, n - 1)));
          if (i == last_out) out.camera_token = x.select(2, 0);
        }
      }
      if (o.cross_frame() && i == o.alt_start - 1) out.frame_tokens_pre_global = norm->forward(x.narrow(2, 1, n - 1));
      if (o.cross_frame() && i == o.alt_start) out.frame_tokens_alt_start = norm->forward(x.narrow(2, 1, n - 1));
    }
  } catch (...) {
    if (cache != nullptr) cache->EndStep(false);
    throw;
  }
  if (cache != nullptr) cache->EndStep(fo.commit_to_cache);
  return out;
}

BackboneImpl::BackboneImpl(const BackboneOptions& options, const torch::TensorOptions& tensor_options) {
  pretrained = register_module("pretrained", DinoVisionTransformer(options, tensor_options));
}

}  // namespace rrr
