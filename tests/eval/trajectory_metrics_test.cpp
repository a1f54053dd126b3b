#include "eval/trajectory_metrics.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <random>

#include "rrr/core/error.h"
#include "rrr/geometry/rotation.h"
#include "rrr/io/trajectory_io.h"

namespace rrr {
namespace {

const std::string kTrajectories = std::string(RRR_TEST_DATA_DIR) + "/trajectories/";

void ExpectRelative(double actual, double expected, double tolerance = 1e-9) {
  EXPECT_LE(std::abs(actual - expected), tolerance * std::abs(expected)) << actual << " vs " << expected;
}

// Reference values computed with evo v1.36.5 (issue 2).
TEST(EvoParity, Freiburg1XyzRgbdSlam) {
  const Trajectory gt = ReadTumTrajectory(kTrajectories + "freiburg1_xyz-groundtruth.txt");
  const Trajectory est = ReadTumTrajectory(kTrajectories + "freiburg1_xyz-rgbdslam.txt");
  const TrajectoryMetrics m = EvaluateTrajectory(gt, est, TrajectoryMetricsOptions());
  EXPECT_EQ(m.num_poses, 785u);
  EXPECT_EQ(m.num_rpe_pairs, 784u);
  ExpectRelative(m.alignment.scale(), 1.00800138993, 1e-11);
  ExpectRelative(m.ate.rmse, 0.0133893849042);
  ExpectRelative(m.rpe_trans.rmse, 0.00580569456312);
  ExpectRelative(m.rpe_rot_deg.rmse, 0.353613161045);
}

TEST(EvoParity, Kitti00OrbSlam) {
  const Trajectory gt = ReadKittiTrajectory(kTrajectories + "KITTI_00_gt.txt");
  const Trajectory est = ReadKittiTrajectory(kTrajectories + "KITTI_00_ORB.txt");
  TrajectoryMetricsOptions options;
  options.associate_by_timestamp = false;
  const TrajectoryMetrics m = EvaluateTrajectory(gt, est, options);
  EXPECT_EQ(m.num_poses, 4541u);
  EXPECT_EQ(m.num_rpe_pairs, 4540u);
  ExpectRelative(m.alignment.scale(), 1.00469807645, 1e-11);
  ExpectRelative(m.ate.rmse, 0.937709073611);
  ExpectRelative(m.rpe_trans.rmse, 0.0278224533436);
  ExpectRelative(m.rpe_rot_deg.rmse, 0.114973520892);  // acos of the trace would give 0.11504
}

Trajectory TransformedCopy(const Trajectory& t, const Sim3& s) {
  Trajectory out;
  for (std::size_t i = 0; i < t.size(); ++i) out.Append(t.timestamps[i], s.TransformPose(t.world_from_cam[i]));
  return out;
}

TEST(TrajectoryMetrics, AlignmentModesOnAnExactlyTransformedCopy) {
  const Trajectory gt = ReadTumTrajectory(kTrajectories + "freiburg1_xyz-groundtruth.txt");
  const Sim3 s(0.4, Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
               Eigen::Vector3d(5, -1, 2));
  const Trajectory est = TransformedCopy(gt, s);
  TrajectoryMetricsOptions options;
  TrajectoryMetrics m = EvaluateTrajectory(gt, est, options);
  EXPECT_EQ(m.num_poses, gt.size());
  EXPECT_LT(m.ate.rmse, 1e-12);
  EXPECT_LT(m.rpe_trans.rmse, 1e-12);
  EXPECT_LT(m.rpe_rot_deg.rmse, 1e-5);  // angles of ~1e-15 rotations through atan2, in degrees
  EXPECT_NEAR(m.alignment.scale(), 1.0 / 0.4, 1e-12);

  // A rigid offset: se3 removes it exactly, none reports its size.
  const Sim3 rigid(1.0, Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.3, 0.4, 0.0));
  const Trajectory shifted = TransformedCopy(gt, rigid);
  options.align = AlignmentMode::kSE3;
  m = EvaluateTrajectory(gt, shifted, options);
  EXPECT_LT(m.ate.rmse, 1e-12);
  EXPECT_EQ(m.alignment.scale(), 1.0);
  options.align = AlignmentMode::kNone;
  m = EvaluateTrajectory(gt, shifted, options);
  EXPECT_NEAR(m.ate.rmse, 0.5, 1e-12);
  EXPECT_NEAR(m.ate.max, 0.5, 1e-12);
  EXPECT_LT(m.rpe_trans.rmse, 1e-12);  // a constant offset has no relative error
  EXPECT_NEAR(m.ate_norm_pct, 100.0 * 0.5 / m.gt_path_length, 1e-12);
}

TEST(TrajectoryMetrics, AssociationIsNearestWithinToleranceFromTheShorterSide) {
  Trajectory gt, est;
  for (int i = 0; i < 10; ++i) gt.Append(i * 1.0, Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(i, 0, 0)));
  est.Append(2.004, Rigid3());
  est.Append(3.02, Rigid3());    // 0.02 s away: dropped
  est.Append(5.0099, Rigid3());  // within 0.01
  const AssociatedPair pair = AssociateByTimestamp(gt, est, 0.01);
  ASSERT_EQ(pair.estimate.size(), 2u);
  EXPECT_EQ(pair.ground_truth.timestamps[0], 2.0);
  EXPECT_EQ(pair.ground_truth.timestamps[1], 5.0);
  EXPECT_EQ(pair.estimate.timestamps[1], 5.0099);
}

// The demo's case: a sequence in seconds (10 fps) against reconstruct's frame ids matches 6 of
// 60 poses (t = 0, 1, ..., 5); the warning says so and shows both ranges.
TEST(TrajectoryMetrics, PoorAssociationIsNamedWithBothTimestampRanges) {
  Trajectory seconds, frame_ids;
  for (int i = 0; i < 60; ++i) {
    const Eigen::Vector3d on_circle(std::cos(0.1 * i), std::sin(0.1 * i), 0.0);  // not collinear: Sim(3) fits
    seconds.Append(0.1 * i, Rigid3(Eigen::Matrix3d::Identity(), on_circle));
    frame_ids.Append(i, Rigid3(Eigen::Matrix3d::Identity(), on_circle));
  }
  const AssociatedPair pair = AssociateByTimestamp(seconds, frame_ids, 0.01);
  ASSERT_EQ(pair.estimate.size(), 6u);
  const std::string warning = PoorAssociationWarning(seconds, frame_ids, 6, 0.01, "gt.tum", "est.tum");
  EXPECT_NE(warning.find("only 6 of 60 poses of est.tum"), std::string::npos) << warning;
  EXPECT_NE(warning.find("0 .. 59 against 0 .. 5.9"), std::string::npos) << warning;
  EXPECT_NE(warning.find("gt.tum"), std::string::npos) << warning;
  // Every evaluation by timestamp logs it (eval-traj, simulate-stream, the benchmark runners).
  testing::internal::CaptureStderr();
  const TrajectoryMetrics metrics = EvaluateTrajectory(seconds, frame_ids, TrajectoryMetricsOptions{}, "gt", "est");
  const std::string logged = testing::internal::GetCapturedStderr();
  EXPECT_EQ(metrics.num_poses, 6u);
  EXPECT_NE(logged.find("only 6 of 60 poses of est"), std::string::npos) << logged;
  // Half of the shorter input or more is no warning, whichever input is shorter.
  EXPECT_EQ(PoorAssociationWarning(seconds, frame_ids, 30, 0.01), "");
  Trajectory first_ten;
  for (int i = 0; i < 10; ++i) first_ten.Append(i, Rigid3());
  EXPECT_EQ(PoorAssociationWarning(frame_ids, first_ten, 10, 0.01), "");
  EXPECT_NE(PoorAssociationWarning(frame_ids, first_ten, 4, 0.01), "");
}

TEST(TrajectoryMetrics, StatisticsMatchNumpy) {
  const ErrorStatistics s = ComputeStatistics({1.0, 4.0, 2.0, 3.0});
  EXPECT_EQ(s.median, 2.5);  // numpy averages the two middle values
  EXPECT_EQ(s.mean, 2.5);
  EXPECT_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(30.0 / 4.0));
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));
}

TEST(TrajectoryMetrics, BadInputsAreClearErrors) {
  Trajectory gt, est, one;
  for (int i = 0; i < 5; ++i) gt.Append(i, Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(i, i * i, 0)));
  for (int i = 0; i < 5; ++i) est.Append(100 + i, gt.world_from_cam[i]);
  one.Append(0.0, Rigid3());
  TrajectoryMetricsOptions options;
  EXPECT_THROW(EvaluateTrajectory(gt, est, options, "gt.txt", "est.txt"), InputError);  // nothing associates
  EXPECT_THROW(EvaluateTrajectory(gt, one, options), InputError);                       // 1 pose
  EXPECT_THROW(EvaluateTrajectory(gt, Trajectory(), options), InputError);              // empty
  Trajectory collinear_same;
  for (int i = 0; i < 5; ++i) collinear_same.Append(i, Rigid3());
  EXPECT_THROW(EvaluateTrajectory(collinear_same, collinear_same, options), InputError);  // degenerate
  options.associate_by_timestamp = false;
  EXPECT_THROW(EvaluateTrajectory(gt, one, options), InputError);  // lengths differ
  Trajectory nan_pose = gt;
  nan_pose.world_from_cam[2].translation().x() = NAN;
  EXPECT_THROW(EvaluateTrajectory(gt, nan_pose, options), InputError);
  EXPECT_THROW(SetOption(VisitOf(options), "align", "affine"), InputError);  // names only at the boundary
  try {
    options = TrajectoryMetricsOptions();
    EvaluateTrajectory(gt, est, options, "gt.txt", "est.txt");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("est.txt"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("gt.txt"), std::string::npos);
  }
}

TEST(TrajectoryMetrics, JsonHasTheDocumentedKeys) {
  const Trajectory gt = ReadTumTrajectory(kTrajectories + "freiburg1_xyz-groundtruth.txt");
  const Trajectory est = ReadTumTrajectory(kTrajectories + "freiburg1_xyz-ORB_kf_mono.txt");
  const TrajectoryMetrics m = EvaluateTrajectory(gt, est, TrajectoryMetricsOptions());
  const auto j = nlohmann::json::parse(TrajectoryMetricsToJson(m));
  for (const char* key : {"num_poses", "num_rpe_pairs", "scale", "ate_rmse", "rpe_trans_rmse", "rpe_rot_rmse_deg"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["num_poses"].get<std::size_t>(), m.num_poses);
  EXPECT_EQ(j["ate_rmse"].get<double>(), m.ate.rmse);  // full precision
  EXPECT_FALSE(TrajectoryMetricsTable(m).empty());
}

}  // namespace
}  // namespace rrr
