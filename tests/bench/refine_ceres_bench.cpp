// refine_ceres_bench: wall time of our L-BFGS pose-graph refinement against Ceres (Levenberg-Marquardt,
// sparse normal Cholesky, 1 thread) on the same graphs and residuals (tests/refine), with the largest
// pose difference between the two optima. docs/streaming.md reports the ratios.
#include <ceres/ceres.h>

#include <chrono>
#include <iostream>

#include <nlohmann/json.hpp>

#include "rrr/geometry/rotation.h"
#include "rrr/refine/pose_graph.h"
#include "tests/refine/pose_graph_test_util.h"

namespace {

struct Residual {
  rrr::EdgeConstants c;
  bool rotation;
  template <typename T>
  bool operator()(const T* xi, const T* xj, T* r) const {
    T er[9], et[3];
    rrr::EdgeResiduals(xi, xj, c, er, et);
    if (rotation) {
      for (int k = 0; k < 9; ++k) r[k] = er[k];
    } else {
      for (int k = 0; k < 3; ++k) r[k] = et[k];
    }
    return true;
  }
};

std::vector<rrr::Rigid3> SolveCeres(const rrr::PoseGraph& g, const rrr::PoseGraphOptions& o) {
  const int n = static_cast<int>(g.cam_from_world.size());
  std::vector<std::array<double, 6>> x(n);
  std::vector<rrr::Rigid3> w(n);
  for (int i = 0; i < n; ++i) {
    w[i] = g.cam_from_world[i].Inverse();
    x[i] = {0, 0, 0, w[i].translation()[0], w[i].translation()[1], w[i].translation()[2]};
  }
  ceres::Problem problem;
  for (const rrr::PoseGraphEdge& e : g.edges) {
    const rrr::EdgeConstants c = rrr::MakeEdgeConstants(e, w[e.reference].rotation(), w[e.target].rotation());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Residual, 9, 6, 6>(new Residual{c, true}),
                             new ceres::ScaledLoss(new ceres::HuberLoss(o.huber_rotation), e.rotation_weight, ceres::TAKE_OWNERSHIP),
                             x[e.reference].data(), x[e.target].data());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Residual, 3, 6, 6>(new Residual{c, false}),
                             new ceres::ScaledLoss(new ceres::HuberLoss(o.huber_translation), e.translation_weight, ceres::TAKE_OWNERSHIP),
                             x[e.reference].data(), x[e.target].data());
  }
  problem.SetParameterBlockConstant(x[0].data());
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = 200;
  so.function_tolerance = so.gradient_tolerance = so.parameter_tolerance = 1e-16;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  std::vector<rrr::Rigid3> out(n);
  for (int i = 0; i < n; ++i) {
    out[i] = rrr::Rigid3(rrr::MatrixFromAxisAngle(Eigen::Vector3d(x[i][0], x[i][1], x[i][2])) * w[i].rotation(),
                         Eigen::Vector3d(x[i][3], x[i][4], x[i][5])).Inverse();
  }
  return out;
}

}  // namespace

int main() {
  struct Case { const char* name; int n, window; double noise; int corrupt; unsigned seed; };
  const Case cases[] = {{"stream-window-4 (40 nodes)", 40, 4, 0.01, 6, 11},
                        {"all-pairs (20 nodes)", 20, 19, 0.02, 9, 12},
                        {"all-pairs (60 nodes)", 60, 59, 0.02, 9, 14},
                        {"window-4 (100 nodes)", 100, 4, 0.005, 5, 13}};
  const rrr::PoseGraphOptions o;
  for (const Case& c : cases) {
    const rrr::PoseGraph initial = rrr::testing::MakeGraph(c.n, c.window, c.noise, c.corrupt, 0.05, 0.1, c.seed);
    rrr::PoseGraph ours = initial;
    auto t0 = std::chrono::steady_clock::now();
    const rrr::PoseGraphReport report = rrr::RefinePoseGraph(ours, o);
    auto t1 = std::chrono::steady_clock::now();
    const std::vector<rrr::Rigid3> theirs = SolveCeres(initial, o);
    auto t2 = std::chrono::steady_clock::now();
    double diff = 0.0;
    for (int i = 0; i < c.n; ++i) {
      diff = std::max(diff, (ours.cam_from_world[i].rotation() - theirs[i].rotation()).cwiseAbs().maxCoeff());
      diff = std::max(diff, (ours.cam_from_world[i].translation() - theirs[i].translation()).cwiseAbs().maxCoeff());
    }
    const double ms_ours = std::chrono::duration<double, std::milli>(t1 - t0).count();
    const double ms_ceres = std::chrono::duration<double, std::milli>(t2 - t1).count();
    std::cout << nlohmann::json{{"graph", c.name}, {"edges", initial.edges.size()}, {"lbfgs_ms", ms_ours},
                                {"lbfgs_iterations", report.iterations}, {"ceres_ms", ms_ceres},
                                {"time_ratio_lbfgs_over_ceres", ms_ours / ms_ceres}, {"max_pose_difference", diff}}
                     .dump()
              << std::endl;
  }
}
