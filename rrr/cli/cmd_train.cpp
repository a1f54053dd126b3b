// rrr train: runs (or resumes) a training run from a config (train/trainer.h); the final weights
// land in DIR/final.safetensors in the export format.
#include <iostream>

#include "rrr/cli/commands.h"
#include "rrr/core/error.h"
#include "rrr/core/stop_signal.h"
#include "train/memory_estimate.h"
#include "train/train_options.h"
#include "train/trainer.h"

namespace rrr::cli {

void RegisterTrain(CLI::App& app) {
  struct Args {
    std::string config, out;
    std::vector<std::string> overrides;
    int64_t stop_after = -1;
    bool fixed_batch = false;
    bool dry_run = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "train",
      "Train R^3 (stage 1: frame-causal absolute pose + depth; stage 2: relative pair head + focal + depth) from a "
      "config (configs/train/*.yaml). Resumes from DIR/checkpoints when checkpoint.resume is on; multi-process data "
      "parallelism via RANK / WORLD_SIZE / MASTER_ADDR / MASTER_PORT. Ctrl-C / SIGTERM stops after the current "
      "step with a checkpoint (exit 130 / 143); the same command resumes");
  cmd->add_option("--config", args->config, "training config YAML (train/train_options.h)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out,
                  "run folder: checkpoints/, metrics.jsonl, final.safetensors (required unless --dry-run)");
  cmd->add_option("--set", args->overrides,
                  "override a config field, name=value (repeatable; a mixture entry is data.mixture[i].key)");
  cmd->add_option("--stop-after", args->stop_after,
                  "stop with a checkpoint after this many optimiser steps (resume later with the same command)")
      ->check(CLI::Range(int64_t{1}, INT64_MAX));
  cmd->add_flag("--overfit-one-batch", args->fixed_batch,
                "train on the first micro-batch at every step (a model that cannot fit it has a bug or no capacity)");
  cmd->add_flag("--dry-run", args->dry_run,
                "print the memory one rank needs (parameters, gradients, AdamW state, teacher, activations of the "
                "largest micro-batch, measured on small probe clips) and the trainable parameter count; train nothing");
  cmd->callback([args] {
    const TrainOptions options = LoadTrainOptions(args->config, args->overrides);
    if (args->dry_run) {
      std::cout << FormatMemoryEstimate(EstimateTrainingMemory(options), options) << std::endl;
      return;
    }
    if (args->out.empty()) throw InputError("option", "--out", "missing", "the run folder (or --dry-run)");
    TrainerControls controls;
    controls.out_dir = args->out;
    controls.stop_after_step = args->stop_after;
    controls.fixed_batch = args->fixed_batch;
    TrainerResult r;
    {
      const StopSignals stop;  // SIGINT / SIGTERM: stop after the current step, with a checkpoint
      r = RunTraining(options, controls);
    }
    std::cout << "trained steps " << r.first_step << ".." << r.steps_done << " of " << options.steps
              << " (trainable parameters " << r.trainable_parameters << " of " << r.total_parameters << ")";
    if (!r.step_losses.empty()) std::cout << ", last loss " << r.step_losses.back();
    std::cout << std::endl;
    if (!r.final_weights.empty()) std::cout << "wrote " << r.final_weights << std::endl;
    if (r.stop_signal != 0) {
      std::cout << "stopped by " << StopSignalName(r.stop_signal) << " after step " << r.steps_done
                << "; checkpoint written, the same command resumes" << std::endl;
      throw ExitStatus{ExitStatusForSignal(r.stop_signal)};
    }
  });
}

}  // namespace rrr::cli
