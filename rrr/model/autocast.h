// rrr/model/autocast: bf16 mixed precision for a scope (training forwards, the depth teacher).
//
// While a BfloatAutocast lives (and was constructed enabled), LibTorch's autocast runs on the
// device's backend (CPU or CUDA) with bf16: matrix products and convolutions in bf16, reductions
// and norms in fp32, as torch.autocast(dtype=torch.bfloat16) does. The previous state is restored
// on destruction. Backward passes run outside it, as with torch.autocast.
#pragma once

#include <c10/core/Device.h>

namespace rrr {

class BfloatAutocast {
 public:
  BfloatAutocast(bool enabled, const c10::Device& device);
  ~BfloatAutocast();
  BfloatAutocast(const BfloatAutocast&) = delete;
  BfloatAutocast& operator=(const BfloatAutocast&) = delete;

 private:
  bool enabled_, cuda_, previous_ = false;
};

}  // namespace rrr
