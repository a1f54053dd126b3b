// rrr/model/kv_cache: per-global-block key/value storage keyed by frame id.
#include "rrr/model/kv_cache.h"

#include <torch/torch.h>

#include <algorithm>

#include "rrr/core/error.h"

namespace rrr {

void KVCacheLayer::Reserve(int64_t tokens, const torch::Tensor& like) {
  const int64_t capacity = capacity_tokens();
  if (k_.defined() && tokens <= capacity) return;
  int64_t new_capacity = std::max<int64_t>(tokens, 2 * capacity);
  torch::Tensor k = torch::empty({like.size(0), new_capacity, like.size(2)}, like.options());
  torch::Tensor v = torch::empty_like(k);
  if (held_tokens_ > 0) {
    k.narrow(1, 0, held_tokens_).copy_(k_.narrow(1, 0, held_tokens_));
    v.narrow(1, 0, held_tokens_).copy_(v_.narrow(1, 0, held_tokens_));
  }
  k_ = k;
  v_ = v;
}

std::pair<torch::Tensor, torch::Tensor> KVCacheLayer::Stage(const torch::Tensor& k, const torch::Tensor& v) {
  RRR_CHECK(k.dim() == 3 && k.sizes() == v.sizes()) << "staged k/v must be (BH, T, d)";
  if (k_.defined()) {
    RRR_CHECK(k.size(0) == k_.size(0) && k.size(2) == k_.size(2) && k.dtype() == k_.dtype() &&
              k.device() == k_.device())
        << "KV cache holds (" << k_.size(0) << ", *, " << k_.size(2) << ") but got " << k.sizes();
  }
  Reserve(held_tokens_ + k.size(1), k);
  k_.narrow(1, held_tokens_, k.size(1)).copy_(k);
  v_.narrow(1, held_tokens_, v.size(1)).copy_(v);
  staged_tokens_ = k.size(1);
  const int64_t total = held_tokens_ + staged_tokens_;
  return {k_.narrow(1, 0, total), v_.narrow(1, 0, total)};
}

torch::Tensor KVCacheLayer::keys() const { return held_tokens_ > 0 ? k_.narrow(1, 0, held_tokens_) : torch::Tensor(); }
torch::Tensor KVCacheLayer::values() const {
  return held_tokens_ > 0 ? v_.narrow(1, 0, held_tokens_) : torch::Tensor();
}

size_t KVCacheLayer::bytes() const {
  return k_.defined() ? 2 * static_cast<size_t>(k_.numel()) * k_.element_size() : 0;
}

bool FrameKVCache::Contains(int64_t frame_id) const {
  return std::find(frame_ids_.begin(), frame_ids_.end(), frame_id) != frame_ids_.end();
}

size_t FrameKVCache::bytes() const {
  size_t total = 0;
  for (const auto& layer : layers_) total += layer.bytes();
  return total;
}

void FrameKVCache::Evict(int64_t frame_id) {
  const auto it = std::find(frame_ids_.begin(), frame_ids_.end(), frame_id);
  if (it == frame_ids_.end()) throw Error("KV cache: frame " + std::to_string(frame_id) + " is not held");
  const int64_t slot = it - frame_ids_.begin();
  const int64_t n = tokens_per_frame_;
  torch::NoGradGuard no_grad;
  for (auto& layer : layers_) {
    // Move each later frame down by one slot; slots are disjoint, so the copies never overlap.
    for (int64_t s = slot + 1; s < num_frames(); ++s) {
      layer.k_.narrow(1, (s - 1) * n, n).copy_(layer.k_.narrow(1, s * n, n));
      layer.v_.narrow(1, (s - 1) * n, n).copy_(layer.v_.narrow(1, s * n, n));
    }
    layer.held_tokens_ -= n;
  }
  frame_ids_.erase(it);
}

void FrameKVCache::Clear() {
  layers_.clear();
  frame_ids_.clear();
  staged_ids_.clear();
  tokens_per_frame_ = 0;
}

void FrameKVCache::Restore(const std::vector<int64_t>& frame_ids, int64_t tokens_per_frame, int64_t capacity_tokens,
                           const std::vector<torch::Tensor>& keys, const std::vector<torch::Tensor>& values) {
  RRR_CHECK(keys.size() == values.size())
      << "KV cache restore: " << keys.size() << " key and " << values.size() << " value tensors";
  const int64_t held = static_cast<int64_t>(frame_ids.size()) * tokens_per_frame;
  Clear();
  layers_.resize(keys.size());
  for (size_t l = 0; l < keys.size(); ++l) {
    KVCacheLayer& layer = layers_[l];
    if (!keys[l].defined()) {
      RRR_CHECK(held == 0) << "KV cache restore: block " << l << " has no keys for " << held << " tokens";
      continue;
    }
    const torch::Tensor& k = keys[l];
    RRR_CHECK(k.dim() == 3 && k.sizes() == values[l].sizes() && k.size(1) == held && capacity_tokens >= held)
        << "KV cache restore: block " << l << " keys " << k.sizes() << " for " << held << " tokens, capacity "
        << capacity_tokens;
    layer.k_ = torch::empty({k.size(0), capacity_tokens, k.size(2)}, k.options());
    layer.v_ = torch::empty_like(layer.k_);
    layer.k_.narrow(1, 0, held).copy_(k);
    layer.v_.narrow(1, 0, held).copy_(values[l]);
    layer.held_tokens_ = held;
  }
  frame_ids_ = frame_ids;
  tokens_per_frame_ = frame_ids.empty() ? 0 : tokens_per_frame;
}

void FrameKVCache::BeginStep(const std::vector<int64_t>& frame_ids, int64_t tokens_per_frame, int num_layers) {
  for (int64_t id : frame_ids) {
    if (Contains(id)) throw Error("KV cache: frame " + std::to_string(id) + " is already held");
  }
  if (!frame_ids_.empty() && tokens_per_frame != tokens_per_frame_) {
    throw Error("KV cache holds frames of " + std::to_string(tokens_per_frame_) + " tokens; a frame of " +
                std::to_string(tokens_per_frame) + " tokens cannot join");
  }
  if (layers_.empty()) layers_.resize(num_layers);
  RRR_CHECK(static_cast<int>(layers_.size()) == num_layers) << "KV cache built for another network";
  tokens_per_frame_ = tokens_per_frame;
  staged_ids_ = frame_ids;
  for (auto& layer : layers_) layer.staged_tokens_ = 0;
}

void FrameKVCache::EndStep(bool commit) {
  for (auto& layer : layers_) {
    if (commit) {
      RRR_CHECK(layer.staged_tokens_ == static_cast<int64_t>(staged_ids_.size()) * tokens_per_frame_)
          << "a global block did not stage the step's frames";
      layer.held_tokens_ += layer.staged_tokens_;
    }
    layer.staged_tokens_ = 0;
  }
  if (commit) frame_ids_.insert(frame_ids_.end(), staged_ids_.begin(), staged_ids_.end());
  staged_ids_.clear();
  if (frame_ids_.empty()) tokens_per_frame_ = 0;
}

}  // namespace rrr
