// rrr/model/kv_cache: the streaming KV cache of the cross-frame ("global") blocks.
//
// For every global block it keeps the post-q/k-norm, post-RoPE keys and the values of the
// context frames, frame-major, each frame's N tokens (camera token included) in one slot:
// storage (B * heads, capacity_tokens, head_dim). A streaming step stages the new frame's
// k / v in the slot after the held frames, attends over held + staged, and then either
// commits the frame (appends it, keyed by its frame id) or drops it. Any frame can be evicted
// by id; the later slots move down, so the held frames stay contiguous in cache order.
//
// Memory is proportional to the frames held: capacity grows by doubling when a frame does not
// fit (no up-front allocation for a maximum bank size), and the buffers are reused across
// steps instead of being reallocated (fresh large allocations are slow to first-touch).
// Because global blocks place every patch at RoPE position (1, 1), a cached key is valid for
// any later query frame, so attention against the cache equals the frame-causal batch forward.
#pragma once

#include <torch/types.h>

#include <cstdint>
#include <vector>

namespace rrr {

// One global block's keys and values.
class KVCacheLayer {
 public:
  // Writes k, v (BH, T_new, d) after the held tokens (growing the buffers if needed) and
  // returns views of held + staged keys / values, (BH, held_tokens + T_new, d).
  std::pair<torch::Tensor, torch::Tensor> Stage(const torch::Tensor& k, const torch::Tensor& v);
  torch::Tensor keys() const;  // (BH, held_tokens, d) view; undefined when empty
  torch::Tensor values() const;
  int64_t held_tokens() const { return held_tokens_; }
  int64_t staged_tokens() const { return staged_tokens_; }
  int64_t capacity_tokens() const { return k_.defined() ? k_.size(1) : 0; }
  size_t bytes() const;

 private:
  friend class FrameKVCache;
  void Reserve(int64_t tokens, const torch::Tensor& like);
  torch::Tensor k_, v_;
  int64_t held_tokens_ = 0;
  int64_t staged_tokens_ = 0;
};

class FrameKVCache {
 public:
  FrameKVCache() = default;

  // The held frames, in cache (= attention) order.
  const std::vector<int64_t>& frame_ids() const { return frame_ids_; }
  int64_t num_frames() const { return static_cast<int64_t>(frame_ids_.size()); }
  bool Contains(int64_t frame_id) const;
  int64_t tokens_per_frame() const { return tokens_per_frame_; }
  // Bytes allocated by all layers (capacity, not only the held frames).
  size_t bytes() const;

  // Removes a frame from every layer; Error if it is not held.
  void Evict(int64_t frame_id);
  // Drops everything (keeps nothing allocated).
  void Clear();
  // Replaces the contents with saved ones (a resumed stream, Reconstructor::RestoreState):
  // `keys` / `values` per global block, (BH, frame_ids.size() * tokens_per_frame, d), copied into
  // buffers of `capacity_tokens` tokens, the capacity the saved cache had, so that the resumed
  // steps compute on the same memory layout as the uninterrupted ones.
  void Restore(const std::vector<int64_t>& frame_ids, int64_t tokens_per_frame, int64_t capacity_tokens,
               const std::vector<torch::Tensor>& keys, const std::vector<torch::Tensor>& values);
  int num_layers() const { return static_cast<int>(layers_.size()); }
  const KVCacheLayer& layer(int global_index) const { return layers_.at(global_index); }

  // --- used by the backbone during a forward ---
  // Prepares the staging of `frame_ids.size()` new frames of `tokens_per_frame` tokens for
  // `num_layers` global blocks; Error if an id is already held or the token count changes.
  void BeginStep(const std::vector<int64_t>& frame_ids, int64_t tokens_per_frame, int num_layers);
  KVCacheLayer& layer(int global_index) { return layers_.at(global_index); }
  // Appends the staged frames (all layers must have staged them) or drops them.
  void EndStep(bool commit);

 private:
  std::vector<KVCacheLayer> layers_;
  std::vector<int64_t> frame_ids_;
  std::vector<int64_t> staged_ids_;
  int64_t tokens_per_frame_ = 0;
};

}  // namespace rrr
