// rrr eval-traj: ATE / RPE of an estimated trajectory against ground truth, as evo computes
// them (docs/eval_metrics.md section 1).
#include <cstdio>
#include <iostream>

#include "eval/trajectory_metrics.h"
#include "rrr/cli/commands.h"
#include "rrr/io/trajectory_io.h"

namespace rrr::cli {

void RegisterEvalTraj(CLI::App& app) {
  struct Args {
    std::string gt, est, format = "tum";
    AlignmentMode align = AlignmentMode::kSim3;
    double max_dt = 0.01;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "eval-traj",
      "Trajectory error of an estimate against ground truth: ATE after Umeyama alignment, RPE-T and RPE-R over "
      "consecutive associated poses (evo's definitions, as CUT3R / MonST3R use them)");
  cmd->add_option("--gt", args->gt, "ground-truth trajectory file (camera-to-world)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--est", args->est, "estimated trajectory file (camera-to-world)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--format", args->format,
                  "tum: 'timestamp tx ty tz qx qy qz qw', poses associated by timestamp; "
                  "kitti: 12 numbers (3x4 row-major) per line, poses paired by index")
      ->check(CLI::IsMember({"tum", "kitti"}))
      ->capture_default_str();
  AddEnumOption(cmd, "--align", args->align, AlignmentModeNames(),
                "Umeyama alignment on positions: sim3 (with scale), se3 or none");
  cmd->add_option("--max-time-difference", args->max_dt, "TUM association tolerance in seconds (inclusive)")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print one JSON object on stdout instead of a table");
  cmd->callback([args] {
    const TrajectoryFormat format = ParseTrajectoryFormat(args->format);
    const Trajectory gt = ReadTrajectory(args->gt, format);
    const Trajectory est = ReadTrajectory(args->est, format);
    TrajectoryMetricsOptions options;
    options.align = args->align;
    options.associate_by_timestamp = format == TrajectoryFormat::kTum;
    options.max_time_difference = args->max_dt;
    const TrajectoryMetrics metrics = EvaluateTrajectory(gt, est, options, args->gt, args->est);
    if (args->json) {
      std::cout << TrajectoryMetricsToJson(metrics) << std::endl;
    } else {
      std::cout << TrajectoryMetricsTable(metrics);
    }
  });
}

}  // namespace rrr::cli
