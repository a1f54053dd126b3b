// rrr/model/activation_checkpoint: see activation_checkpoint.h.
#include "rrr/model/activation_checkpoint.h"

#include <ATen/autocast_mode.h>

#include "rrr/core/error.h"

namespace rrr {
namespace {

// What the backward pass needs to run the block again.
struct Recompute : torch::CustomClassHolder {
  std::function<torch::Tensor(const torch::Tensor&)> fn;
  bool autocast_cpu = false, autocast_cuda = false;
  at::ScalarType cpu_dtype = at::kBFloat16, cuda_dtype = at::kHalf;
};

// Restores the forward's autocast state for the recomputation.
class AutocastState {
 public:
  explicit AutocastState(const Recompute& r)
      : cpu_(at::autocast::is_cpu_enabled()), cuda_(at::autocast::is_enabled()),
        cpu_dtype_(at::autocast::get_autocast_cpu_dtype()), cuda_dtype_(at::autocast::get_autocast_gpu_dtype()) {
    at::autocast::set_cpu_enabled(r.autocast_cpu);
    at::autocast::set_enabled(r.autocast_cuda);
    at::autocast::set_autocast_cpu_dtype(r.cpu_dtype);
    at::autocast::set_autocast_gpu_dtype(r.cuda_dtype);
    if (r.autocast_cpu || r.autocast_cuda) at::autocast::increment_nesting();
    nested_ = r.autocast_cpu || r.autocast_cuda;
  }
  ~AutocastState() {
    if (nested_ && at::autocast::decrement_nesting() == 0) at::autocast::clear_cache();
    at::autocast::set_cpu_enabled(cpu_);
    at::autocast::set_enabled(cuda_);
    at::autocast::set_autocast_cpu_dtype(cpu_dtype_);
    at::autocast::set_autocast_gpu_dtype(cuda_dtype_);
  }

 private:
  bool cpu_, cuda_, nested_ = false;
  at::ScalarType cpu_dtype_, cuda_dtype_;
};

class CheckpointFunction : public torch::autograd::Function<CheckpointFunction> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x,
                               const c10::intrusive_ptr<Recompute>& recompute) {
    // Custom-function forwards run with gradients off, so fn keeps no graph here.
    ctx->save_for_backward({x});
    ctx->saved_data["recompute"] = c10::IValue::make_capsule(recompute);
    return recompute->fn(x);
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_outputs) {
    const auto recompute =
        c10::static_intrusive_pointer_cast<Recompute>(ctx->saved_data["recompute"].toCapsule());
    const torch::Tensor x = ctx->get_saved_variables()[0].detach().requires_grad_(true);
    torch::Tensor y;
    {
      torch::AutoGradMode enable(true);
      const AutocastState autocast(*recompute);
      y = recompute->fn(x);
    }
    torch::autograd::backward({y}, {grad_outputs[0]});
    return {x.grad(), torch::Tensor()};
  }
};

}  // namespace

torch::Tensor CheckpointedCall(std::function<torch::Tensor(const torch::Tensor&)> fn, const torch::Tensor& x) {
  // Without a graph to save there is nothing to checkpoint.
  if (!torch::GradMode::is_enabled()) return fn(x);
  auto recompute = c10::make_intrusive<Recompute>();
  recompute->fn = std::move(fn);
  recompute->autocast_cpu = at::autocast::is_cpu_enabled();
  recompute->autocast_cuda = at::autocast::is_enabled();
  recompute->cpu_dtype = at::autocast::get_autocast_cpu_dtype();
  recompute->cuda_dtype = at::autocast::get_autocast_gpu_dtype();
  return CheckpointFunction::apply(x, recompute);
}

}  // namespace rrr
