// The must-show numbers on real trajectories, through the simulator and the real back-end
// with the paper preset at the default noise: aggregated ATE at most half of chaining ATE, peak
// context <= M_max + 1, distractor rejection and clean acceptance >= 0.95. Several seeds and
// segments, none tuned individually. ATE is evaluated as `rrr eval-traj` does (Sim(3), timestamps).
#include "rrr/stream/stream_simulator.h"

#include <gtest/gtest.h>

#include "eval/trajectory_metrics.h"
#include "rrr/core/error.h"
#include "rrr/io/trajectory_io.h"
#include "tests/stream/long_trajectory.h"

namespace rrr {
namespace {

const std::string kTrajectories = std::string(RRR_TEST_DATA_DIR) + "/trajectories/";

Trajectory Slice(const Trajectory& t, std::size_t begin, std::size_t count, std::size_t stride = 1) {
  Trajectory out;
  for (std::size_t k = begin; k < t.size() && out.size() < count; k += stride)
    out.Append(t.timestamps[k], t.world_from_cam[k]);
  return out;
}

void ExpectMustShow(const Trajectory& gt, int64_t seed, const std::string& what) {
  SimulatorOptions sim;
  sim.seed = seed;
  const StreamOptions paper = StreamPreset("paper");
  const SimulationResult r = SimulateStream(gt, paper, sim);
  const TrajectoryMetrics est = EvaluateTrajectory(r.ground_truth, r.estimate, TrajectoryMetricsOptions());
  const TrajectoryMetrics chain = EvaluateTrajectory(r.ground_truth, r.chain, TrajectoryMetricsOptions());
  const double reject = static_cast<double>(r.rejected_distractors) / std::max<int64_t>(1, r.distractors);
  const double accept = static_cast<double>(r.accepted_real) / r.real_frames;
  std::cout << what << " seed " << seed << ": ATE " << est.ate.rmse << " chain " << chain.ate.rmse << " peak "
            << r.peak_context << " keyframes " << r.keyframe_admissions << " resets " << r.resets << " distractors "
            << r.distractors << " reject " << reject << " accept " << accept << " (" << r.seconds << " s)" << std::endl;
  EXPECT_LE(est.ate.rmse, 0.5 * chain.ate.rmse) << what;
  EXPECT_LE(r.peak_context, paper.keyframes.max_keyframes + 1) << what;
  EXPECT_GT(r.distractors, 0) << what;
  EXPECT_GE(reject, 0.95) << what;
  EXPECT_GE(accept, 0.95) << what;
}

TEST(SimulateStream, Kitti00First1000) {
  const Trajectory gt = ReadKittiTrajectory(kTrajectories + "KITTI_00_gt.txt");
  for (int64_t seed : {1, 2, 3}) ExpectMustShow(Slice(gt, 0, 1000), seed, "KITTI 00 [0, 1000)");
}

TEST(SimulateStream, Kitti00OtherSegment) {
  const Trajectory gt = ReadKittiTrajectory(kTrajectories + "KITTI_00_gt.txt");
  ExpectMustShow(Slice(gt, 2500, 1000), 4, "KITTI 00 [2500, 3500)");
}

// The TUM ground truth is motion capture at 100 Hz; the camera ran at 30 Hz, so the stream is
// every 3rd pose (the whole sequence, 6986 frames).
TEST(SimulateStream, Fr2Desk) {
  const Trajectory gt = ReadTumTrajectory(kTrajectories + "fr2_desk_groundtruth.txt");
  ExpectMustShow(Slice(gt, 0, gt.size(), 3), 1, "fr2_desk (every 3rd pose)");
}

TEST(SimulateStream, Fr1XyzOtherSeed) {
  const Trajectory gt = ReadTumTrajectory(kTrajectories + "freiburg1_xyz-groundtruth.txt");
  ExpectMustShow(Slice(gt, 0, gt.size(), 3), 5, "fr1_xyz (every 3rd pose)");
}

TEST(SimulateStream, SameSeedSameResult) {
  const Trajectory gt = Slice(ReadKittiTrajectory(kTrajectories + "KITTI_00_gt.txt"), 0, 200);
  const SimulationResult a = SimulateStream(gt, StreamPreset("paper"), SimulatorOptions());
  const SimulationResult b = SimulateStream(gt, StreamPreset("paper"), SimulatorOptions());
  ASSERT_EQ(a.estimate.size(), b.estimate.size());
  for (std::size_t k = 0; k < a.estimate.size(); ++k) {
    EXPECT_EQ(a.estimate.world_from_cam[k].translation(), b.estimate.world_from_cam[k].translation());
  }
}

// Bounded memory: the back-end's own containers stop growing once the bank is full (measured by
// StreamBackend::MemoryBytes every 500 frames of a 5000-frame stream; the 10,000-frame measurement
// is tests/bench/stream_memory_bench.cpp, reported in docs/streaming.md).
TEST(SimulateStream, BackendMemoryIsFlat) {
  const SimulationResult r =
      SimulateStream(testing::LongRoomTrajectory(5000), StreamPreset("paper"), SimulatorOptions(), 500);
  ASSERT_GE(r.memory.size(), 10u);
  ASSERT_EQ(r.memory[3].frame, 2000);
  const std::size_t at_2000 = r.memory[3].backend_bytes;
  for (const MemorySample& s : r.memory) {
    if (s.frame >= 2000) {
      EXPECT_LE(s.backend_bytes, at_2000 * 11 / 10) << "frame " << s.frame;
    }
  }
  EXPECT_LE(r.peak_context, 101);
}

// Without the gate (official presets) distractors are accepted, become references and hurt the
// trajectory, but every edge stays finite and the run completes.
TEST(SimulateStream, OfficialPresetsAcceptDistractors) {
  const Trajectory gt = Slice(ReadTumTrajectory(kTrajectories + "fr2_desk_groundtruth.txt"), 0, 300, 3);
  for (const std::string preset : {"official-test", "official-local", "official-strided"}) {
    const SimulationResult r = SimulateStream(gt, StreamPreset(preset), SimulatorOptions());
    EXPECT_EQ(r.rejected_distractors, 0) << preset;
    EXPECT_EQ(r.accepted_real, r.real_frames) << preset;
    for (const Rigid3& p : r.estimate.world_from_cam) ASSERT_TRUE(p.AllFinite()) << preset;
    EXPECT_NO_THROW(EvaluateTrajectory(r.ground_truth, r.estimate, TrajectoryMetricsOptions())) << preset;
  }
}

TEST(SimulateStream, RejectsBadInput) {
  Trajectory one;
  one.Append(0, Rigid3());
  EXPECT_THROW(SimulateStream(one, StreamPreset("paper"), SimulatorOptions()), InputError);
  SimulatorOptions bad;
  bad.corrupt_fraction = 2.0;
  EXPECT_THROW(bad.Check(), InputError);
}

}  // namespace
}  // namespace rrr
