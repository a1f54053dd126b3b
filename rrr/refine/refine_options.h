// rrr/refine/refine_options: options of the confidence-weighted pose-graph refinement.
//
// Kept in their own header so that the streaming options (rrr/stream) can embed them as a
// section without pulling in the solver.
#pragma once

#include "rrr/core/options.h"

namespace rrr {

enum class EdgeWeighting { kSoftplus, kUnit };  // softplus, unit

struct PoseGraphOptions {
  // Huber threshold on the rotation residual, which is the chordal distance ||R_pred - R_meas||_F
  // (= 2*sqrt(2)*sin(angle/2), about sqrt(2)*angle in radians for small angles).
  double huber_rotation = 0.05;
  // Huber threshold on the translation residual ||t_pred - t_meas|| (scene units).
  double huber_translation = 0.1;
  // Edge weight: "softplus" uses c = softplus(logit) (the paper's confidences), "unit" weighs all edges 1.
  EdgeWeighting weighting = EdgeWeighting::kSoftplus;
  // Ceres' stopping rule: its iteration cap and its three tolerances (ceres::Solver::Options).
  int max_iterations = 200;            // Levenberg-Marquardt iterations
  double function_tolerance = 1e-16;   // stop when |cost change| / cost is below this
  double gradient_tolerance = 1e-16;   // stop when the max norm of the projected gradient is below this
  double parameter_tolerance = 1e-16;  // stop when |step| <= tol * (|x| + tol)
  void Visit(OptionVisitor& v);
  void Check() const;
};

}  // namespace rrr
