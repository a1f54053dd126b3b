#include "rrr/refine/pose_graph.h"

#include <ceres/ceres.h>

#include <array>
#include <cmath>

#include "rrr/core/error.h"
#include "rrr/geometry/rotation.h"

namespace rrr {
namespace {

void RowMajor(const Eigen::Matrix3d& m, double* out) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[3 * r + c] = m(r, c);
}

// One of the two residual blocks of an edge (rotation: 9 values, translation: 3), on ceres::Jet for
// the derivatives; the other block is computed and dropped.
template <bool kRotation>
struct EdgeResidual {
  EdgeConstants c;
  template <typename T>
  bool operator()(const T* xi, const T* xj, T* r) const {
    T other[kRotation ? 3 : 9];
    if (kRotation) {
      EdgeResiduals(xi, xj, c, r, other);
    } else {
      EdgeResiduals(xi, xj, c, other, r);
    }
    return true;
  }
};
using RotationResidual = EdgeResidual<true>;
using TranslationResidual = EdgeResidual<false>;

void Validate(const PoseGraph& graph) {
  const int n = static_cast<int>(graph.cam_from_world.size());
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    const PoseGraphEdge& e = graph.edges[k];
    const std::string where = "edge " + std::to_string(k);
    if (e.reference < 0 || e.reference >= n || e.target < 0 || e.target >= n || e.reference == e.target) {
      throw InputError("pose graph", where, "bad node indices",
                       "two different nodes in [0, " + std::to_string(n) + ")");
    }
    if (!(e.rotation_weight >= 0.0) || !(e.translation_weight >= 0.0) || !std::isfinite(e.rotation_weight) ||
        !std::isfinite(e.translation_weight) || !e.target_from_reference.AllFinite()) {
      throw InputError("pose graph", where, "negative or non-finite weight or pose", "finite values, weights >= 0");
    }
  }
  for (int f : graph.fixed_nodes) {
    if (f < 0 || f >= n) throw InputError("pose graph", "fixed node", "index out of range", "a node index");
  }
}

}  // namespace

double PoseGraphEdgeWeight(double logit, const PoseGraphOptions& options) {
  if (options.weighting == EdgeWeighting::kUnit) return 1.0;
  return logit > 30.0 ? logit : std::log1p(std::exp(logit));
}

EdgeConstants MakeEdgeConstants(const PoseGraphEdge& edge, const Eigen::Matrix3d& r0_i, const Eigen::Matrix3d& r0_j) {
  EdgeConstants c;
  RowMajor(r0_i, c.r0_i);
  RowMajor(r0_j, c.r0_j);
  RowMajor(edge.target_from_reference.rotation(), c.r_meas);
  for (int k = 0; k < 3; ++k) c.t_meas[k] = edge.target_from_reference.translation()[k];
  return c;
}

double PoseGraphCost(const PoseGraph& graph, const PoseGraphOptions& options) {
  Validate(graph);
  double cost = 0.0;
  for (const PoseGraphEdge& e : graph.edges) {
    const Rigid3& pi = graph.cam_from_world[e.reference];
    const Rigid3& pj = graph.cam_from_world[e.target];
    const Rigid3 wi = pi.Inverse(), wj = pj.Inverse();
    const EdgeConstants c = MakeEdgeConstants(e, wi.rotation(), wj.rotation());
    const double xi[6] = {0, 0, 0, wi.translation()[0], wi.translation()[1], wi.translation()[2]};
    const double xj[6] = {0, 0, 0, wj.translation()[0], wj.translation()[1], wj.translation()[2]};
    cost +=
        EdgeCost(xi, xj, c, e.rotation_weight, e.translation_weight, options.huber_rotation, options.huber_translation);
  }
  return cost;
}

PoseGraphReport RefinePoseGraph(PoseGraph& graph, const PoseGraphOptions& options) {
  options.Check();
  Validate(graph);
  const int n = static_cast<int>(graph.cam_from_world.size());
  // Parameters are world_from_cam (rotation update, camera centre); see pose_graph_residual.h.
  std::vector<Rigid3> world_from_cam(n);
  std::vector<std::array<double, 6>> x(n);
  for (int i = 0; i < n; ++i) {
    world_from_cam[i] = graph.cam_from_world[i].Inverse();
    const Eigen::Vector3d& c = world_from_cam[i].translation();
    x[i] = {0.0, 0.0, 0.0, c[0], c[1], c[2]};
  }
  ceres::Problem problem;
  // Each edge is two residual blocks with ScaledLoss(w, HuberLoss(d)), which is exactly the
  // objective's w * H_d(|e|) (pose_graph_residual.h).
  for (const PoseGraphEdge& e : graph.edges) {
    const EdgeConstants c =
        MakeEdgeConstants(e, world_from_cam[e.reference].rotation(), world_from_cam[e.target].rotation());
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<RotationResidual, 9, 6, 6>(new RotationResidual{c}),
        new ceres::ScaledLoss(new ceres::HuberLoss(options.huber_rotation), e.rotation_weight, ceres::TAKE_OWNERSHIP),
        x[e.reference].data(), x[e.target].data());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TranslationResidual, 3, 6, 6>(new TranslationResidual{c}),
                             new ceres::ScaledLoss(new ceres::HuberLoss(options.huber_translation),
                                                   e.translation_weight, ceres::TAKE_OWNERSHIP),
                             x[e.reference].data(), x[e.target].data());
  }
  for (int f : graph.fixed_nodes) {
    if (problem.HasParameterBlock(x[f].data())) problem.SetParameterBlockConstant(x[f].data());
  }
  PoseGraphReport report;
  if (graph.edges.empty()) {
    report.termination = "no_edges";
    return report;
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (summary.termination_type == ceres::FAILURE) {
    throw Error("pose-graph refinement failed: " + summary.message);
  }
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d omega(x[i][0], x[i][1], x[i][2]);
    graph.cam_from_world[i] =
        Rigid3(MatrixFromAxisAngle(omega) * world_from_cam[i].rotation(), Eigen::Vector3d(x[i][3], x[i][4], x[i][5]))
            .Inverse();
  }
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  report.iterations = static_cast<int>(summary.iterations.size()) - 1;  // iteration 0 is the start
  report.evaluations = summary.num_residual_evaluations;
  report.termination = summary.termination_type == ceres::CONVERGENCE
                           ? "converged"
                           : (summary.termination_type == ceres::NO_CONVERGENCE ? "max_iterations" : "user");
  report.message = summary.message;
  return report;
}

}  // namespace rrr
