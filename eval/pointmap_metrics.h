// eval/pointmap_metrics: point-map accuracy, completion and normal consistency as CUT3R's
// eval/mv_recon (and Spann3R's eval_recon) compute them, through Open3D.
//
// Protocol (docs/eval_metrics.md sections 2.2 steps 6-8 and 2.3):
//  1. Rigid point-to-point ICP of the prediction onto the ground truth (Open3D
//     registration_icp, max correspondence distance 0.1, identity init, default criteria:
//     relative fitness 1e-6, relative RMSE 1e-6, 30 iterations); the prediction is moved by
//     the result. Skipped with icp = false.
//  2. Normals of both clouds by Open3D's EstimateNormals (PCA over the 30 nearest
//     neighbours, unoriented).
//  3. Acc = mean (Acc-med = median) over predicted points of the distance to the nearest GT
//     point; Comp = the same over GT points to the nearest predicted point. NC1 = mean over
//     predicted points of |n_gt(nn) . n_pred|, NC2 the same from the GT side; NC = (NC1 +
//     NC2) / 2 and NC-med = (median NC1 + median NC2) / 2. Medians are numpy's (the mean of
//     the two middle values).
// Open3D stays inside pointmap_metrics.cpp; this header exposes only Eigen types.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "rrr/core/options.h"
#include "rrr/io/ply.h"

namespace rrr {

struct PointmapEvalOptions {
  bool icp = true;              // rigid ICP of the prediction onto the GT first
  double icp_threshold = 0.1;   // max correspondence distance (CUT3R / Spann3R; DTU would use 100)
  int icp_max_iterations = 30;  // Open3D's default criteria
  double icp_relative_fitness = 1e-6;
  double icp_relative_rmse = 1e-6;
  int normal_knn = 30;  // Open3D's default KDTreeSearchParamKNN

  void Visit(OptionVisitor& v);
  void Check() const;
};

struct PointmapMetrics {
  double acc = 0.0, acc_med = 0.0;                              // prediction -> GT nearest distances
  double comp = 0.0, comp_med = 0.0;                            // GT -> prediction nearest distances
  double nc = 0.0, nc_med = 0.0;                                // (NC1 + NC2) / 2, with means / medians
  double nc1 = 0.0, nc1_med = 0.0;                              // over predicted points
  double nc2 = 0.0, nc2_med = 0.0;                              // over GT points
  Eigen::Matrix4d icp_transform = Eigen::Matrix4d::Identity();  // applied to the prediction
  double icp_fitness = 0.0, icp_inlier_rmse = 0.0;
  size_t num_pred = 0, num_gt = 0;
};

// numpy's median (the mean of the two middle values); the values are reordered.
double NumpyMedian(std::vector<double>& values);

// Throws InputError naming `pred_name` / `gt_name` for an empty cloud, a cloud with fewer
// points than the normal neighbourhood, or non-finite coordinates.
PointmapMetrics EvaluatePointmap(const std::vector<Eigen::Vector3d>& pred, const std::vector<Eigen::Vector3d>& gt,
                                 const PointmapEvalOptions& options, const std::string& pred_name = "prediction",
                                 const std::string& gt_name = "ground truth");

// Reads both PLY files (rrr/io/ply) and evaluates them.
PointmapMetrics EvaluatePointmapFiles(const std::string& pred_ply, const std::string& gt_ply,
                                      const PointmapEvalOptions& options);

// JSON: acc, acc_med, comp, comp_med, nc, nc_med, nc1, nc1_med, nc2, nc2_med, num_pred,
// num_gt, icp (bool), icp_threshold, icp_fitness, icp_inlier_rmse, icp_transform (4x4
// row-major); and a readable table.
std::string PointmapMetricsToJson(const PointmapMetrics& metrics, const PointmapEvalOptions& options, int indent = -1);
std::string PointmapMetricsTable(const PointmapMetrics& metrics, const PointmapEvalOptions& options);

}  // namespace rrr
