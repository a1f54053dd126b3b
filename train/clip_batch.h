// train/clip_batch: clips of the data layer -> the tensors one network forward trains or is
// evaluated on (images, ground-truth depth and validity, cameras). Shared by the trainer and by
// `rrr eval-pairs`, so both see exactly the same preprocessing.
#pragma once

#include <cstdint>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include <torch/types.h>

#include "data_loaders/clip_sampler.h"
#include "data_loaders/clip_shape.h"
#include "data_loaders/view_preprocess.h"
#include "train/pose_targets.h"

namespace rrr {

struct ClipTensors {
  torch::Tensor images;  // (B, S, 3, H, W) ImageNet-normalised
  torch::Tensor depth;   // (B, S, H, W) ground truth, 0 where none
  torch::Tensor mask;    // (B, S, H, W) bool: valid, positive and finite depth
  std::vector<ClipCameras> cameras;
};

// Preprocessed views kept by (sequence, frame) for datasets that fit in memory: a synthetic frame
// costs more to render than its share of a tiny model's training step. Not thread-safe.
class ViewCache {
 public:
  const NetworkView& Get(const Sequence& sequence, std::size_t sequence_index, std::size_t frame,
                         const ViewPreprocessOptions& preprocess);
  std::size_t size() const { return views_.size(); }

 private:
  // (sequence, frame, target width, target height)
  std::map<std::tuple<std::size_t, std::size_t, int, int>, NetworkView> views_;
};

// How the views of a batch are brought to its shape.
enum class ClipResize {
  kOfficialRule,  // the official R^3 rule at long side max(W, H); a view of another size is an error
  kCoverCrop,     // resized to cover W x H and centre-cropped to it (any native shape)
};

// Loads the first `views` frames of each clip (frames of sequences[ref.sequence]) and preprocesses
// them to `shape` by `resize`. InputError naming the frame when a frame preprocesses to another size
// (kOfficialRule), or when a clip's first frame has no pose (every target is relative to it).
// With a cache, views are preprocessed once and reused.
ClipTensors LoadClipTensors(const std::vector<SequencePtr>& sequences, const std::vector<ClipRef>& clips, int views,
                            const ViewShape& shape, ClipResize resize, ViewCache* cache = nullptr);
// The official rule to width x height.
ClipTensors LoadClipTensors(const std::vector<SequencePtr>& sequences, const std::vector<ClipRef>& clips, int views,
                            int width, int height, ViewCache* cache = nullptr);

}  // namespace rrr
