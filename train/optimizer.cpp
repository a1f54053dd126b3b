// train/optimizer: see optimizer.h.
#include "train/optimizer.h"

#include <cmath>
#include <regex>

#include <torch/torch.h>

#include "rrr/core/error.h"

namespace rrr {

void OptimizerOptions::Check() const {
  RequireOption(weight_decay >= 0, "weight_decay", "must not be negative", ">= 0");
  RequireOption(beta1 >= 0 && beta1 < 1, "beta1", "out of range", "0 <= beta1 < 1");
  RequireOption(beta2 >= 0 && beta2 < 1, "beta2", "out of range", "0 <= beta2 < 1");
  RequireOption(epsilon > 0, "epsilon", "must be positive", "> 0");
  RequireOption(grad_clip_norm >= 0 && std::isfinite(grad_clip_norm), "grad_clip_norm", "must not be negative", ">= 0");
  RequireOption(accumulation_steps >= 1, "accumulation_steps", "must be at least 1", ">= 1");
  try {
    schedule.Check();
  } catch (const InputError& e) {
    throw InputError(e.source(), "schedule." + e.location(), e.problem(), e.expected());
  }
}

std::vector<std::pair<std::string, torch::Tensor>> SelectTrainableParameters(torch::nn::Module& model,
                                                                             const std::vector<std::string>& patterns) {
  std::vector<std::regex> regexes;
  for (const std::string& p : patterns) {
    try {
      regexes.emplace_back(p, std::regex::ECMAScript);
    } catch (const std::regex_error& e) {
      throw InputError("option", "trainable", "invalid regular expression '" + p + "'", "an ECMAScript regex");
    }
  }
  std::vector<bool> used(patterns.size(), false);
  std::vector<std::pair<std::string, torch::Tensor>> trainable;
  for (auto& item : model.named_parameters(/*recurse=*/true)) {
    bool keep = false;
    for (size_t k = 0; k < regexes.size(); ++k) {
      if (std::regex_search(item.key(), regexes[k])) {
        keep = true;
        used[k] = true;
      }
    }
    item.value().set_requires_grad(keep);
    if (keep) trainable.emplace_back(item.key(), item.value());
  }
  for (size_t k = 0; k < patterns.size(); ++k) {
    if (!used[k]) {
      throw InputError("option", "trainable", "pattern '" + patterns[k] + "' matches no parameter of the model",
                       "a regex matching parameter names such as '" +
                           (model.named_parameters().size() > 0 ? model.named_parameters().begin()->key() : "") + "'");
    }
  }
  return trainable;
}

int64_t CountElements(const std::vector<torch::Tensor>& tensors) {
  int64_t n = 0;
  for (const auto& t : tensors) n += t.numel();
  return n;
}

OptimizerStepper::OptimizerStepper(std::vector<torch::Tensor> parameters, const OptimizerOptions& options,
                                   GradientSync sync)
    : parameters_(std::move(parameters)), options_(options), sync_(std::move(sync)) {
  options_.Check();
  RRR_CHECK(!parameters_.empty()) << "no trainable parameter";
  torch::optim::AdamWOptions adam(LearningRateAt(options_.schedule, 0));
  adam.betas({options_.beta1, options_.beta2}).eps(options_.epsilon).weight_decay(options_.weight_decay);
  adamw_ = std::make_unique<torch::optim::AdamW>(parameters_, adam);
}

void OptimizerStepper::Backward(const torch::Tensor& loss) {
  RRR_CHECK(micro_batches_ < options_.accumulation_steps) << "Step() was not called after a full accumulation";
  (loss / static_cast<double>(options_.accumulation_steps)).backward();
  ++micro_batches_;
}

StepReport OptimizerStepper::Step(int64_t step) {
  RRR_CHECK(ReadyToStep()) << micro_batches_ << " of " << options_.accumulation_steps << " micro-batches done";
  std::vector<torch::Tensor> grads;
  for (auto& p : parameters_) {
    // A parameter that took no part in this step's graph still contributes a zero gradient, so
    // every rank all-reduces the same list and AdamW sees the same set of parameters.
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    grads.push_back(p.grad());
  }
  if (sync_) sync_(grads);
  StepReport report;
  {
    torch::NoGradGuard no_grad;
    std::vector<torch::Tensor> norms;
    for (const auto& g : grads) norms.push_back(g.norm(2).to(torch::kDouble));
    report.grad_norm = torch::stack(norms).norm(2).item<double>();
    RRR_CHECK(std::isfinite(report.grad_norm)) << "non-finite gradient norm at step " << step;
    if (options_.grad_clip_norm > 0 && report.grad_norm > options_.grad_clip_norm) {
      const double factor = options_.grad_clip_norm / (report.grad_norm + 1e-6);
      for (auto& g : grads) g.mul_(factor);
    }
  }
  report.learning_rate = LearningRateAt(options_.schedule, step);
  for (auto& group : adamw_->param_groups()) group.options().set_lr(report.learning_rate);
  adamw_->step();
  adamw_->zero_grad();
  micro_batches_ = 0;
  return report;
}

}  // namespace rrr
