#include "rrr/refine/pose_graph.h"

#include <cmath>

#include "rrr/core/error.h"
#include "rrr/geometry/rotation.h"
#include "rrr/refine/dual.h"

namespace rrr {
namespace {

void RowMajor(const Eigen::Matrix3d& m, double* out) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[3 * r + c] = m(r, c);
}

void Validate(const PoseGraph& graph) {
  const int n = static_cast<int>(graph.cam_from_world.size());
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    const PoseGraphEdge& e = graph.edges[k];
    const std::string where = "edge " + std::to_string(k);
    if (e.reference < 0 || e.reference >= n || e.target < 0 || e.target >= n || e.reference == e.target) {
      throw InputError("pose graph", where, "bad node indices", "two different nodes in [0, " + std::to_string(n) + ")");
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
  if (options.weighting == "unit") return 1.0;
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
    cost += EdgeCost(xi, xj, c, e.rotation_weight, e.translation_weight, options.huber_rotation,
                     options.huber_translation);
  }
  return cost;
}

PoseGraphReport RefinePoseGraph(PoseGraph& graph, const PoseGraphOptions& options) {
  options.Check();
  Validate(graph);
  const int n = static_cast<int>(graph.cam_from_world.size());
  // Free nodes get 6 consecutive parameters; fixed nodes none.
  std::vector<int> offset(n, -1);
  int num_params = 0;
  for (int i = 0; i < n; ++i) {
    bool fixed = false;
    for (int f : graph.fixed_nodes) fixed = fixed || f == i;
    if (!fixed) {
      offset[i] = num_params;
      num_params += 6;
    }
  }
  // Parameters are world_from_cam (rotation update, camera centre); see pose_graph_residual.h.
  std::vector<Rigid3> world_from_cam(n);
  for (int i = 0; i < n; ++i) world_from_cam[i] = graph.cam_from_world[i].Inverse();
  std::vector<Eigen::Matrix3d> r0(n);
  for (int i = 0; i < n; ++i) r0[i] = world_from_cam[i].rotation();
  std::vector<EdgeConstants> constants;
  constants.reserve(graph.edges.size());
  for (const PoseGraphEdge& e : graph.edges) constants.push_back(MakeEdgeConstants(e, r0[e.reference], r0[e.target]));

  Eigen::VectorXd x(num_params);
  for (int i = 0; i < n; ++i) {
    if (offset[i] < 0) continue;
    x.segment<3>(offset[i]).setZero();
    x.segment<3>(offset[i] + 3) = world_from_cam[i].translation();
  }
  auto objective = [&](const Eigen::VectorXd& p, Eigen::VectorXd& grad) {
    grad.setZero(p.size());
    double cost = 0.0;
    using D = Dual<12>;
    for (std::size_t k = 0; k < graph.edges.size(); ++k) {
      const PoseGraphEdge& e = graph.edges[k];
      D xi[6], xj[6];
      const int oi = offset[e.reference], oj = offset[e.target];
      for (int m = 0; m < 6; ++m) {
        const double vi = oi >= 0 ? p[oi + m] : (m < 3 ? 0.0 : world_from_cam[e.reference].translation()[m - 3]);
        const double vj = oj >= 0 ? p[oj + m] : (m < 3 ? 0.0 : world_from_cam[e.target].translation()[m - 3]);
        xi[m] = D::Variable(vi, m);
        xj[m] = D::Variable(vj, 6 + m);
      }
      const D c = EdgeCost(xi, xj, constants[k], e.rotation_weight, e.translation_weight, options.huber_rotation,
                           options.huber_translation);
      cost += c.a;
      for (int m = 0; m < 6; ++m) {
        if (oi >= 0) grad[oi + m] += c.v[m];
        if (oj >= 0) grad[oj + m] += c.v[6 + m];
      }
    }
    return cost;
  };
  LbfgsSettings settings;
  settings.max_iterations = options.max_iterations;
  settings.memory = options.memory;
  settings.gradient_tolerance = options.gradient_tolerance;
  settings.function_tolerance = options.function_tolerance;
  const LbfgsResult r = MinimizeLbfgs(objective, x, settings);

  for (int i = 0; i < n; ++i) {
    if (offset[i] < 0) continue;
    const Eigen::Vector3d omega = x.segment<3>(offset[i]);
    graph.cam_from_world[i] = Rigid3(MatrixFromAxisAngle(omega) * r0[i], x.segment<3>(offset[i] + 3)).Inverse();
  }
  PoseGraphReport report;
  report.initial_cost = r.initial_cost;
  report.final_cost = r.final_cost;
  report.iterations = r.iterations;
  report.evaluations = r.evaluations;
  report.gradient_max_norm = r.gradient_max_norm;
  report.termination = r.termination;
  return report;
}

}  // namespace rrr
