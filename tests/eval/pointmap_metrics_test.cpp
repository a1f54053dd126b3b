// Tests of eval/pointmap_metrics: the Open3D reference values of tests/data/pointmap (1e-6
// relative), ideal and analytic cases, and bad input.
#include "eval/pointmap_metrics.h"

#include <gtest/gtest.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/io/PointCloudIO.h>

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/ply.h"

#include <unistd.h>

namespace rrr {
namespace {

const std::string kDataDir = std::string(RRR_TEST_DATA_DIR) + "/pointmap";

void ExpectRelativeNear(double actual, double expected, double tolerance, const std::string& what) {
  EXPECT_LE(std::abs(actual - expected), tolerance * std::abs(expected))
      << what << ": " << std::setprecision(17) << actual << " vs reference " << expected;
}

TEST(PointmapMetrics, ReproducesOpen3dReference) {
  const nlohmann::json reference = nlohmann::json::parse(ReadFileToString(kDataDir + "/example_reference.json"));
  PointmapEvalOptions options;
  const PointmapMetrics m =
      EvaluatePointmapFiles(kDataDir + "/example_pred.ply", kDataDir + "/example_gt.ply", options);
  ExpectRelativeNear(m.acc, reference["acc"].get<double>(), 1e-6, "acc");
  ExpectRelativeNear(m.acc_med, reference["acc_med"].get<double>(), 1e-6, "acc_med");
  ExpectRelativeNear(m.comp, reference["comp"].get<double>(), 1e-6, "comp");
  ExpectRelativeNear(m.comp_med, reference["comp_med"].get<double>(), 1e-6, "comp_med");
  ExpectRelativeNear(m.nc, reference["nc"].get<double>(), 1e-6, "nc");
  ExpectRelativeNear(m.nc_med, reference["nc_med"].get<double>(), 1e-6, "nc_med");
  EXPECT_FALSE(m.icp_transform.isIdentity(1e-6));  // the prediction was moved: ICP had work to do
  const nlohmann::json out = nlohmann::json::parse(PointmapMetricsToJson(m, options));
  EXPECT_EQ(out["acc"].get<double>(), m.acc);
  EXPECT_EQ(out["nc_med"].get<double>(), m.nc_med);
}

// A planar grid z = 0 with spacing 1, n x n points.
std::vector<Eigen::Vector3d> Grid(int n, const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) points.push_back(Eigen::Vector3d(i, j, 0.0) + offset);
  }
  return points;
}

TEST(PointmapMetrics, IdenticalCloudsScoreIdeal) {
  const rrr::PointCloud gt = ReadPly(kDataDir + "/example_gt.ply");
  for (bool icp : {true, false}) {
    PointmapEvalOptions options;
    options.icp = icp;
    const PointmapMetrics m = EvaluatePointmap(gt.points, gt.points, options);
    EXPECT_NEAR(m.acc, 0.0, 1e-12);
    EXPECT_NEAR(m.comp, 0.0, 1e-12);
    EXPECT_NEAR(m.acc_med, 0.0, 1e-12);
    EXPECT_NEAR(m.nc, 1.0, 1e-12);
    EXPECT_NEAR(m.nc_med, 1.0, 1e-12);
  }
}

TEST(PointmapMetrics, KnownTranslationWithoutIcpGivesItsDistance) {
  // Shifting a unit grid by 0.05 along its normal: every point's nearest neighbour is its own
  // twin at distance 0.05 (in-plane neighbours are farther), and the normals stay parallel.
  const std::vector<Eigen::Vector3d> gt = Grid(12);
  const std::vector<Eigen::Vector3d> pred = Grid(12, Eigen::Vector3d(0, 0, 0.05));
  PointmapEvalOptions options;
  options.icp = false;
  const PointmapMetrics m = EvaluatePointmap(pred, gt, options);
  EXPECT_NEAR(m.acc, 0.05, 1e-12);
  EXPECT_NEAR(m.acc_med, 0.05, 1e-12);
  EXPECT_NEAR(m.comp, 0.05, 1e-12);
  EXPECT_NEAR(m.comp_med, 0.05, 1e-12);
  EXPECT_NEAR(m.nc, 1.0, 1e-12);
  // With ICP (threshold 0.1 > 0.05) the rigid fit removes the shift.
  options.icp = true;
  const PointmapMetrics aligned = EvaluatePointmap(pred, gt, options);
  EXPECT_NEAR(aligned.acc, 0.0, 1e-9);
  EXPECT_NEAR(aligned.icp_transform(2, 3), -0.05, 1e-9);
}

TEST(PointmapMetrics, PlyWrittenByRrrReadsBackThroughOpen3d) {
  // The rrr PLY writer's output (streamed, zero-padded vertex count) as Open3D reads it.
  rrr::PointCloud cloud;
  cloud.points = {{0.5, -1.25, 3.0}, {1.0, 2.0, -7.5}, {100.0, 0.0, 0.25}};
  cloud.colors = {{{255, 0, 10}}, {{1, 2, 3}}, {{128, 64, 32}}};
  cloud.confidence = {0.5f, 1.5f, 20.0f};
  const std::string path =
      (std::filesystem::temp_directory_path() / ("rrr_ply_open3d_" + std::to_string(::getpid()) + ".ply")).string();
  WritePly(path, cloud);
  open3d::geometry::PointCloud read;
  ASSERT_TRUE(open3d::io::ReadPointCloud(path, read, open3d::io::ReadPointCloudOption("ply")));
  std::filesystem::remove(path);
  ASSERT_EQ(read.points_.size(), 3u);
  ASSERT_EQ(read.colors_.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(read.points_[i], cloud.points[i]);  // all three values are exact in float32
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(read.colors_[i][k] * 255.0, cloud.colors[i][k], 1e-9);
  }
}

TEST(PointmapMetrics, NumpyMedianAveragesMiddleValues) {
  std::vector<double> v = {4.0, 1.0, 3.0, 2.0};
  EXPECT_EQ(NumpyMedian(v), 2.5);
  v = {5.0, 1.0, 3.0};
  EXPECT_EQ(NumpyMedian(v), 3.0);
}

TEST(PointmapMetrics, RejectsBadClouds) {
  PointmapEvalOptions options;
  const std::vector<Eigen::Vector3d> gt = Grid(8);
  EXPECT_THROW(EvaluatePointmap({}, gt, options), InputError);
  std::vector<Eigen::Vector3d> bad = gt;
  bad[3].x() = std::nan("");
  EXPECT_THROW(EvaluatePointmap(bad, gt, options), InputError);
  options.icp_threshold = -1.0;
  EXPECT_THROW(EvaluatePointmap(gt, gt, options), InputError);
}

}  // namespace
}  // namespace rrr
