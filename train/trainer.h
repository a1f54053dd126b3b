// train/trainer: the R^3 training loop (`rrr train`), built from the parts in train/ and the data
// layer.
//
// Stage 1 trains the frame-causal network on absolute poses (c2w relative to the clip's first
// camera, the DA3 decoder or R^3's absolute branch) + depth; stage 2 the relative pair head +
// focal + depth. The micro-batches are planned from the mixture's clip order (a deterministic
// function of the seed and the number of micro-batches done, which is all the sampler state a
// checkpoint needs): clips of one input shape (data.shape: fixed, aspect-ratio buckets or native),
// cut to a common view count drawn in [views_min, views_max] (views_max_late after the curriculum
// switch), packed up to data.views_per_batch views per rank (or data.clips_per_batch clips), each
// rank taking its disjoint shard; one whole-clip forward per micro-batch. Each rank works on its
// device (cuda:LOCAL_RANK or the CPU). model.init_checkpoint may be of either family
// (LoadInitialization; DIR/init_report.json says what was loaded and initialised). AdamW / schedule / accumulation /
// clipping come from optimizer.h, checkpoints and exact resume from checkpoint.h, the gradient
// all-reduce from distributed.h when WORLD_SIZE > 1; rank 0 logs (metrics_log.h) and saves.
// At the end the weights are exported to <out>/final.safetensors (export.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "train/train_options.h"

namespace rrr {

struct TrainerControls {
  std::string out_dir;           // run folder: checkpoints/, metrics.jsonl, final.safetensors
  int64_t stop_after_step = -1;  // >= 0: stop (with a checkpoint) after this many steps (tests, preemption)
  bool fixed_batch = false;      // every micro-batch is the first one (overfitting check)
};

// One micro-batch this process trained on.
struct MicroBatchRecord {
  std::string shape;                    // input "WxH"
  int64_t clips = 0;                    // clips on this rank
  int64_t views = 0;                    // views per clip
  std::vector<std::size_t> components;  // per clip: index of its data.mixture entry (0 for data.dataset)
};

struct TrainerResult {
  int64_t first_step = 0;                       // step the run started from (> 0 after a resume)
  int64_t steps_done = 0;                       // optimiser steps completed in total
  std::vector<double> step_losses;              // mean total loss of each step run by this call, in order
  std::vector<double> step_seconds;             // wall time of each of those steps (data, forward, backward, update)
  std::vector<int64_t> step_views;              // views of each of those steps, all ranks and micro-batches
  std::vector<MicroBatchRecord> micro_batches;  // this rank's micro-batches, in order
  int64_t views_seen = 0;                       // views (frames) this process trained on in this call
  int64_t trainable_parameters = 0;             // elements of the trainable tensors
  int64_t total_parameters = 0;
  std::string final_weights;  // path of the export ("" when stopped early)
  int stop_signal = 0;        // the SIGINT / SIGTERM that stopped the run (with a checkpoint)
};

// Runs (or resumes) the training described by `options`. InputError for bad data / config.
TrainerResult RunTraining(const TrainOptions& options, const TrainerControls& controls);

}  // namespace rrr
