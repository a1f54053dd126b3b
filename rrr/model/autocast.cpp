// rrr/model/autocast: see autocast.h.
#include "rrr/model/autocast.h"

#include <ATen/autocast_mode.h>

#include "rrr/model/torch_compat.h"

namespace rrr {
namespace {

void Apply(const AutocastState& s) {
  torch_compat::SetAutocastEnabled(c10::DeviceType::CPU, s.cpu);
  torch_compat::SetAutocastEnabled(c10::DeviceType::CUDA, s.cuda);
  torch_compat::SetAutocastDtype(c10::DeviceType::CPU, s.cpu_dtype);
  torch_compat::SetAutocastDtype(c10::DeviceType::CUDA, s.cuda_dtype);
}

AutocastState Bfloat(bool enabled, const c10::Device& device) {
  AutocastState s = AutocastState::Current();
  if (!enabled) return s;
  if (device.is_cuda()) {
    s.cuda = true;
    s.cuda_dtype = c10::kBFloat16;
  } else {
    s.cpu = true;
    s.cpu_dtype = c10::kBFloat16;
  }
  return s;
}

}  // namespace

AutocastState AutocastState::Current() {
  AutocastState s;
  s.cpu = torch_compat::AutocastEnabled(c10::DeviceType::CPU);
  s.cuda = torch_compat::AutocastEnabled(c10::DeviceType::CUDA);
  s.cpu_dtype = torch_compat::AutocastDtype(c10::DeviceType::CPU);
  s.cuda_dtype = torch_compat::AutocastDtype(c10::DeviceType::CUDA);
  return s;
}

ScopedAutocast::ScopedAutocast(const AutocastState& state) : previous_(AutocastState::Current()) {
  Apply(state);
  // The nesting count tells autocast when its cast cache may be cleared (on leaving the outermost).
  nested_ = state.cpu || state.cuda;
  if (nested_) at::autocast::increment_nesting();
}

ScopedAutocast::~ScopedAutocast() {
  if (nested_ && at::autocast::decrement_nesting() == 0) at::autocast::clear_cache();
  Apply(previous_);
}

BfloatAutocast::BfloatAutocast(bool enabled, const c10::Device& device) : ScopedAutocast(Bfloat(enabled, device)) {}

}  // namespace rrr
