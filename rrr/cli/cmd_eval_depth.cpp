// rrr eval-depth: video-depth metrics of predicted depth maps against ground truth, as
// CUT3R's eval/video_depth computes them (docs/eval_metrics.md section 3).
#include <iostream>
#include <memory>

#include "eval/depth_metrics.h"
#include "rrr/cli/commands.h"

namespace rrr::cli {

void RegisterEvalDepth(CLI::App& app) {
  struct Args {
    std::string pred, gt;
    DepthAlignment align = DepthAlignment::kMedian;
    double max_depth = 0.0, clip_pred = 0.0;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "eval-depth",
      "Depth metrics (Abs Rel, Sq Rel, RMSE, log RMSE, delta < 1.25^k) of NNNNNN.npy depth maps against ground "
      "truth, with one alignment per sequence (CUT3R's definitions)");
  cmd->add_option("--pred", args->pred,
                  "folder of predicted NNNNNN.npy depth maps (H x W), or of one sub-folder per sequence; a map of "
                  "another size is resized bicubically to the GT size")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--gt", args->gt, "folder of ground-truth NNNNNN.npy depth maps (0 = invalid), laid out like --pred")
      ->required()
      ->check(CLI::ExistingDirectory);
  AddEnumOption(cmd, "--align", args->align, DepthAlignmentNames(),
                "none (metric depth); median: s = median(gt)/median(pred), lower middle values; scale: CUT3R's IRLS "
                "L1 scale; scale-shift: CUT3R's Adam L1 fit of s and t");
  cmd->add_option("--max-depth", args->max_depth,
                  "valid pixels have 0 < gt < M (Sintel and Bonn: 70); 0 or absent: gt > 0 only (KITTI)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--clip-pred", args->clip_pred,
                  "clamp the aligned prediction to at most M (Sintel: 70); 0 or absent: no clamp")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", args->json, "print one JSON object on stdout instead of a table");
  cmd->callback([args] {
    DepthEvalOptions options;
    options.align = args->align;
    options.max_depth = args->max_depth;
    options.clip_pred = args->clip_pred;
    options.Check();
    const DepthEvaluation evaluation = EvaluateDepthFolders(args->pred, args->gt, options);
    if (args->json) {
      std::cout << DepthEvaluationToJson(evaluation) << std::endl;
    } else {
      std::cout << DepthEvaluationTable(evaluation);
    }
  });
}

}  // namespace rrr::cli
