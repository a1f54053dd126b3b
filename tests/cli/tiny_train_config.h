// tests/cli/tiny_train_config: the training config of the CLI tests -- the tiny R^3 model on two
// small synthetic scenes, three views per clip, a constant learning rate, a metrics line per step.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace rrr::testing {

// Writes DIR/train.yaml for a run of `steps` optimiser steps with a checkpoint every
// `checkpoint_every`; `extra` is appended as is (more YAML keys). Returns its path.
inline std::string WriteTinyTrainConfig(const std::filesystem::path& dir, int64_t steps, int64_t checkpoint_every,
                                        const std::string& extra = "") {
  const std::string source = std::filesystem::path(RRR_TEST_DATA_DIR).parent_path().parent_path().string();
  const std::filesystem::path path = dir / "train.yaml";
  std::ofstream(path) << "stage: 2\nsteps: " << steps << "\nseed: 1\n"
                      << "model:\n  config: " << source << "/configs/model/r3_tiny.yaml\n"
                      << "  trainable: ['^backbone\\.', '^head\\.', '^cam_dec\\.']\n"
                      << "data:\n  dataset:\n    name: synthetic\n    params: [\"scenes=2\", \"frames=10\", "
                         "\"width=56\", \"height=42\"]\n"
                      << "  clips_per_batch: 1\n  views_min: 3\n  views_max: 3\n  views_max_late: 3\n"
                      << "  image_width: 56\n  image_height: 42\n  cache_views: true\n"
                      << "optimizer:\n  schedule:\n    kind: constant\n    base_lr: 1.0e-3\n    total_steps: " << steps
                      << "\n"
                      << "checkpoint:\n  every: " << checkpoint_every << "\n"
                      << "log:\n  every: 1\n  progress: false\n"
                      << extra;
  return path.string();
}

}  // namespace rrr::testing
