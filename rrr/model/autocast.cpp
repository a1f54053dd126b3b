// rrr/model/autocast: see autocast.h.
#include "rrr/model/autocast.h"

#include <ATen/autocast_mode.h>

namespace rrr {
namespace {

void Apply(const AutocastState& s) {
  at::autocast::set_cpu_enabled(s.cpu);
  at::autocast::set_enabled(s.cuda);
  at::autocast::set_autocast_cpu_dtype(s.cpu_dtype);
  at::autocast::set_autocast_gpu_dtype(s.cuda_dtype);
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
  s.cpu = at::autocast::is_cpu_enabled();
  s.cuda = at::autocast::is_enabled();
  s.cpu_dtype = at::autocast::get_autocast_cpu_dtype();
  s.cuda_dtype = at::autocast::get_autocast_gpu_dtype();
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
