// train/lr_schedule: see lr_schedule.h.
#include "train/lr_schedule.h"

#include <algorithm>
#include <cmath>

namespace rrr {

void LrScheduleOptions::Check() const {
  RequireOption(base_lr > 0 && std::isfinite(base_lr), "base_lr", "must be a positive number", "> 0");
  RequireOption(final_lr >= 0 && final_lr <= base_lr, "final_lr", "must lie in [0, base_lr]",
                "0 <= final_lr <= base_lr");
  RequireOption(warmup_steps >= 0, "warmup_steps", "must not be negative", ">= 0");
  RequireOption(total_steps > warmup_steps, "total_steps", "must exceed warmup_steps", "> warmup_steps");
}

double LearningRateAt(const LrScheduleOptions& options, int64_t step) {
  if (step < options.warmup_steps) {
    return options.base_lr * static_cast<double>(step + 1) / static_cast<double>(options.warmup_steps);
  }
  if (options.kind == LrScheduleKind::kConstant) return options.base_lr;
  const double progress = std::clamp(static_cast<double>(step - options.warmup_steps) /
                                         static_cast<double>(options.total_steps - options.warmup_steps),
                                     0.0, 1.0);
  return options.final_lr + 0.5 * (options.base_lr - options.final_lr) * (1.0 + std::cos(M_PI * progress));
}

}  // namespace rrr
