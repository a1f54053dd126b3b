// eval/pointmap_metrics: see pointmap_metrics.h. Open3D does the ICP, the normals and the
// nearest-neighbour queries, as in the reference scripts.
#include "eval/pointmap_metrics.h"

#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rrr/core/error.h"

namespace rrr {
namespace {

using open3d::geometry::KDTreeFlann;
using O3dCloud = open3d::geometry::PointCloud;

void CheckCloud(const std::vector<Eigen::Vector3d>& points, const std::string& name, int knn) {
  if (points.size() < static_cast<size_t>(std::max(knn, 3))) {
    throw InputError(name, "", "point cloud has " + std::to_string(points.size()) + " points",
                     "at least " + std::to_string(std::max(knn, 3)) + " (the normal neighbourhood)");
  }
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw InputError(name, "point " + std::to_string(i), "non-finite coordinate", "finite x, y, z");
    }
  }
}

double Mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

// For every query point: the distance to its nearest neighbour in `tree` (over `target`),
// and |n_target(nn) . n_query|.
void NearestStatistics(const O3dCloud& query, const O3dCloud& target, const KDTreeFlann& tree,
                       std::vector<double>* distances, std::vector<double>* normal_dots) {
  const size_t n = query.points_.size();
  distances->resize(n);
  normal_dots->resize(n);
  std::vector<int> index(1);
  std::vector<double> distance2(1);
  for (size_t i = 0; i < n; ++i) {
    RRR_CHECK(tree.SearchKNN(query.points_[i], 1, index, distance2) == 1) << "nearest-neighbour query failed";
    (*distances)[i] = std::sqrt(distance2[0]);
    (*normal_dots)[i] = std::abs(target.normals_[index[0]].dot(query.normals_[i]));
  }
}

}  // namespace

void PointmapEvalOptions::Visit(OptionVisitor& v) {
  v.Field("icp", icp, "rigid point-to-point ICP of the prediction onto the ground truth first");
  v.Field("icp_threshold", icp_threshold, "ICP max correspondence distance");
  v.Field("icp_max_iterations", icp_max_iterations, "ICP iteration limit (Open3D default 30)");
  v.Field("icp_relative_fitness", icp_relative_fitness, "ICP stop: relative fitness change");
  v.Field("icp_relative_rmse", icp_relative_rmse, "ICP stop: relative inlier RMSE change");
  v.Field("normal_knn", normal_knn, "neighbours for the PCA normals");
}

void PointmapEvalOptions::Check() const {
  RequireOption(std::isfinite(icp_threshold) && icp_threshold > 0.0, "icp_threshold", "must be positive", "e.g. 0.1");
  RequireOption(icp_max_iterations >= 1, "icp_max_iterations", "must be at least 1", "e.g. 30");
  RequireOption(icp_relative_fitness >= 0.0, "icp_relative_fitness", "must be >= 0", "e.g. 1e-6");
  RequireOption(icp_relative_rmse >= 0.0, "icp_relative_rmse", "must be >= 0", "e.g. 1e-6");
  RequireOption(normal_knn >= 3, "normal_knn", "must be at least 3", "e.g. 30");
}

double NumpyMedian(std::vector<double>& values) {
  RRR_CHECK(!values.empty()) << "median of no values";
  const size_t n = values.size();
  const size_t upper = n / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(upper), values.end());
  const double high = values[upper];
  if (n % 2 == 1) return high;
  const double low = *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(upper));
  return (low + high) / 2.0;  // numpy: mean of the two middle values
}

PointmapMetrics EvaluatePointmap(const std::vector<Eigen::Vector3d>& pred, const std::vector<Eigen::Vector3d>& gt,
                                 const PointmapEvalOptions& options, const std::string& pred_name,
                                 const std::string& gt_name) {
  options.Check();
  CheckCloud(pred, pred_name, options.normal_knn);
  CheckCloud(gt, gt_name, options.normal_knn);
  O3dCloud pred_cloud(pred);
  O3dCloud gt_cloud(gt);
  PointmapMetrics metrics;
  metrics.num_pred = pred.size();
  metrics.num_gt = gt.size();
  if (options.icp) {
    namespace reg = open3d::pipelines::registration;
    const reg::RegistrationResult result =
        reg::RegistrationICP(pred_cloud, gt_cloud, options.icp_threshold, Eigen::Matrix4d::Identity(),
                             reg::TransformationEstimationPointToPoint(false),
                             reg::ICPConvergenceCriteria(options.icp_relative_fitness, options.icp_relative_rmse,
                                                         options.icp_max_iterations));
    metrics.icp_transform = result.transformation_;
    metrics.icp_fitness = result.fitness_;
    metrics.icp_inlier_rmse = result.inlier_rmse_;
    pred_cloud.Transform(result.transformation_);
  }
  pred_cloud.EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(options.normal_knn));
  gt_cloud.EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(options.normal_knn));
  const KDTreeFlann gt_tree(gt_cloud);
  const KDTreeFlann pred_tree(pred_cloud);
  std::vector<double> acc, nc1, comp, nc2;
  NearestStatistics(pred_cloud, gt_cloud, gt_tree, &acc, &nc1);
  NearestStatistics(gt_cloud, pred_cloud, pred_tree, &comp, &nc2);
  metrics.acc = Mean(acc);
  metrics.acc_med = NumpyMedian(acc);
  metrics.comp = Mean(comp);
  metrics.comp_med = NumpyMedian(comp);
  metrics.nc1 = Mean(nc1);
  metrics.nc1_med = NumpyMedian(nc1);
  metrics.nc2 = Mean(nc2);
  metrics.nc2_med = NumpyMedian(nc2);
  metrics.nc = (metrics.nc1 + metrics.nc2) / 2.0;
  metrics.nc_med = (metrics.nc1_med + metrics.nc2_med) / 2.0;
  return metrics;
}

PointmapMetrics EvaluatePointmapFiles(const std::string& pred_ply, const std::string& gt_ply,
                                      const PointmapEvalOptions& options) {
  const rrr::PointCloud pred = ReadPly(pred_ply);
  const rrr::PointCloud gt = ReadPly(gt_ply);
  return EvaluatePointmap(pred.points, gt.points, options, pred_ply, gt_ply);
}

std::string PointmapMetricsToJson(const PointmapMetrics& m, const PointmapEvalOptions& options, int indent) {
  nlohmann::json j;
  j["acc"] = m.acc;
  j["acc_med"] = m.acc_med;
  j["comp"] = m.comp;
  j["comp_med"] = m.comp_med;
  j["nc"] = m.nc;
  j["nc_med"] = m.nc_med;
  j["nc1"] = m.nc1;
  j["nc1_med"] = m.nc1_med;
  j["nc2"] = m.nc2;
  j["nc2_med"] = m.nc2_med;
  j["num_pred"] = m.num_pred;
  j["num_gt"] = m.num_gt;
  j["icp"] = options.icp;
  if (options.icp) {
    j["icp_threshold"] = options.icp_threshold;
    j["icp_fitness"] = m.icp_fitness;
    j["icp_inlier_rmse"] = m.icp_inlier_rmse;
  }
  nlohmann::json transform = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(m.icp_transform(r, c));
    transform.push_back(row);
  }
  j["icp_transform"] = transform;
  return j.dump(indent);
}

std::string PointmapMetricsTable(const PointmapMetrics& m, const PointmapEvalOptions& options) {
  std::ostringstream out;
  out << "points: " << m.num_pred << " predicted, " << m.num_gt << " ground truth; ICP "
      << (options.icp ? "threshold " + std::to_string(options.icp_threshold) : std::string("off")) << "\n";
  if (options.icp) out << "ICP fitness " << m.icp_fitness << ", inlier RMSE " << m.icp_inlier_rmse << "\n";
  out << std::fixed << std::setprecision(6);
  out << "        mean        median\n";
  out << "acc   " << std::setw(10) << m.acc << "  " << std::setw(10) << m.acc_med << "\n";
  out << "comp  " << std::setw(10) << m.comp << "  " << std::setw(10) << m.comp_med << "\n";
  out << "nc    " << std::setw(10) << m.nc << "  " << std::setw(10) << m.nc_med << "\n";
  return out.str();
}

}  // namespace rrr
