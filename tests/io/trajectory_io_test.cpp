#include "rrr/io/trajectory_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "rrr/core/error.h"
#include "rrr/geometry/rotation.h"

namespace rrr {
namespace {

const std::string kData = RRR_TEST_DATA_DIR;

// Expects an InputError whose source is `source` and whose location mentions `line`.
void ExpectLineError(const std::string& text, bool tum, long line) {
  try {
    if (tum) {
      ParseTumTrajectory(text, "traj.txt");
    } else {
      ParseKittiTrajectory(text, "traj.txt");
    }
    FAIL() << "no error for:\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "traj.txt");
    EXPECT_NE(e.location().find("line " + std::to_string(line)), std::string::npos) << e.what();
  }
}

TEST(TumTrajectory, ParsesCommentsBlankLinesAndNormalisesQuaternions) {
  const Trajectory t =
      ParseTumTrajectory("# timestamp tx ty tz qx qy qz qw\n\n1.5 1 2 3 0 0 0 2\n  2.5 0 0 0 0 0 1 1\n", "t.txt");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.timestamps[0], 1.5);
  EXPECT_EQ(t.world_from_cam[0].translation(), Eigen::Vector3d(1, 2, 3));
  EXPECT_LT((t.world_from_cam[0].rotation() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_NEAR(RotationAngle(t.world_from_cam[1].rotation()), M_PI / 2, 1e-15);
}

TEST(TumTrajectory, MalformedLinesNameTheFileAndLine) {
  ExpectLineError("0 0 0 0 0 0 0 1\n1 2 3\n", true, 2);                           // too few numbers
  ExpectLineError("0 0 0 0 0 0 0 1 9\n", true, 1);                                // too many
  ExpectLineError("# c\n0 0 0 x 0 0 0 1\n", true, 2);                             // not a number
  ExpectLineError("0 0 0 nan 0 0 0 1\n", true, 1);                                // NaN
  ExpectLineError("0 0 0 0 0 0 0 inf\n", true, 1);                                // inf
  ExpectLineError("0 0 0 0 0 0 0 0\n", true, 1);                                  // zero quaternion
  EXPECT_THROW(ParseTumTrajectory("# only a comment\n\n", "t.txt"), InputError);  // empty
  EXPECT_THROW(ParseTumTrajectory("", "t.txt"), InputError);
}

TEST(KittiTrajectory, ParsesAndRejectsMalformedLines) {
  const Trajectory t = ParseKittiTrajectory("1 0 0 1 0 1 0 2 0 0 1 3\n1 0 0 4 0 1 0 5 0 0 1 6\n", "k.txt");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.timestamps[1], 1.0);
  EXPECT_EQ(t.world_from_cam[1].translation(), Eigen::Vector3d(4, 5, 6));
  ExpectLineError("1 0 0 1 0 1 0 2 0 0 1\n", false, 1);
  ExpectLineError("1 0 0 1 0 1 0 2 0 0 1 3\n0 0 0 0 0 0 0 0 0 0 0 0\n", false, 2);  // singular
  ExpectLineError("1 0 0 1 0 1 0 2 0 0 1 -nan\n", false, 1);
}

TEST(TrajectoryFiles, RealFilesLoad) {
  const Trajectory tum = ReadTumTrajectory(kData + "/trajectories/freiburg1_xyz-groundtruth.txt");
  EXPECT_EQ(tum.size(), 3000u);
  const Trajectory kitti = ReadKittiTrajectory(kData + "/trajectories/KITTI_00_gt.txt");
  EXPECT_EQ(kitti.size(), 4541u);
  EXPECT_THROW(ReadTumTrajectory(kData + "/trajectories/missing.txt"), InputError);
}

TEST(TrajectoryFiles, WriteReadRoundTripIsExact) {
  const Trajectory kitti = ReadKittiTrajectory(kData + "/trajectories/KITTI_00_gt.txt");
  const auto dir = std::filesystem::temp_directory_path() / ("rrr_traj_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string kitti_path = (dir / "k.txt").string(), tum_path = (dir / "t.txt").string();
  WriteKittiTrajectory(kitti_path, kitti);
  const Trajectory back = ReadKittiTrajectory(kitti_path);
  ASSERT_EQ(back.size(), kitti.size());
  for (std::size_t i = 0; i < kitti.size(); ++i)
    EXPECT_EQ(back.world_from_cam[i].Matrix(), kitti.world_from_cam[i].Matrix());

  const Trajectory tum = ReadTumTrajectory(kData + "/trajectories/freiburg1_xyz-rgbdslam.txt");
  WriteTrajectory(tum_path, tum, TrajectoryFormat::kTum);
  const Trajectory tum_back = ReadTumTrajectory(tum_path);
  ASSERT_EQ(tum_back.size(), tum.size());
  for (std::size_t i = 0; i < tum.size(); ++i) {
    EXPECT_EQ(tum_back.timestamps[i], tum.timestamps[i]);
    EXPECT_EQ(tum_back.world_from_cam[i].translation(), tum.world_from_cam[i].translation());
    EXPECT_LT((tum_back.world_from_cam[i].rotation() - tum.world_from_cam[i].rotation()).norm(), 1e-14);
  }
  std::filesystem::remove_all(dir);
}

TEST(TrajectoryFormat, Parses) {
  EXPECT_EQ(ParseTrajectoryFormat("kitti"), TrajectoryFormat::kKitti);
  EXPECT_THROW(ParseTrajectoryFormat("euroc"), InputError);
}

}  // namespace
}  // namespace rrr
