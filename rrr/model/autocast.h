// rrr/model/autocast: scopes of LibTorch autocast state (mixed precision).
//
// ScopedAutocast applies an AutocastState (which backends autocast and to which dtype) while it
// lives and restores the previous state afterwards; gradient checkpointing uses it to recompute a
// block under the state its forward ran with. BfloatAutocast is the scope of the training
// forwards and the depth teacher: bf16 autocast on the device's backend (CPU or CUDA), i.e. matrix
// products and convolutions in bf16, reductions and norms in fp32, as
// torch.autocast(dtype=torch.bfloat16) does. Backward passes run outside it, as with torch.autocast.
#pragma once

#include <c10/core/Device.h>
#include <c10/core/ScalarType.h>

namespace rrr {

struct AutocastState {
  bool cpu = false, cuda = false;  // autocast on for the CPU / CUDA backend
  c10::ScalarType cpu_dtype = c10::kBFloat16, cuda_dtype = c10::kHalf;
  static AutocastState Current();
};

class ScopedAutocast {
 public:
  explicit ScopedAutocast(const AutocastState& state);
  ~ScopedAutocast();
  ScopedAutocast(const ScopedAutocast&) = delete;
  ScopedAutocast& operator=(const ScopedAutocast&) = delete;

 private:
  AutocastState previous_;
  bool nested_ = false;
};

// bf16 autocast on `device`'s backend when `enabled`; otherwise the current state, unchanged.
class BfloatAutocast : public ScopedAutocast {
 public:
  BfloatAutocast(bool enabled, const c10::Device& device);
};

}  // namespace rrr
