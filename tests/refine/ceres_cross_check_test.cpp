// Our L-BFGS against Ceres on the same pose graphs: the same residual template
// (pose_graph_residual.h) on ceres::Jet, each edge as two residual blocks with
// ScaledLoss(w, HuberLoss(d)) -- which is exactly w * H_d(|e|) -- and the same parametrisation.
// Both must reach the same optimum to 1e-6.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "rrr/geometry/rotation.h"
#include "rrr/refine/pose_graph.h"
#include "tests/refine/pose_graph_test_util.h"

namespace rrr {
namespace {

struct RotationResidual {
  EdgeConstants c;
  template <typename T>
  bool operator()(const T* xi, const T* xj, T* r) const {
    T et[3];
    EdgeResiduals(xi, xj, c, r, et);
    return true;
  }
};
struct TranslationResidual {
  EdgeConstants c;
  template <typename T>
  bool operator()(const T* xi, const T* xj, T* r) const {
    T er[9];
    EdgeResiduals(xi, xj, c, er, r);
    return true;
  }
};

// Solves with Ceres from the graph's initial poses; returns the refined poses.
std::vector<Rigid3> SolveWithCeres(const PoseGraph& g, const PoseGraphOptions& o) {
  const int n = static_cast<int>(g.cam_from_world.size());
  std::vector<std::array<double, 6>> x(n);
  std::vector<Rigid3> world_from_cam(n);
  for (int i = 0; i < n; ++i) {
    world_from_cam[i] = g.cam_from_world[i].Inverse();
    x[i] = {0, 0, 0, world_from_cam[i].translation()[0], world_from_cam[i].translation()[1], world_from_cam[i].translation()[2]};
  }
  ceres::Problem problem;
  for (const PoseGraphEdge& e : g.edges) {
    const EdgeConstants c = MakeEdgeConstants(e, world_from_cam[e.reference].rotation(), world_from_cam[e.target].rotation());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RotationResidual, 9, 6, 6>(new RotationResidual{c}),
                             new ceres::ScaledLoss(new ceres::HuberLoss(o.huber_rotation), e.rotation_weight, ceres::TAKE_OWNERSHIP),
                             x[e.reference].data(), x[e.target].data());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TranslationResidual, 3, 6, 6>(new TranslationResidual{c}),
                             new ceres::ScaledLoss(new ceres::HuberLoss(o.huber_translation), e.translation_weight, ceres::TAKE_OWNERSHIP),
                             x[e.reference].data(), x[e.target].data());
  }
  problem.SetParameterBlockConstant(x[0].data());
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = 200;
  so.function_tolerance = 1e-16;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-16;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  std::vector<Rigid3> out(n);
  for (int i = 0; i < n; ++i) {
    out[i] = Rigid3(MatrixFromAxisAngle(Eigen::Vector3d(x[i][0], x[i][1], x[i][2])) * world_from_cam[i].rotation(),
                    Eigen::Vector3d(x[i][3], x[i][4], x[i][5])).Inverse();
  }
  return out;
}

void ExpectSameOptimum(unsigned seed, int n, int window, double noise, int corrupt_every) {
  const PoseGraph initial = testing::MakeGraph(n, window, noise, corrupt_every, 0.05, 0.1, seed);
  const PoseGraphOptions o;
  PoseGraph ours = initial;
  const PoseGraphReport r = RefinePoseGraph(ours, o);
  const std::vector<Rigid3> theirs = SolveWithCeres(initial, o);
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    worst = std::max(worst, (ours.cam_from_world[i].rotation() - theirs[i].rotation()).cwiseAbs().maxCoeff());
    worst = std::max(worst, (ours.cam_from_world[i].translation() - theirs[i].translation()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-6) << "termination " << r.termination << " after " << r.iterations;
  PoseGraph at_ceres = initial;
  at_ceres.cam_from_world = theirs;
  EXPECT_NEAR(PoseGraphCost(at_ceres, o), r.final_cost, 1e-10 * std::max(1.0, r.final_cost));
}

TEST(CeresCrossCheck, NoisyGraphWithCorruptedEdges) { ExpectSameOptimum(11, 40, 4, 0.01, 6); }
TEST(CeresCrossCheck, AllPairsGraph) { ExpectSameOptimum(12, 20, 19, 0.02, 9); }
TEST(CeresCrossCheck, LongWindowedGraph) { ExpectSameOptimum(13, 100, 4, 0.005, 5); }

}  // namespace
}  // namespace rrr
