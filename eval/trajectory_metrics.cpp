#include "eval/trajectory_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "rrr/core/error.h"
#include "rrr/core/log.h"
#include "rrr/geometry/rotation.h"
#include "rrr/io/text_format.h"

namespace rrr {

void TrajectoryMetricsOptions::Visit(OptionVisitor& v) {
  v.EnumField("align", align, AlignmentModeNames(),
              "sim3 | se3 | none: Umeyama alignment of the estimate on positions");
  v.Field("associate_by_timestamp", associate_by_timestamp, "false pairs poses by index");
  v.Field("max_time_difference", max_time_difference, "association tolerance in seconds (inclusive)");
}

void TrajectoryMetricsOptions::Check() const {
  RequireOption(max_time_difference >= 0.0 && std::isfinite(max_time_difference), "max_time_difference",
                "must be finite and non-negative", "seconds >= 0");
}

ErrorStatistics ComputeStatistics(const std::vector<double>& errors) {
  ErrorStatistics s;
  s.count = errors.size();
  if (errors.empty()) return s;
  double sum = 0.0, sse = 0.0;
  for (double e : errors) {
    sum += e;
    sse += e * e;
  }
  const double n = static_cast<double>(errors.size());
  s.mean = sum / n;
  s.sse = sse;
  s.rmse = std::sqrt(sse / n);
  double var = 0.0;
  for (double e : errors) var += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(var / n);
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  const std::size_t mid = sorted.size() / 2;
  s.median = sorted.size() % 2 == 1 ? sorted[mid] : 0.5 * (sorted[mid - 1] + sorted[mid]);
  return s;
}

AssociatedPair AssociateByTimestamp(const Trajectory& ground_truth, const Trajectory& estimate,
                                    double max_time_difference) {
  // evo: the shorter trajectory drives; ties in length make the estimate the shorter one.
  const bool est_longer = estimate.size() > ground_truth.size();
  const Trajectory& shorter = est_longer ? ground_truth : estimate;
  const Trajectory& longer = est_longer ? estimate : ground_truth;
  Trajectory short_matched, long_matched;
  for (std::size_t i = 0; i < shorter.size(); ++i) {
    const double stamp = shorter.timestamps[i];
    std::size_t best = 0;
    double best_diff = std::abs(longer.timestamps[0] - stamp);
    for (std::size_t j = 1; j < longer.size(); ++j) {
      const double diff = std::abs(longer.timestamps[j] - stamp);
      if (diff < best_diff) {
        best_diff = diff;
        best = j;
      }
    }
    if (best_diff <= max_time_difference) {
      short_matched.Append(stamp, shorter.world_from_cam[i]);
      long_matched.Append(longer.timestamps[best], longer.world_from_cam[best]);
    }
  }
  AssociatedPair pair;
  pair.ground_truth = est_longer ? std::move(short_matched) : std::move(long_matched);
  pair.estimate = est_longer ? std::move(long_matched) : std::move(short_matched);
  return pair;
}

namespace {
std::string TimestampRange(const Trajectory& t) {
  const auto [lo, hi] = std::minmax_element(t.timestamps.begin(), t.timestamps.end());
  return FormatDouble(*lo) + " .. " + FormatDouble(*hi);
}
}  // namespace

std::string PoorAssociationWarning(const Trajectory& ground_truth, const Trajectory& estimate,
                                   std::size_t associated_poses, double max_time_difference,
                                   const std::string& gt_name, const std::string& est_name) {
  const std::size_t shorter = std::min(ground_truth.size(), estimate.size());
  if (shorter == 0 || 2 * associated_poses >= shorter) return "";
  return "only " + std::to_string(associated_poses) + " of " + std::to_string(estimate.size()) + " poses of " +
         est_name + " have a timestamp within " + FormatDouble(max_time_difference) + " s of one of the " +
         std::to_string(ground_truth.size()) + " poses of " + gt_name + " (timestamps " + TimestampRange(estimate) +
         " against " + TimestampRange(ground_truth) +
         "); the metrics cover those poses only. rrr reconstruct writes frame ids (0, 1, ...) as timestamps: "
         "give both files the same convention";
}

AssociatedPair AssociateByIndex(const Trajectory& ground_truth, const Trajectory& estimate) {
  if (ground_truth.size() != estimate.size()) {
    throw InputError("trajectory pairing", "",
                     "index pairing needs equal lengths, got " + std::to_string(ground_truth.size()) +
                         " ground-truth and " + std::to_string(estimate.size()) + " estimated poses",
                     "the same number of poses in both files");
  }
  return AssociatedPair{ground_truth, estimate};
}

TrajectoryMetrics EvaluateTrajectory(const Trajectory& ground_truth, const Trajectory& estimate,
                                     const TrajectoryMetricsOptions& options, const std::string& gt_name,
                                     const std::string& est_name) {
  options.Check();
  if (ground_truth.empty()) throw InputError(gt_name, "", "no poses", "a non-empty trajectory");
  if (estimate.empty()) throw InputError(est_name, "", "no poses", "a non-empty trajectory");
  for (const Trajectory* t : {&ground_truth, &estimate}) {
    for (std::size_t i = 0; i < t->size(); ++i) {
      if (!t->world_from_cam[i].AllFinite() || !std::isfinite(t->timestamps[i])) {
        throw InputError(t == &ground_truth ? gt_name : est_name, "pose " + std::to_string(i), "not finite",
                         "finite poses");
      }
    }
  }
  AssociatedPair pair = options.associate_by_timestamp
                            ? AssociateByTimestamp(ground_truth, estimate, options.max_time_difference)
                            : AssociateByIndex(ground_truth, estimate);
  const std::size_t n = pair.estimate.size();
  if (n == 0) {
    throw InputError(
        est_name, "",
        "no timestamp within " + FormatDouble(options.max_time_difference) + " s of a timestamp of " + gt_name,
        "overlapping timestamps (or pair by index)");
  }
  if (n < 2) {
    throw InputError(est_name, "", "only 1 associated pose", "at least 2 for alignment and RPE");
  }
  if (options.associate_by_timestamp) {
    const std::string warning =
        PoorAssociationWarning(ground_truth, estimate, n, options.max_time_difference, gt_name, est_name);
    if (!warning.empty()) {
      RRR_LOG(kWarning) << warning;
    }
  }

  TrajectoryMetrics m;
  m.num_poses = n;
  m.align = options.align;
  const AlignmentMode mode = options.align;
  if (mode != AlignmentMode::kNone) {
    m.alignment =
        UmeyamaAlignment(pair.estimate.Positions(), pair.ground_truth.Positions(), mode == AlignmentMode::kSim3);
  }
  std::vector<Rigid3> aligned(n);
  for (std::size_t i = 0; i < n; ++i) aligned[i] = m.alignment.TransformPose(pair.estimate.world_from_cam[i]);

  std::vector<double> rot_errors(n);
  m.ate_errors.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Rigid3& q = pair.ground_truth.world_from_cam[i];
    m.ate_errors[i] = (aligned[i].translation() - q.translation()).norm();
    const Rigid3 error = q.Inverse() * aligned[i];
    rot_errors[i] = DegreesFromRadians(RotationAngle(error.rotation()));
  }
  m.ate = ComputeStatistics(m.ate_errors);
  m.rot_deg = ComputeStatistics(rot_errors);

  std::vector<double> rpe_t, rpe_r;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Rigid3 q_rel = RelativePose(pair.ground_truth.world_from_cam[i], pair.ground_truth.world_from_cam[i + 1]);
    const Rigid3 p_rel = RelativePose(aligned[i], aligned[i + 1]);
    const Rigid3 error = q_rel.Inverse() * p_rel;
    rpe_t.push_back(error.translation().norm());
    rpe_r.push_back(DegreesFromRadians(RotationAngle(error.rotation())));
  }
  m.num_rpe_pairs = rpe_t.size();
  m.rpe_trans = ComputeStatistics(rpe_t);
  m.rpe_rot_deg = ComputeStatistics(rpe_r);
  m.gt_path_length = pair.ground_truth.PathLength();
  m.ate_norm_pct = m.gt_path_length > 0.0 ? 100.0 * m.ate.rmse / m.gt_path_length : 0.0;
  return m;
}

namespace {
nlohmann::json StatisticsJson(const ErrorStatistics& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
          {"min", s.min},   {"max", s.max},   {"sse", s.sse},       {"count", s.count}};
}
}  // namespace

std::string TrajectoryMetricsToJson(const TrajectoryMetrics& m, int indent) {
  nlohmann::json j;
  j["num_poses"] = m.num_poses;
  j["num_rpe_pairs"] = m.num_rpe_pairs;
  j["align"] = AlignmentModeName(m.align);
  j["scale"] = m.alignment.scale();
  j["ate_rmse"] = m.ate.rmse;
  j["rpe_trans_rmse"] = m.rpe_trans.rmse;
  j["rpe_rot_rmse_deg"] = m.rpe_rot_deg.rmse;
  j["rot_rmse_deg"] = m.rot_deg.rmse;
  j["ate_norm_pct"] = m.ate_norm_pct;
  j["gt_path_length"] = m.gt_path_length;
  j["ate"] = StatisticsJson(m.ate);
  j["rpe_trans"] = StatisticsJson(m.rpe_trans);
  j["rpe_rot_deg"] = StatisticsJson(m.rpe_rot_deg);
  j["rot_deg"] = StatisticsJson(m.rot_deg);
  const Eigen::Matrix4d a = m.alignment.Matrix();
  j["alignment_matrix"] = {{a(0, 0), a(0, 1), a(0, 2), a(0, 3)},
                           {a(1, 0), a(1, 1), a(1, 2), a(1, 3)},
                           {a(2, 0), a(2, 1), a(2, 2), a(2, 3)},
                           {a(3, 0), a(3, 1), a(3, 2), a(3, 3)}};
  return j.dump(indent);
}

std::string TrajectoryMetricsTable(const TrajectoryMetrics& m) {
  char line[256];
  std::string out;
  std::snprintf(line, sizeof(line), "associated poses %zu, RPE pairs %zu, alignment %s, scale %.12g\n", m.num_poses,
                m.num_rpe_pairs, AlignmentModeName(m.align), m.alignment.scale());
  out += line;
  std::snprintf(line, sizeof(line), "%-14s %14s %14s %14s %14s %14s\n", "metric", "rmse", "mean", "median", "std",
                "max");
  out += line;
  const auto row = [&](const char* name, const ErrorStatistics& s) {
    std::snprintf(line, sizeof(line), "%-14s %14.9f %14.9f %14.9f %14.9f %14.9f\n", name, s.rmse, s.mean, s.median,
                  s.std, s.max);
    out += line;
  };
  row("ATE (m)", m.ate);
  row("RPE-T (m)", m.rpe_trans);
  row("RPE-R (deg)", m.rpe_rot_deg);
  row("rot err (deg)", m.rot_deg);
  std::snprintf(line, sizeof(line), "ATE-norm %.6f %% of the ground-truth path length %.6f m\n", m.ate_norm_pct,
                m.gt_path_length);
  out += line;
  return out;
}

}  // namespace rrr
