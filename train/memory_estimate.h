// train/memory_estimate: how much memory one rank of a training config needs, before renting a GPU
// (`rrr train --config FILE --dry-run`).
//
// Per rank: the process's runtime (measured: the resident memory of this process before anything is
// built), the parameters (fp32), the trainable parameters' gradients (fp32) and AdamW's two moments
// (fp32), the depth teacher's parameters when a dataset uses it, the input batch tensors, and the
// activations of the largest micro-batch the config can produce. Tensor sizes are counted, not
// guessed: the activations are measured by running the configured network's training forward and
// backward (same trainable set, precision, gradient checkpointing and attention kernel, on the CPU,
// the gradients already allocated as after the first step) at the run's largest input shape on four
// small probe micro-batches (one clip of 1, 2 and 3 views, two clips of one view) while LibTorch's
// CPU allocator reports every allocation; the peak live bytes are fitted by a V + c (V = B S views
// in B clips of S views), with the depth head on one frame per pass so that a is what every view
// keeps; the head's per-pass transients (8 frames per pass) come from one more probe of three views
// in one pass and count for min(V, 8) views. The attention probabilities the math kernel keeps for
// the backward pass grow faster than V in long clips: B Q(S) elements (per clip: every local block
// S H N^2, every frame-causal global block H N^2 S (S + 1) / 2; with gradient checkpointing only the
// recomputed block's, the largest; none with the fused kernel) at q bytes each, q fitted within
// [0, the element size softmax produces under the run's precision], or that size with gradient
// checkpointing (the probes' few views peak in the depth head, long clips in the recomputed block).
// The probes are as wide as the run, so only the view count is extrapolated; the linear part is never
// below a probe's peak. Checked against direct measurements (tests/train/trainer_test; R^3-Large by
// hand, docs/training.md).
// The teacher's no-gradient forward is fitted the same way (its peak of transient tensors). The
// largest micro-batch is the maximum over the view counts in [views_min, max views] of the packed
// batch (floor(views_per_batch / v) clips, or the rank's share of clips_per_batch clips) at the
// largest input shape (fixed: image_width x image_height; buckets: the bucket with the most pixels;
// native: long_side x long_side). Not included: CUDA's context and kernels' workspaces, allocator
// fragmentation, the view cache (data.cache_views), the data loader's buffers.
#pragma once

#include <cstdint>
#include <string>

#include "data_loaders/clip_shape.h"
#include "train/train_options.h"

namespace rrr {

struct TrainingMemoryEstimate {
  int64_t total_parameters = 0, trainable_parameters = 0, teacher_parameters = 0;
  // Bytes per rank.
  double runtime = 0, parameters = 0, gradients = 0, optimizer = 0, teacher = 0, batch = 0, activations = 0,
         teacher_activations = 0;
  double total() const {
    return runtime + parameters + gradients + optimizer + teacher + batch + activations + teacher_activations;
  }
  // The micro-batch the activations are for.
  int64_t clips = 0, views = 0;
  ViewShape shape;
  std::string attention_kernel;  // math or fused (this build's)
};

TrainingMemoryEstimate EstimateTrainingMemory(const TrainOptions& options);

// The activation bytes the estimate models, measured directly: one training forward and backward of
// the configured network on `clips` clips of `views` views of `shape` on the CPU (for checking the
// fit; R^3-Large at a real size needs tens of GB).
double MeasureTrainingActivations(const TrainOptions& options, int64_t clips, int64_t views, const ViewShape& shape);

// The estimate as the lines `rrr train --dry-run` prints.
std::string FormatMemoryEstimate(const TrainingMemoryEstimate& estimate, const TrainOptions& options);

}  // namespace rrr
