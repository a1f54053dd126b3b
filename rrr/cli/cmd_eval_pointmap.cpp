// rrr eval-pointmap: accuracy, completion and normal consistency of a predicted point cloud
// against ground truth, as CUT3R's / Spann3R's point-map evaluation computes them with
// Open3D (docs/eval_metrics.md section 2).
#include <iostream>
#include <memory>

#include "eval/pointmap_metrics.h"
#include "rrr/cli/commands.h"

namespace rrr::cli {

void RegisterEvalPointmap(CLI::App& app) {
  struct Args {
    std::string pred, gt;
    double icp_threshold = 0.1;
    bool no_icp = false, json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "eval-pointmap",
      "Acc / Comp (mean and median nearest-neighbour distances) and NC (30-NN normals) of a predicted point cloud "
      "against ground truth, after rigid point-to-point ICP of the prediction (Open3D, as CUT3R / Spann3R)");
  cmd->add_option("--pred", args->pred, "predicted cloud: binary little-endian PLY with float or double x, y, z")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--gt", args->gt, "ground-truth cloud, same format and units")->required()->check(CLI::ExistingFile);
  CLI::Option* threshold =
      cmd->add_option("--icp-threshold", args->icp_threshold, "ICP max correspondence distance, in cloud units")
          ->check(CLI::PositiveNumber)
          ->capture_default_str();
  cmd->add_flag("--no-icp", args->no_icp, "evaluate the clouds as given, without ICP")->excludes(threshold);
  cmd->add_flag("--json", args->json, "print one JSON object on stdout instead of a table");
  cmd->callback([args] {
    PointmapEvalOptions options;
    options.icp = !args->no_icp;
    options.icp_threshold = args->icp_threshold;
    options.Check();
    const PointmapMetrics metrics = EvaluatePointmapFiles(args->pred, args->gt, options);
    if (args->json) {
      std::cout << PointmapMetricsToJson(metrics, options) << std::endl;
    } else {
      std::cout << PointmapMetricsTable(metrics, options);
    }
  });
}

}  // namespace rrr::cli
