#include "rrr/refine/refine_options.h"

namespace rrr {

void PoseGraphOptions::Visit(OptionVisitor& v) {
  v.Field("huber_rotation", huber_rotation, "Huber threshold on the chordal rotation residual ||R - R_hat||_F");
  v.Field("huber_translation", huber_translation, "Huber threshold on the translation residual (scene units)");
  v.EnumField("weighting", weighting, {"softplus", "unit"},
              "softplus: edge weights softplus(logit); unit: all edges weigh 1");
  v.Field("max_iterations", max_iterations, "Levenberg-Marquardt iterations (Ceres)");
  v.Field("function_tolerance", function_tolerance, "stop when |cost change| / cost is below this");
  v.Field("gradient_tolerance", gradient_tolerance, "stop when the max norm of the projected gradient is below this");
  v.Field("parameter_tolerance", parameter_tolerance, "stop when |step| <= tol * (|x| + tol)");
}

void PoseGraphOptions::Check() const {
  RequireOption(huber_rotation > 0.0, "refine.huber_rotation", "must be positive", "a number > 0");
  RequireOption(huber_translation > 0.0, "refine.huber_translation", "must be positive", "a number > 0");
  RequireOption(max_iterations >= 1, "refine.max_iterations", "must be at least 1", "an integer >= 1");
  RequireOption(gradient_tolerance >= 0.0, "refine.gradient_tolerance", "must be >= 0", "a number >= 0");
  RequireOption(function_tolerance >= 0.0, "refine.function_tolerance", "must be >= 0", "a number >= 0");
  RequireOption(parameter_tolerance >= 0.0, "refine.parameter_tolerance", "must be >= 0", "a number >= 0");
}

}  // namespace rrr
