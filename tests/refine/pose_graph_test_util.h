// Shared by the refinement tests and the refinement benchmark: a ground-truth pose graph on a
// smooth trajectory, with optional measurement noise, corrupted edges and perturbed initial poses.
#pragma once

#include <random>

#include "rrr/geometry/rotation.h"
#include "rrr/refine/pose_graph.h"

namespace rrr::testing {

inline Rigid3 GraphGtCamFromWorld(int k) {
  return Rigid3(MatrixFromAxisAngle(Eigen::Vector3d(0.02 * k, 0.05 * k, 0.01 * k)),
                Eigen::Vector3d(0.3 * k, 0.05 * std::sin(0.3 * k), 0.02 * k))
      .Inverse();
}

inline Rigid3 Perturb(const Rigid3& p, double rot_sigma, double trans_sigma, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d w(n(rng) * rot_sigma, n(rng) * rot_sigma, n(rng) * rot_sigma);
  const Eigen::Vector3d t(n(rng) * trans_sigma, n(rng) * trans_sigma, n(rng) * trans_sigma);
  return Rigid3(MatrixFromAxisAngle(w) * p.rotation(), p.translation() + t);
}

// Nodes 0..n-1, edges (i, j) for 0 < j - i <= window; measurement noise; `corrupt_every`-th edge
// replaced by a wrong pose with a low weight; initial poses perturbed (node 0 exact).
inline PoseGraph MakeGraph(int n, int window, double noise, int corrupt_every, double init_rot, double init_trans,
                           unsigned seed) {
  std::mt19937 rng(seed);
  PoseGraph g;
  for (int i = 0; i < n; ++i) {
    const Rigid3 gt = GraphGtCamFromWorld(i);
    g.cam_from_world.push_back(i == 0 ? gt : Perturb(gt, init_rot, init_trans, rng));
  }
  int count = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n && j - i <= window; ++j) {
      PoseGraphEdge e;
      e.reference = i;
      e.target = j;
      e.target_from_reference = Perturb(GraphGtCamFromWorld(j) * GraphGtCamFromWorld(i).Inverse(), noise, noise, rng);
      e.rotation_weight = 1.0 + 0.5 * std::sin(i + 2.0 * j) * std::sin(i + 2.0 * j);
      e.translation_weight = 1.5 - 0.5 * std::cos(3.0 * i + j) * std::cos(3.0 * i + j);
      if (corrupt_every > 0 && ++count % corrupt_every == 0) {
        e.target_from_reference = Perturb(e.target_from_reference, 0.5, 1.0, rng);
        e.rotation_weight = e.translation_weight = 0.2;
      }
      g.edges.push_back(e);
    }
  }
  return g;
}

}  // namespace rrr::testing
