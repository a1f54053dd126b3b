// rrr/refine/pose_graph: confidence-weighted pose-graph refinement (paper appendix, "Optional
// pose-graph refinement"): min over the poses of sum_edges w_R H(e_R) + w_T H(e_T), node 0 (T_1)
// fixed, solved by Ceres (Levenberg-Marquardt, sparse normal Cholesky) with each edge's two residual
// blocks under ScaledLoss(w, HuberLoss(d)). Used over a stream's logged bank edges at the end and over
// all ordered pairs in full-context mode. The residual and parametrisation are in
// pose_graph_residual.h; tests/refine checks the optimum against the recorded optima of the solver
// it replaced.
#pragma once

#include <string>
#include <vector>

#include "rrr/geometry/rigid3.h"
#include "rrr/refine/pose_graph_residual.h"
#include "rrr/refine/refine_options.h"

namespace rrr {

// Edge between nodes (indices into PoseGraph::cam_from_world): target_from_reference is
// cam_j_from_cam_i, the stream's edge convention. Weights are already activated (e.g. softplus).
struct PoseGraphEdge {
  int reference = -1;
  int target = -1;
  Rigid3 target_from_reference;
  double rotation_weight = 1.0;
  double translation_weight = 1.0;
};

struct PoseGraph {
  std::vector<Rigid3> cam_from_world;  // initial poses in, refined poses out
  std::vector<PoseGraphEdge> edges;
  std::vector<int> fixed_nodes = {0};  // T_1 fixed by default
};

struct PoseGraphReport {
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int iterations = 0;       // Levenberg-Marquardt iterations
  int evaluations = 0;      // residual evaluations
  std::string termination;  // converged, max_iterations, no_edges
  std::string message;      // Ceres' own words on why it stopped
};

// Edge weight from a logit under options.weighting (softplus of the logit, or 1).
double PoseGraphEdgeWeight(double logit, const PoseGraphOptions& options);

// The constants of one edge given the nodes' initial world_from_cam rotations.
EdgeConstants MakeEdgeConstants(const PoseGraphEdge& edge, const Eigen::Matrix3d& r0_i, const Eigen::Matrix3d& r0_j);

// Objective at the initial poses (parameters 0).
double PoseGraphCost(const PoseGraph& graph, const PoseGraphOptions& options);

// Refines graph.cam_from_world in place. InputError on an edge with a bad node index, a
// non-finite or negative weight, or a self-edge.
PoseGraphReport RefinePoseGraph(PoseGraph& graph, const PoseGraphOptions& options);

}  // namespace rrr
