// rrr train: runs (or resumes) a training run from a config (train/trainer.h); the final weights
// land in DIR/final.safetensors in the export format.
#include <iostream>

#include "rrr/cli/commands.h"
#include "train/train_options.h"
#include "train/trainer.h"

namespace rrr::cli {

void RegisterTrain(CLI::App& app) {
  struct Args {
    std::string config, out;
    std::vector<std::string> overrides;
    int64_t stop_after = -1;
    bool fixed_batch = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "train",
      "Train R^3 (stage 1: frame-causal absolute pose + depth; stage 2: relative pair head + focal + depth) from a "
      "config (configs/train/*.yaml). Resumes from DIR/checkpoints when checkpoint.resume is on; multi-process data "
      "parallelism via RANK / WORLD_SIZE / MASTER_ADDR / MASTER_PORT");
  cmd->add_option("--config", args->config, "training config YAML (train/train_options.h)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "run folder: checkpoints/, metrics.jsonl, final.safetensors")->required();
  cmd->add_option("--set", args->overrides,
                  "override a config field, name=value (repeatable; a mixture entry is data.mixture[i].key)");
  cmd->add_option("--stop-after", args->stop_after,
                  "stop with a checkpoint after this many optimiser steps (resume later with the same command)")
      ->check(CLI::Range(int64_t{1}, INT64_MAX));
  cmd->add_flag("--overfit-one-batch", args->fixed_batch,
                "train on the first micro-batch at every step (a model that cannot fit it has a bug or no capacity)");
  cmd->callback([args] {
    const TrainOptions options = LoadTrainOptions(args->config, args->overrides);
    TrainerControls controls;
    controls.out_dir = args->out;
    controls.stop_after_step = args->stop_after;
    controls.fixed_batch = args->fixed_batch;
    const TrainerResult r = RunTraining(options, controls);
    std::cout << "trained steps " << r.first_step << ".." << r.steps_done << " of " << options.steps
              << " (trainable parameters " << r.trainable_parameters << " of " << r.total_parameters << ")";
    if (!r.step_losses.empty()) std::cout << ", last loss " << r.step_losses.back();
    std::cout << std::endl;
    if (!r.final_weights.empty()) std::cout << "wrote " << r.final_weights << std::endl;
  });
}

}  // namespace rrr::cli
