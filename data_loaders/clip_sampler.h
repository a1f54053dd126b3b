// data_loaders/clip_sampler: training clips and dynamic batches.
//
// The causal model trains on ordered clips, so a clip is 4..32 frames of one sequence in temporal
// order: frames s, s + k, s + 2k, ... with the stride k drawn from `strides`. Clips of an epoch
// tile each sequence from a random offset; an optional overlap criterion (consecutive views'
// optical axes within max_view_angle_degrees and centres within max_baseline) cuts a clip where
// the camera jumps, and drops it if fewer than min_views remain. With reverse_probability > 0 a
// clip is played backwards with that chance: a camera path run in reverse is a camera path too,
// and it keeps a causal model from reading the motion's direction off the frame order alone. With
// far_anchor_probability > 0 a clip can start with a frame far from the rest, as a stream's context
// starts with its segment's anchor. Clips are then shuffled,
// sharded by rank (clip i goes to rank i % world_size; every rank gets the same count, so steps stay in lockstep) and
// packed into dynamic batches: consecutive clips while the total number of frames stays within frames_per_batch.
// Everything is a deterministic function of (seed, epoch). Only the FrameRecords are used (poses, names); no pixels are
// read.
#pragma once

#include <cstdint>
#include <vector>

#include "data_loaders/sequence.h"
#include "rrr/core/options.h"

namespace rrr {

struct ClipSamplerOptions {
  int min_views = 4;                     // fewest frames in a clip
  int max_views = 32;                    // most frames in a clip
  std::vector<int> strides = {1, 2, 3};  // temporal strides, one drawn per clip
  double max_view_angle_degrees = 0.0;   // overlap criterion on consecutive views (0 = off)
  double max_baseline = 0.0;             // overlap criterion: largest centre distance (0 = off)
  int frames_per_batch = 64;             // dynamic-batch frame budget (>= max_views)
  double reverse_probability = 0.0;      // chance that a clip is played backwards (time reversal)
  // Stream-shaped clips: with this chance a clip gets a far first frame, 1..far_anchor_max_gap frames
  // before its first one in clip order (after it in time when reversed), and loses its last frame
  // if that makes it longer than max_views; the overlap criterion does not apply to it.
  double far_anchor_probability = 0.0;
  int far_anchor_max_gap = 0;
  int64_t seed = 0;
  int rank = 0;        // this process's rank
  int world_size = 1;  // number of ranks

  void Visit(OptionVisitor& v);
  void Check() const;  // InputError naming the field
};

struct ClipRef {
  std::size_t sequence = 0;         // index into the sampler's sequences
  std::vector<std::size_t> frames;  // frame indices in clip order: increasing, or decreasing when reversed
};

using ClipBatch = std::vector<ClipRef>;

class ClipSampler {
 public:
  ClipSampler(std::vector<SequencePtr> sequences, const ClipSamplerOptions& options);

  // This rank's clips of `epoch`, shuffled.
  std::vector<ClipRef> Clips(int64_t epoch) const;
  // This rank's clips of `epoch` packed into batches under the frame budget.
  std::vector<ClipBatch> Batches(int64_t epoch) const;

  const std::vector<SequencePtr>& sequences() const { return sequences_; }
  const ClipSamplerOptions& options() const { return options_; }

 private:
  bool Overlaps(const FrameRecord& a, const FrameRecord& b) const;
  std::vector<SequencePtr> sequences_;
  ClipSamplerOptions options_;
};

// Clips of several datasets in weighted shares: the training mixture. Each component is a
// ClipSampler over one dataset's sequences (its own seed, the same rank and world size). Epoch e
// of the mixture takes n_c clips from component c, where n_c = max(1, round(N * w_c / sum w)) and N
// is the components' total epoch-0 clip count; component c's clips are read as one stream over
// its own epochs (0, 1, ...), so epoch e holds its stream positions [e n_c, (e + 1) n_c). The
// clips are then shuffled by (seed, e). Sequence indices in the returned clips address
// sequences(), the components' sequences concatenated in order. With one component, the mixture
// is that sampler, unchanged. Every rank gets the same count, as with ClipSampler.
class MixtureClipSampler {
 public:
  MixtureClipSampler(std::vector<ClipSampler> components, std::vector<double> weights, int64_t seed);

  std::vector<ClipRef> Clips(int64_t epoch) const;
  const std::vector<SequencePtr>& sequences() const { return sequences_; }
  // The component whose sequences hold global sequence index `sequence`.
  std::size_t ComponentOf(std::size_t sequence) const;
  std::size_t num_components() const { return components_.size(); }
  int64_t clips_per_epoch(std::size_t component) const { return per_epoch_[component]; }

 private:
  // Clip count of component c's epoch k (computed once; generating an epoch is cheap but not free).
  int64_t EpochSize(std::size_t c, int64_t k) const;

  std::vector<ClipSampler> components_;
  std::vector<SequencePtr> sequences_;
  std::vector<std::size_t> offsets_;  // first global sequence index of each component
  std::vector<int64_t> per_epoch_;    // n_c
  int64_t seed_ = 0;
  mutable std::vector<std::vector<int64_t>> epoch_sizes_;
};

}  // namespace rrr
