// Pose-graph refinement: recovers a perturbed ground-truth graph exactly, is robust to corrupted
// edges, has an exact gradient, rejects bad graphs.
#include "rrr/refine/pose_graph.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "rrr/core/error.h"
#include "tests/refine/pose_graph_test_util.h"

namespace rrr {
namespace {

using testing::GraphGtCamFromWorld;
using testing::MakeGraph;

TEST(PoseGraph, RecoversPerturbedGroundTruth) {
  // Exact measurements, initial poses off by ~3 degrees and 0.1 units: the optimum is the ground truth.
  PoseGraph g = MakeGraph(30, 4, 0.0, 0, 0.05, 0.1, 1);
  const double before = PoseGraphCost(g, PoseGraphOptions());
  const PoseGraphReport r = RefinePoseGraph(g, PoseGraphOptions());
  EXPECT_GT(before, 1e-3);
  EXPECT_LT(r.final_cost, 1e-18);
  for (int i = 0; i < 30; ++i) {
    EXPECT_LT((g.cam_from_world[i].rotation() - GraphGtCamFromWorld(i).rotation()).norm(), 1e-8) << i;
    EXPECT_LT((g.cam_from_world[i].translation() - GraphGtCamFromWorld(i).translation()).norm(), 1e-8) << i;
  }
}

TEST(PoseGraph, HuberLimitsCorruptedEdges) {
  // Small noise plus every 7th edge corrupted: the refined poses stay within a few noise levels
  // of the ground truth, and better than the perturbed start.
  PoseGraph g = MakeGraph(30, 5, 0.002, 7, 0.05, 0.1, 2);
  double err_before = 0.0, err_after = 0.0;
  for (int i = 0; i < 30; ++i)
    err_before += (g.cam_from_world[i].translation() - GraphGtCamFromWorld(i).translation()).norm();
  RefinePoseGraph(g, PoseGraphOptions());
  for (int i = 0; i < 30; ++i)
    err_after += (g.cam_from_world[i].translation() - GraphGtCamFromWorld(i).translation()).norm();
  EXPECT_LT(err_after / 30, 0.03);
  EXPECT_LT(err_after, 0.5 * err_before);
}

// The residual template on ceres::Jet (what the solver differentiates) against finite differences.
TEST(PoseGraph, JetGradientMatchesFiniteDifferences) {
  PoseGraph g = MakeGraph(3, 2, 0.01, 0, 0.1, 0.2, 3);
  const PoseGraphEdge& e = g.edges[1];  // 0 -> 2
  const EdgeConstants c = MakeEdgeConstants(e, g.cam_from_world[0].rotation(), g.cam_from_world[2].rotation());
  double x[12] = {0.01, -0.02, 0.03, 0.1, 0.2, 0.3, -0.04, 0.05, 0.02, 1.0, -0.5, 0.4};
  using Jet = ceres::Jet<double, 12>;
  Jet d[12];
  for (int m = 0; m < 12; ++m) d[m] = Jet(x[m], m);
  const Jet f = EdgeCost(d, d + 6, c, 1.3, 0.7, 0.05, 0.1);
  for (int m = 0; m < 12; ++m) {
    double xp[12], xm[12];
    std::copy(x, x + 12, xp);
    std::copy(x, x + 12, xm);
    xp[m] += 1e-6;
    xm[m] -= 1e-6;
    const double fd =
        (EdgeCost(xp, xp + 6, c, 1.3, 0.7, 0.05, 0.1) - EdgeCost(xm, xm + 6, c, 1.3, 0.7, 0.05, 0.1)) / 2e-6;
    EXPECT_NEAR(f.v[m], fd, 1e-7 * std::max(1.0, std::abs(fd))) << m;
  }
}

TEST(PoseGraph, RejectsBadGraphs) {
  PoseGraph g = MakeGraph(3, 1, 0.0, 0, 0.0, 0.0, 4);
  g.edges[0].target = 7;
  EXPECT_THROW(RefinePoseGraph(g, PoseGraphOptions()), InputError);
  g = MakeGraph(3, 1, 0.0, 0, 0.0, 0.0, 4);
  g.edges[0].rotation_weight = -1.0;
  EXPECT_THROW(RefinePoseGraph(g, PoseGraphOptions()), InputError);
  g = MakeGraph(3, 1, 0.0, 0, 0.0, 0.0, 4);
  g.edges[0].target = g.edges[0].reference;
  EXPECT_THROW(RefinePoseGraph(g, PoseGraphOptions()), InputError);
}

}  // namespace
}  // namespace rrr
