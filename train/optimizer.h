// train/optimizer: AdamW over the trainable parameters, with the learning-rate schedule, gradient
// accumulation, gradient clipping and an optional gradient all-reduce (data parallelism).
//
// Only the parameters selected by the trainable filter get gradients; the rest of the network is
// frozen (requires_grad false), which for R^3 are all but the global attention blocks and the heads
// (about 110M of 372M parameters for the large model; the trainer prints the count).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <torch/nn/module.h>
#include <torch/optim/adamw.h>

#include "rrr/core/options.h"
#include "train/lr_schedule.h"

namespace rrr {

struct OptimizerOptions {
  double weight_decay = 0.05;   // AdamW decoupled weight decay
  double beta1 = 0.9;           // AdamW first-moment decay
  double beta2 = 0.999;         // AdamW second-moment decay
  double epsilon = 1e-8;        // AdamW denominator epsilon
  double grad_clip_norm = 1.0;  // clip the global gradient L2 norm to this (0: no clipping)
  int accumulation_steps = 1;   // micro-batches whose gradients are summed per optimiser step
  LrScheduleOptions schedule;

  void Visit(OptionVisitor& v) {
    v.Field("weight_decay", weight_decay, "AdamW weight decay");
    v.Field("beta1", beta1, "AdamW beta1");
    v.Field("beta2", beta2, "AdamW beta2");
    v.Field("epsilon", epsilon, "AdamW epsilon");
    v.Field("grad_clip_norm", grad_clip_norm, "max global gradient norm (0: off)");
    v.Field("accumulation_steps", accumulation_steps, "micro-batches per optimiser step");
    v.Section("schedule", schedule, "learning-rate schedule");
  }
  void Check() const;
};

// Freezes every parameter of `model` whose dotted name matches none of `patterns` (ECMAScript
// regular expressions, searched anywhere in the name) and returns the named trainable ones in
// module order. Throws InputError naming the pattern when one matches nothing (a typo would
// otherwise silently freeze a head).
std::vector<std::pair<std::string, torch::Tensor>> SelectTrainableParameters(torch::nn::Module& model,
                                                                             const std::vector<std::string>& patterns);

int64_t CountElements(const std::vector<torch::Tensor>& tensors);

struct StepReport {
  double learning_rate = 0.0;
  double grad_norm = 0.0;  // global L2 norm before clipping
};

// Drives AdamW: Backward() each micro-batch, Step() once every accumulation_steps micro-batches.
class OptimizerStepper {
 public:
  // Called with the trainable gradients between accumulation and clipping (the all-reduce).
  using GradientSync = std::function<void(const std::vector<torch::Tensor>& grads)>;

  OptimizerStepper(std::vector<torch::Tensor> parameters, const OptimizerOptions& options, GradientSync sync = nullptr);

  // Adds the gradient of loss / accumulation_steps.
  void Backward(const torch::Tensor& loss);
  bool ReadyToStep() const { return micro_batches_ == options_.accumulation_steps; }
  // Sync, clip, set the learning rate of optimiser step `step`, AdamW step, zero the gradients.
  StepReport Step(int64_t step);

  torch::optim::AdamW& adamw() { return *adamw_; }
  const std::vector<torch::Tensor>& parameters() const { return parameters_; }

 private:
  std::vector<torch::Tensor> parameters_;
  OptimizerOptions options_;
  GradientSync sync_;
  std::unique_ptr<torch::optim::AdamW> adamw_;
  int micro_batches_ = 0;
};

}  // namespace rrr
