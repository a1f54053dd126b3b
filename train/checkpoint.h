// train/checkpoint: training checkpoints that resume the same run exactly.
//
// A checkpoint holds everything the next step depends on: the model's parameters and buffers, the
// optimiser state (AdamW moments and step counts, by position in its parameter list), the number
// of optimiser steps done (from which the learning-rate schedule and the view-count curriculum
// follow), LibTorch's CPU random-number generator, the clip sampler's state (an opaque string the data layer writes and
// reads) and the run's resolved options. Files are `ckpt_<step, 8 digits>.pt` (LibTorch's archive format) written
// through AtomicFileWriter (temporary file, fsync, rename); only after that rename is the `latest`
// pointer file replaced, also atomically, so a process killed mid-write leaves the last good
// checkpoint in place. The newest keep_last checkpoints are kept.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <torch/nn/module.h>
#include <torch/optim/adamw.h>

#include "rrr/core/options.h"

namespace rrr {

struct CheckpointOptions {
  int64_t every = 1000;  // write a checkpoint every this many optimiser steps (and at the end)
  int keep_last = 3;     // keep the newest K checkpoints, delete older ones
  bool resume = true;    // continue from <out>/checkpoints/latest when it exists

  void Visit(OptionVisitor& v) {
    v.Field("every", every, "optimiser steps between checkpoints");
    v.Field("keep_last", keep_last, "number of checkpoints kept");
    v.Field("resume", resume, "resume from the newest checkpoint in the output folder");
  }
  void Check() const;
};

// What a checkpoint stores besides the model and the optimiser.
struct TrainingState {
  int64_t step = 0;           // optimiser steps completed
  std::string sampler_state;  // the clip sampler's serialised state
  std::string options_yaml;   // resolved options of the run (for the record and for export)
};

class CheckpointManager {
 public:
  CheckpointManager(std::string directory, int keep_last);

  // Writes the checkpoint of `state.step` and returns its path; then prunes to keep_last.
  std::string Save(torch::nn::Module& model, torch::optim::AdamW& optimizer, const TrainingState& state) const;
  // The newest complete checkpoint ("" when there is none).
  std::string Latest() const;
  // Complete checkpoints in the folder, oldest first.
  std::vector<std::string> List() const;
  const std::string& directory() const { return directory_; }

 private:
  std::string directory_;
  int keep_last_;
};

// Restores model, optimiser (when given) and the CPU generator from `path` and returns the state.
// InputError naming the file when it is missing, torn, or made for a different model.
TrainingState LoadCheckpoint(const std::string& path, torch::nn::Module& model, torch::optim::AdamW* optimizer);

// Reads only the state (step, sampler, options) of a checkpoint.
TrainingState ReadCheckpointState(const std::string& path);

}  // namespace rrr
