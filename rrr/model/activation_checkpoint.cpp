// rrr/model/activation_checkpoint: see activation_checkpoint.h.
#include "rrr/model/activation_checkpoint.h"

#include "rrr/model/autocast.h"
#include "rrr/model/cpu_kernels.h"

namespace rrr {
namespace {

// What the backward pass needs to run the block again.
struct Recompute : torch::CustomClassHolder {
  std::function<torch::Tensor(const torch::Tensor&)> fn;
  AutocastState autocast;  // the forward's
};

class CheckpointFunction : public torch::autograd::Function<CheckpointFunction> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x,
                               const c10::intrusive_ptr<Recompute>& recompute) {
    // Custom-function forwards run with gradients off, so fn keeps no graph here. Gradients off
    // would also send the products to the CPU inference kernels, whose rounding differs from the
    // autograd ops the backward pass recomputes with: the forward takes the autograd ops too.
    ctx->save_for_backward({x});
    ctx->saved_data["recompute"] = c10::IValue::make_capsule(recompute);
    const CpuInferenceKernelsOff same_ops_as_the_recomputation;
    return recompute->fn(x);
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_outputs) {
    const auto recompute = c10::static_intrusive_pointer_cast<Recompute>(ctx->saved_data["recompute"].toCapsule());
    const torch::Tensor x = ctx->get_saved_variables()[0].detach().requires_grad_(true);
    torch::Tensor y;
    {
      torch::AutoGradMode enable(true);
      const ScopedAutocast autocast(recompute->autocast);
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
  recompute->autocast = AutocastState::Current();
  return CheckpointFunction::apply(x, recompute);
}

}  // namespace rrr
