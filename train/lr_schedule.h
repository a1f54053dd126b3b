// train/lr_schedule: the learning rate as a function of the optimiser step.
//
// The paper's two schedules: stage 1 a constant 1e-4, stage 2 a cosine decay 1e-4 -> 1e-5 over the
// run; both may start with a linear warmup. A pure function of the step, so a resumed run has the
// same learning rate as the uninterrupted one without storing anything but the step.
#pragma once

#include <cstdint>
#include <string>

#include "rrr/core/options.h"

namespace rrr {

enum class LrScheduleKind { kConstant, kCosine };  // constant, cosine

struct LrScheduleOptions {
  LrScheduleKind kind = LrScheduleKind::kConstant;  // constant, or cosine decay to final_lr
  double base_lr = 1e-4;                            // peak learning rate (after warmup)
  double final_lr = 1e-5;                           // cosine: learning rate at total_steps
  int64_t warmup_steps = 0;                         // linear ramp from base_lr / warmup_steps to base_lr
  int64_t total_steps = 1000;                       // cosine: steps over which to decay (the run length)

  void Visit(OptionVisitor& v) {
    v.EnumField("kind", kind, {"constant", "cosine"}, "constant or cosine");
    v.Field("base_lr", base_lr, "peak learning rate");
    v.Field("final_lr", final_lr, "cosine: learning rate reached at total_steps");
    v.Field("warmup_steps", warmup_steps, "linear warmup steps (0: none)");
    v.Field("total_steps", total_steps, "cosine: length of the decay in optimiser steps");
  }
  void Check() const;
};

// Learning rate of optimiser step `step` (0-based). Warmup: base_lr * (step + 1) / warmup_steps
// for step < warmup_steps. Cosine afterwards: final + (base - final) (1 + cos(pi p)) / 2 with
// p = (step - warmup) / (total - warmup) clamped to [0, 1].
double LearningRateAt(const LrScheduleOptions& options, int64_t step);

}  // namespace rrr
