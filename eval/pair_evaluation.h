// eval/pair_evaluation: `rrr eval-pairs` -- the pairwise relative-pose accuracy of an R^3
// checkpoint (eval/pair_metrics.h) on clips of a dataset or of procedural synthetic scenes.
//
// Clips: from each evaluated sequence, `clips_per_sequence` clips of `views` frames at a fixed
// temporal `stride`, starting at evenly spaced offsets (first clip at frame 0). Every clip is one
// whole-clip forward in the frame-causal mode, preprocessed as in training (train/clip_batch.h),
// and every causal ordered pair i < j (edge i -> j, T = w2c_j c2w_i; docs/training.md) is scored:
// the predicted quaternion (normalised) and translation against the ground-truth edge, with the
// rotation / translation confidences softplus(logit) of the head.
//
// Synthetic scenes (`synthetic_seed` >= 0): sequence k is the scene of seed synthetic_seed + k
// rendered at the input size, so a seed names a deterministic test set. `rrr train`'s synthetic
// config trains on seeds 0 .. scenes-1; held-out checks use seeds far from that range (1000+).
//
// `reverse` plays every clip backwards (the same frames, last first). The synthetic cameras all
// circle their room in one direction, so a model that learnt that direction instead of reading
// the images does well forwards and worse than the identity predictor backwards.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "data_loaders/dataset.h"
#include "eval/pair_metrics.h"

namespace rrr {

struct PairEvaluationOptions {
  std::string checkpoint;    // R^3 safetensors (rrr export / rrr train output or official)
  std::string model_config;  // empty: the config stored in the checkpoint, else R^3-Large
  DatasetOptions dataset;    // used when synthetic_seed < 0
  int64_t synthetic_seed = -1;
  int synthetic_frames = 0;                   // frames rendered per synthetic scene; 0: one clip's span, at least 24
  std::vector<std::string> synthetic_params;  // more synthetic-dataset params, key=value ("reverse=1")
  int sequences = 8;                          // sequences evaluated (the first N; 0 = all of the dataset)
  int clips_per_sequence = 2;
  int views = 8;         // frames per clip
  int stride = 2;        // frame step inside a clip
  bool reverse = false;  // play each clip backwards (last frame first)
  int image_width = 0;   // network input; 0 = the checkpoint's training size, else 518x392
  int image_height = 0;
  std::string device = "cpu";
  void Check() const;  // InputError naming the option
};

struct PairEvaluationResult {
  PairAccuracy accuracy;
  std::vector<PairErrorRecord> pairs;
  int64_t sequences = 0, clips = 0;
  int image_width = 0, image_height = 0;
  bool reversed = false;  // the clips were played backwards (options.reverse)
  double seconds = 0.0;
};

PairEvaluationResult EvaluatePairs(const PairEvaluationOptions& options);

// The accuracy as JSON (keys as the PairAccuracy fields, NaN as null) plus the run's counts and
// whether the clips were reversed.
std::string PairEvaluationJson(const PairEvaluationResult& result);

}  // namespace rrr
