// rrr/stream/stream_simulator: replays a ground-truth trajectory as a stream of noisy pair edges
// and synthetic frame tokens through the real StreamBackend, so thresholds can be tuned and the
// back-end proven without a GPU (`rrr simulate-stream`).
//
// Noise model (docs/streaming.md, "Simulator"): for frames i, j let s be the median step length,
// v_ij = |c_i - c_j| / (view_scale_steps * s) + angle_ij / view_scale_deg the "view distance".
//  * Clean edge: the true cam_j_from_cam_i with a rotation error of sigma_R = rotation_noise_deg *
//    g degrees per axis and a translation error of sigma_T = translation_noise * (|t_ij| + s) * g per axis,
//    g = 1 + min(v, max_noise_growth). Logits l = logit_near - (logit_near - logit_far) * min(1, v) + N(0,
//    logit_noise), drawn separately for rotation and translation.
//  * Corrupted edge (probability corrupt_fraction): its rotation, its translation or both (1/3 each)
//    are replaced by a wrong value (rotation error 5..corrupt_rotation_deg degrees; translation off by
//    0.5..2 x (|t_ij| + s)), and the corrupted component's logit is logit_corrupt + N(0, logit_noise).
//  * Distractor frames: before each real frame, with probability distractor_fraction, a burst of
//    1..max_distractor_burst off-scene frames is inserted: random token, random edges with logits
//    logit_distractor + N(0, logit_noise).
//  * Tokens: random Fourier features (token_dim) of the pose, [c / (token_scale_steps * s),
//    vec(R) / (sqrt(2) * token_scale_deg in radians)], so the cosine between two frames' tokens is about
//    exp(-|du|^2 / 2): novelty follows the motion, and revisited places look familiar.
//  * Segment scale: after each reset, the "network" continues at a new scale exp(N(0, scale_jitter));
//    the bridge replay's edges are handed to StreamBackend::CompleteReset, which recovers it.
// Every edge is a deterministic function of (seed, i, j), so chaining and the back-end see the same
// draws when they use the same pair.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rrr/core/options.h"
#include "rrr/geometry/trajectory.h"
#include "rrr/stream/stream_options.h"

namespace rrr {

struct SimulatorOptions {
  int64_t seed = 1;
  double rotation_noise_deg = 0.1;     // clean-edge rotation sigma per axis at v = 0 (degrees)
  double translation_noise = 0.02;     // clean-edge translation sigma per axis, relative to |t_ij| + s
  double corrupt_fraction = 0.1;       // share of corrupted edges
  double corrupt_rotation_deg = 30.0;  // largest rotation error of a corrupted edge (degrees)
  double distractor_fraction = 0.03;   // chance of an off-scene burst before a real frame
  int max_distractor_burst = 2;        // longest burst of off-scene frames
  double max_noise_growth = 2.0;       // noise grows as 1 + min(v, this): far edges at most 3x noisier
  double logit_near = 3.0;             // logit of an edge at view distance 0
  double logit_far = 0.0;              // logit of an edge at view distance >= 1
  double logit_noise = 0.3;            // sigma of the logit noise
  double logit_corrupt = -1.5;         // mean logit of a corrupted component
  double logit_distractor = -4.0;      // mean logit of an edge into an off-scene frame
  double view_scale_steps = 30.0;      // view distance 1 = this many median steps of translation ...
  double view_scale_deg = 30.0;        // ... or this many degrees of rotation
  int token_dim = 256;                 // synthetic token length
  double token_scale_steps = 40.0;     // token distance 1 = this many median steps ...
  double token_scale_deg = 45.0;       // ... or this many degrees
  double scale_jitter = 0.05;          // sigma of the log scale of each new segment
  void Visit(OptionVisitor& v);
  void Check() const;
};

struct MemorySample {
  int64_t frame = 0;
  std::size_t backend_bytes = 0;   // StreamBackend::MemoryBytes()
  std::size_t resident_bytes = 0;  // the process's resident set (Linux /proc/self/statm; 0 elsewhere)
};

struct SimulationResult {
  Trajectory ground_truth;  // the replayed poses (timestamps from the input)
  Trajectory estimate;      // accepted real frames: the back-end's poses
  Trajectory chain;         // naive chaining of consecutive real-frame edges
  int64_t real_frames = 0, accepted_real = 0, distractors = 0, rejected_distractors = 0;
  int64_t keyframe_admissions = 0, final_bank_size = 0, resets = 0, stream_frames = 0;
  int peak_context = 0;
  std::vector<MemorySample> memory;  // every memory_sample_every stream frames
  double seconds = 0.0;              // wall time of the back-end calls
};

// Replays `ground_truth` (at least 2 poses). memory_sample_every <= 0 records no samples.
SimulationResult SimulateStream(const Trajectory& ground_truth, const StreamOptions& stream,
                                const SimulatorOptions& simulator, int64_t memory_sample_every = 0);

}  // namespace rrr
