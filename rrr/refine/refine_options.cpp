#include "rrr/refine/refine_options.h"

namespace rrr {

void PoseGraphOptions::Visit(OptionVisitor& v) {
  v.Field("huber_rotation", huber_rotation, "Huber threshold on the chordal rotation residual ||R - R_hat||_F");
  v.Field("huber_translation", huber_translation, "Huber threshold on the translation residual (scene units)");
  v.Field("weighting", weighting, "softplus: edge weights softplus(logit); unit: all edges weigh 1");
  v.Field("max_iterations", max_iterations, "L-BFGS iterations");
  v.Field("memory", memory, "L-BFGS history pairs");
  v.Field("gradient_tolerance", gradient_tolerance, "stop when max|g| <= tol * max(1, |f|)");
  v.Field("function_tolerance", function_tolerance, "stop when the relative decrease of the cost is below");
}

void PoseGraphOptions::Check() const {
  RequireOption(huber_rotation > 0.0, "refine.huber_rotation", "must be positive", "a number > 0");
  RequireOption(huber_translation > 0.0, "refine.huber_translation", "must be positive", "a number > 0");
  RequireOneOf(weighting, {"softplus", "unit"}, "refine.weighting");
  RequireOption(max_iterations >= 1, "refine.max_iterations", "must be at least 1", "an integer >= 1");
  RequireOption(memory >= 1 && memory <= 100, "refine.memory", "out of range", "an integer in [1, 100]");
  RequireOption(gradient_tolerance >= 0.0, "refine.gradient_tolerance", "must be >= 0", "a number >= 0");
  RequireOption(function_tolerance >= 0.0, "refine.function_tolerance", "must be >= 0", "a number >= 0");
}

}  // namespace rrr
