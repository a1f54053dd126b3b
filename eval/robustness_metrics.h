// eval/robustness_metrics: the distractor-robustness protocol of the R^3 paper (appendix
// "Robustness Details"; docs/eval_metrics.md section 4): a seeded interleaving of distractor
// frames into a clean stream, and the success rate / balanced filtering score of a run.
//
// Sampler (deterministic per seed, independent of the C++ standard library: a SplitMix64
// generator with unbiased bounded draws by rejection):
//  1. clean frames: num_clean distinct indices drawn uniformly from [0, clean_pool_size) by a
//     partial Fisher-Yates shuffle, then sorted, so clean frames keep their original order;
//  2. distractors: num_distractors distinct indices drawn the same way from
//     [0, distractor_pool_size) (the pool of frames of *other* scenes), kept in draw order;
//  3. interleaving: the first `calibration_prefix` stream positions (4) are clean frames; of
//     the remaining num_clean - prefix + num_distractors positions, num_distractors are
//     chosen uniformly (partial Fisher-Yates over the positions) for the distractors, which
//     fill them in draw order; the clean frames fill the rest in their sorted order.
// Draw order: clean indices, then distractor indices, then positions, all from one
// generator seeded with `seed`. Trial t of a setting uses seed = base_seed + t.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rrr {

struct DistractorSamplerOptions {
  int num_clean = 30;          // N_c (RobustNeRF 30, ETH3D 14)
  int num_distractors = 10;    // N_n (RobustNeRF 10/30/50, ETH3D 5/14/30)
  int calibration_prefix = 4;  // first frames always clean (frame 0 + the outlier gate's N_cal 3)
  uint64_t seed = 0;
  void Check() const;  // InputError naming the field
};

struct StreamFrame {
  bool is_distractor = false;
  int index = 0;  // into the clean pool or the distractor pool
};

// The interleaved stream of one trial. InputError when a pool is smaller than the number of
// frames to draw from it or the prefix exceeds num_clean.
std::vector<StreamFrame> SampleDistractorStream(int clean_pool_size, int distractor_pool_size,
                                                const DistractorSamplerOptions& options);

struct FilteringScore {
  int num_clean = 0, num_distractors = 0;
  int clean_accepted = 0, distractors_rejected = 0;
  double success_rate = 0.0;  // SR = distractors rejected / distractors
  double clean_accept = 0.0;  // clean accepted / clean
  double bfs = 0.0;           // 0.5 SR + 0.5 clean_accept
};

// Scores one run: is_distractor[i] and accepted[i] per stream frame (all frames, the
// calibration prefix included). InputError on a length mismatch or a class with no frames.
FilteringScore ScoreFiltering(const std::vector<bool>& is_distractor, const std::vector<bool>& accepted);

// Mean of success_rate, clean_accept and bfs over trials (counts are summed).
FilteringScore AverageFilteringScores(const std::vector<FilteringScore>& trials);

}  // namespace rrr
