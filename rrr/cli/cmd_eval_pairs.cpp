// rrr eval-pairs: pairwise relative-pose accuracy of an R^3 checkpoint on a dataset or on seeded
// synthetic scenes (eval/pair_evaluation.h), with the identity-rotation baseline.
#include <cstdio>
#include <iostream>

#include "eval/confidence_bins.h"
#include "eval/pair_evaluation.h"
#include "rrr/cli/commands.h"
#include "rrr/core/error.h"

namespace rrr::cli {

void RegisterEvalPairs(CLI::App& app) {
  struct Args {
    PairEvaluationOptions options;
    std::string size;
    bool json = false;
    int bins = 0;
    std::string out;
  };
  auto args = std::make_shared<Args>();
  PairEvaluationOptions& o = args->options;
  CLI::App* cmd = app.add_subcommand(
      "eval-pairs",
      "Pairwise relative-pose accuracy of an R^3 checkpoint: median rotation and translation-direction errors, "
      "RRA/RTA at 5/15/30 deg, AUC@30, Spearman correlation of each confidence with its error, and the identity-"
      "rotation baseline, over the causal pairs of fixed-stride clips (docs/evaluation.md)");
  cmd->add_option("--checkpoint", o.checkpoint, "R^3 safetensors checkpoint")->required()->check(CLI::ExistingFile);
  cmd->add_option("--model-config", o.model_config,
                  "model config for checkpoints without a stored one (default: stored, else R^3-Large)")
      ->check(CLI::ExistingFile);
  auto* dataset = cmd->add_option("--dataset", o.dataset.name, "dataset registry name (rrr data-check --list)");
  cmd->add_option("--root", o.dataset.root, "dataset root folder")->needs(dataset);
  cmd->add_option("--split", o.dataset.split, "dataset split")->needs(dataset)->capture_default_str();
  cmd->add_option("--param", o.dataset.params, "reader parameter key=value (repeatable)")->needs(dataset);
  auto* seed = cmd->add_option("--synthetic-seed", o.synthetic_seed,
                               "evaluate on procedural scenes of seeds S, S+1, ... (training uses 0..scenes-1)")
                   ->check(CLI::NonNegativeNumber)
                   ->excludes(dataset);
  dataset->excludes(seed);
  cmd->add_option("--synthetic-frames", o.synthetic_frames,
                  "frames rendered per synthetic scene (0 = one clip's span, at least 24); clips are spread over them")
      ->needs(seed)
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--sequences", o.sequences, "number of sequences (0 = all of the dataset)")->capture_default_str();
  cmd->add_option("--clips", o.clips_per_sequence, "clips per sequence")->capture_default_str();
  cmd->add_option("--views", o.views, "frames per clip")->capture_default_str();
  cmd->add_option("--stride", o.stride, "frame step inside a clip")->capture_default_str();
  cmd->add_flag("--reverse", o.reverse,
                "play every clip backwards (last frame first): tells image motion from a learnt direction of travel");
  cmd->add_option("--size", args->size,
                  "network input WxH (multiples of 14); default: the checkpoint's training size, else 518x392");
  cmd->add_option("--device", o.device, "cpu or cuda")->check(CLI::IsMember({"cpu", "cuda"}))->capture_default_str();
  cmd->add_flag("--json", args->json, "print one JSON object");
  cmd->add_option("--bins", args->bins,
                  "also the paper's confidence-versus-error diagnostic: pairs sorted by predicted confidence in N "
                  "equal-count bins, mean / median error per bin (printed; CSV and SVG plot with --out)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--out", args->out, "--bins: folder for confidence_bins.csv and confidence_bins.svg");
  cmd->callback([args] {
    PairEvaluationOptions& o = args->options;
    if (o.synthetic_seed < 0 && o.dataset.name.empty()) {
      throw InputError("command line", "--dataset / --synthetic-seed", "no evaluation data given",
                       "--dataset NAME --root DIR, or --synthetic-seed S");
    }
    if (!args->size.empty()) {
      char x = 0;
      if (std::sscanf(args->size.c_str(), "%d%c%d", &o.image_width, &x, &o.image_height) != 3 || x != 'x') {
        throw InputError("command line", "--size", "'" + args->size + "' is not WxH", "e.g. 112x84");
      }
    }
    if (!args->out.empty() && args->bins == 0)
      throw InputError("command line", "--out", "given without --bins", "--bins N");
    const PairEvaluationResult r = EvaluatePairs(o);
    if (args->bins > 0) {
      const auto rotation = BinErrorsByConfidence(r.pairs, PairComponent::kRotation, args->bins);
      const auto translation = BinErrorsByConfidence(r.pairs, PairComponent::kTranslation, args->bins);
      if (!args->out.empty()) WriteConfidenceBins(rotation, translation, args->out);
      if (!args->json) std::cout << ConfidenceBinsMarkdown(rotation, translation) << "\n";
    }
    if (args->json) {
      std::cout << PairEvaluationJson(r) << std::endl;
      return;
    }
    const PairAccuracy& a = r.accuracy;
    std::printf("pairs %lld (%lld sequences, %lld clips%s, input %dx%d, %.1f s)\n", static_cast<long long>(a.num_pairs),
                static_cast<long long>(r.sequences), static_cast<long long>(r.clips),
                r.reversed ? " played backwards" : "", r.image_width, r.image_height, r.seconds);
    std::printf("rotation     median %.3f deg  mean %.3f  RRA@5/15/30 %.3f %.3f %.3f\n", a.median_rot_err_deg,
                a.mean_rot_err_deg, a.rra_5, a.rra_15, a.rra_30);
    std::printf("translation  median %.3f deg  mean %.3f  RTA@5/15/30 %.3f %.3f %.3f\n", a.median_trans_dir_err_deg,
                a.mean_trans_dir_err_deg, a.rta_5, a.rta_15, a.rta_30);
    std::printf("length       median factor %.3f (per clip, up to its scale; a constant length: %.3f)\n",
                a.median_trans_length_factor, a.median_constant_length_factor);
    std::printf("AUC@30 %.4f   Spearman(conf, err) rotation %.3f translation %.3f\n", a.auc30, a.spearman_rot_conf_err,
                a.spearman_trans_conf_err);
    std::printf("identity rotation baseline: median %.3f deg  RRA@5/15/30 %.3f %.3f %.3f\n",
                a.median_identity_rot_err_deg, a.identity_rra_5, a.identity_rra_15, a.identity_rra_30);
  });
}

}  // namespace rrr::cli
