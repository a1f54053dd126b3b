// train/clip_batch: see clip_batch.h.
#include "train/clip_batch.h"

#include <string>

#include <torch/torch.h>

#include "rrr/core/error.h"

namespace rrr {

const NetworkView& ViewCache::Get(const Sequence& sequence, std::size_t sequence_index, std::size_t frame,
                                  const ViewPreprocessOptions& preprocess) {
  const auto key = std::make_tuple(sequence_index, frame, preprocess.target_width, preprocess.target_height);
  auto it = views_.find(key);
  if (it == views_.end()) it = views_.emplace(key, PreprocessView(sequence.LoadFrame(frame), preprocess)).first;
  return it->second;
}

ClipTensors LoadClipTensors(const std::vector<SequencePtr>& sequences, const std::vector<ClipRef>& clips, int views,
                            int width, int height, ViewCache* cache) {
  return LoadClipTensors(sequences, clips, views, ViewShape{width, height}, ClipResize::kOfficialRule, cache);
}

ClipTensors LoadClipTensors(const std::vector<SequencePtr>& sequences, const std::vector<ClipRef>& clips, int views,
                            const ViewShape& shape, ClipResize resize, ViewCache* cache) {
  RRR_CHECK(!clips.empty() && views >= 1) << clips.size() << " clips of " << views << " views";
  const int width = shape.width, height = shape.height;
  ViewPreprocessOptions preprocess;
  preprocess.resize = "r3";
  preprocess.long_side = std::max(width, height);
  preprocess.patch = 14;
  if (resize == ClipResize::kCoverCrop) {
    preprocess.target_width = width;
    preprocess.target_height = height;
  }
  const int64_t B = static_cast<int64_t>(clips.size()), S = views, H = height, W = width;
  ClipTensors batch;
  batch.images = torch::empty({B, S, 3, H, W});
  batch.depth = torch::zeros({B, S, H, W});
  batch.mask = torch::zeros({B, S, H, W}, torch::kBool);
  for (int64_t b = 0; b < B; ++b) {
    const ClipRef& ref = clips[static_cast<std::size_t>(b)];
    RRR_CHECK(ref.sequence < sequences.size() && static_cast<int64_t>(ref.frames.size()) >= S)
        << "clip " << b << " has " << ref.frames.size() << " frames, " << S << " needed";
    const Sequence& sequence = *sequences[ref.sequence];
    ClipCameras cameras;
    cameras.image_height = height;
    cameras.image_width = width;
    for (int64_t s = 0; s < S; ++s) {
      const std::size_t index = ref.frames[static_cast<std::size_t>(s)];
      NetworkView uncached;
      if (cache == nullptr) uncached = PreprocessView(sequence.LoadFrame(index), preprocess);
      const NetworkView& view = cache != nullptr ? cache->Get(sequence, ref.sequence, index, preprocess) : uncached;
      if (view.width != W || view.height != H) {
        throw InputError(sequence.name() + "/frame " + std::to_string(index), "image size",
                         "preprocesses to " + std::to_string(view.width) + "x" + std::to_string(view.height),
                         "the network input size " + std::to_string(W) + "x" + std::to_string(H) +
                             " (same aspect ratio as the images)");
      }
      batch.images[b][s].copy_(torch::from_blob(const_cast<float*>(view.image.data()), {3, H, W}, torch::kFloat32));
      if (!view.depth.empty()) {
        const cv::Mat depth = view.depth.isContinuous() ? view.depth : view.depth.clone();
        const cv::Mat valid = view.valid_mask.isContinuous() ? view.valid_mask : view.valid_mask.clone();
        batch.depth[b][s].copy_(torch::from_blob(depth.data, {H, W}, torch::kFloat32));
        batch.mask[b][s].copy_(torch::from_blob(valid.data, {H, W}, torch::kUInt8).gt(0));
      }
      cameras.world_from_cam.push_back(view.world_from_cam);
      cameras.has_pose.push_back(view.has_pose);
      cameras.intrinsics.push_back(view.intrinsics);
    }
    if (!cameras.has_pose[0]) {
      throw InputError(sequence.name(), "frame " + std::to_string(ref.frames[0]), "has no ground-truth pose",
                       "clips whose first frame has a pose");
    }
    batch.cameras.push_back(std::move(cameras));
  }
  batch.mask = batch.mask.logical_and(batch.depth.gt(0)).logical_and(batch.depth.isfinite());
  return batch;
}

}  // namespace rrr
