// rrr/model/activation_checkpoint: block-level gradient (activation) checkpointing.
//
// CheckpointedCall(fn, x) returns fn(x) without keeping the graph inside fn: only x is saved. The
// backward pass runs fn(x) again with gradients on (under the autocast state of the forward) and
// back-propagates through it, so the gradients of the parameters fn uses are accumulated into
// their .grad as a side effect, as PyTorch's reentrant torch.utils.checkpoint does. fn must be
// deterministic (no dropout: the DA3 / DINOv2 blocks have none) and must not change state.
// Activation memory drops from every block's intermediates to one block's, for one extra forward.
#pragma once

#include <torch/torch.h>

#include <functional>

namespace rrr {

torch::Tensor CheckpointedCall(std::function<torch::Tensor(const torch::Tensor&)> fn, const torch::Tensor& x);

}  // namespace rrr
