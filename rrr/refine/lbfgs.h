// rrr/refine/lbfgs: limited-memory BFGS with a strong-Wolfe line search (Nocedal & Wright,
// Numerical Optimization, 2nd ed., Algorithms 7.4, 3.5 and 3.6), for smooth unconstrained
// problems such as the pose graph.
#pragma once

#include <functional>
#include <string>

#include <Eigen/Core>

namespace rrr {

struct LbfgsSettings {
  int max_iterations = 500;
  int memory = 10;
  double gradient_tolerance = 1e-12;   // ||g||_inf <= tol * max(1, |f|)
  double function_tolerance = 1e-15;   // (f_old - f) <= tol * |f|
  double wolfe_c1 = 1e-4;
  double wolfe_c2 = 0.9;
  int max_line_search_evaluations = 40;
};

struct LbfgsResult {
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int iterations = 0;
  int evaluations = 0;
  double gradient_max_norm = 0.0;
  std::string termination;   // gradient_tolerance | function_tolerance | max_iterations | line_search
};

// Returns f(x) and writes the gradient into `gradient` (sized like x).
using LbfgsObjective = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd& gradient)>;

LbfgsResult MinimizeLbfgs(const LbfgsObjective& objective, Eigen::VectorXd& x, const LbfgsSettings& settings);

}  // namespace rrr
