// eval/trajectory_metrics: ATE and RPE exactly as evo computes them for CUT3R / MonST3R.
//
// Pipeline (docs/eval_metrics.md section 1, evo v1.36.5):
//  1. Association. TUM: for each stamp of the shorter trajectory, the nearest stamp of the
//     longer one (first minimum), kept if |dt| <= max_time_difference; matches need not be
//     one-to-one. KITTI (or any index-paired input): pose i with pose i, equal lengths.
//  2. Alignment of the estimate onto the ground truth by Umeyama on positions (Sim(3),
//     SE(3) or none); translations are scaled first, then the pose is left-multiplied.
//  3. ATE = RMSE of ||t_est - t_gt|| over the associated poses.
//  4. RPE over consecutive associated pairs (i, i+1) of the aligned estimate:
//     E = (Q_i^-1 Q_i+1)^-1 (P_i^-1 P_i+1) with SE(3) inverses; RPE-T = RMSE ||trans(E)||,
//     RPE-R = RMSE of the rotation angle of E in degrees (through the quaternion).
// DL3DV-style extras (no public definition exists; our reading, see docs/benchmarks.md):
// rotation RMSE = RMSE of the absolute rotation error angle of Q_i^-1 P_i after alignment;
// ATE-norm = 100 * ATE / (path length of the associated ground truth).
#pragma once

#include <string>
#include <vector>

#include "rrr/core/options.h"
#include "rrr/geometry/alignment.h"
#include "rrr/geometry/trajectory.h"

namespace rrr {

struct TrajectoryMetricsOptions {
  AlignmentMode align = AlignmentMode::kSim3;
  bool associate_by_timestamp = true;  // false: pair poses by index (KITTI)
  double max_time_difference = 0.01;   // seconds, inclusive (evo's default)

  void Visit(OptionVisitor& v);
  void Check() const;
};

// The statistics evo prints for one error series.
struct ErrorStatistics {
  std::size_t count = 0;
  double rmse = 0.0, mean = 0.0, median = 0.0, std = 0.0, min = 0.0, max = 0.0, sse = 0.0;
};
// median = numpy's (mean of the two middle values); std = population standard deviation.
ErrorStatistics ComputeStatistics(const std::vector<double>& errors);

struct AssociatedPair {
  Trajectory ground_truth;  // matched subsets, same length, in the shorter input's order
  Trajectory estimate;
};
AssociatedPair AssociateByTimestamp(const Trajectory& ground_truth, const Trajectory& estimate,
                                    double max_time_difference);
AssociatedPair AssociateByIndex(const Trajectory& ground_truth, const Trajectory& estimate);

struct TrajectoryMetrics {
  std::size_t num_poses = 0;  // associated poses
  std::size_t num_rpe_pairs = 0;
  AlignmentMode align = AlignmentMode::kSim3;
  Sim3 alignment;                  // applied to the estimate
  ErrorStatistics ate;             // metres (ground-truth units)
  ErrorStatistics rpe_trans;       // metres
  ErrorStatistics rpe_rot_deg;     // degrees
  ErrorStatistics rot_deg;         // absolute rotation error after alignment, degrees
  double gt_path_length = 0.0;     // of the associated ground truth
  double ate_norm_pct = 0.0;       // 100 * ate.rmse / gt_path_length
  std::vector<double> ate_errors;  // per associated pose
};

// Throws InputError naming `gt_name` / `est_name` when nothing associates, when there are
// fewer than 2 poses, or when the alignment is degenerate; logs PoorAssociationWarning's warning
// (below) when a timestamp association is poor.
TrajectoryMetrics EvaluateTrajectory(const Trajectory& ground_truth, const Trajectory& estimate,
                                     const TrajectoryMetricsOptions& options,
                                     const std::string& gt_name = "ground truth",
                                     const std::string& est_name = "estimate");

// A warning for a TUM evaluation that associated fewer than half of the shorter input's poses
// (empty when it did not): evo scores such a subset without a word, and the usual cause is two
// timestamp conventions, e.g. a dataset's seconds against `rrr reconstruct`'s frame ids. The
// message names both files, the counts and the two timestamp ranges.
std::string PoorAssociationWarning(const Trajectory& ground_truth, const Trajectory& estimate,
                                   std::size_t associated_poses, double max_time_difference,
                                   const std::string& gt_name = "ground truth",
                                   const std::string& est_name = "estimate");

// One JSON object (num_poses, num_rpe_pairs, scale, ate_rmse, rpe_trans_rmse,
// rpe_rot_rmse_deg, ... and the full statistics) and a readable table.
std::string TrajectoryMetricsToJson(const TrajectoryMetrics& metrics, int indent = -1);
std::string TrajectoryMetricsTable(const TrajectoryMetrics& metrics);

}  // namespace rrr
