// data_loaders/clip_prefetcher: ordered, bounded, multi-threaded batch loading.
#include "data_loaders/clip_prefetcher.h"

#include "rrr/core/error.h"

namespace rrr {

ClipPrefetcher::ClipPrefetcher(const ClipSampler& sampler, int64_t epoch, const ClipPrefetcherOptions& options)
    : sampler_(sampler), epoch_(epoch), options_(options), batches_(sampler.Batches(epoch)) {
  options_.preprocess.Check();
  RRR_CHECK(options_.threads >= 0 && options_.queue_depth >= 1) << "bad prefetcher options";
  for (int i = 0; i < options_.threads; ++i) workers_.emplace_back([this] { Work(); });
}

ClipPrefetcher::~ClipPrefetcher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  space_.notify_all();
  for (std::thread& t : workers_) t.join();
}

LoadedBatch ClipPrefetcher::Load(std::size_t index) const {
  LoadedBatch batch;
  const ClipBatch& refs = batches_[index];
  for (std::size_t c = 0; c < refs.size(); ++c) {
    const SequencePtr& seq = sampler_.sequences()[refs[c].sequence];
    LoadedClip clip;
    clip.sequence = refs[c].sequence;
    clip.frames = refs[c].frames;
    bool all_posed = true;
    for (std::size_t v = 0; v < refs[c].frames.size(); ++v) {
      std::mt19937_64 rng(static_cast<uint64_t>(sampler_.options().seed) ^ (static_cast<uint64_t>(epoch_) << 40) ^
                          (static_cast<uint64_t>(index) << 20) ^ (c << 8) ^ v);
      const Frame frame = seq->LoadFrame(refs[c].frames[v]);
      clip.views.push_back(PreprocessView(frame, options_.preprocess, &rng));
      all_posed = all_posed && frame.has_pose;
    }
    if (options_.normalize_scene && all_posed) clip.scene_scale = NormalizeClipScene(clip.views);
    batch.push_back(std::move(clip));
  }
  return batch;
}

void ClipPrefetcher::Work() {
  for (;;) {
    std::size_t index;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      space_.wait(lock, [&] {
        return stop_ || next_to_load_ >= batches_.size() ||
               next_to_load_ < next_to_return_ + static_cast<std::size_t>(options_.queue_depth);
      });
      if (stop_ || next_to_load_ >= batches_.size()) return;
      index = next_to_load_++;
    }
    LoadedBatch batch;
    std::exception_ptr error;
    try {
      batch = Load(index);
    } catch (...) {
      error = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (error) {
        errors_[index] = error;
      } else {
        done_[index] = std::move(batch);
      }
    }
    ready_.notify_all();
  }
}

bool ClipPrefetcher::Next(LoadedBatch* batch) {
  if (next_to_return_ >= batches_.size()) return false;
  if (workers_.empty()) {
    *batch = Load(next_to_return_++);
    return true;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  ready_.wait(lock, [&] { return done_.count(next_to_return_) || errors_.count(next_to_return_); });
  const std::size_t index = next_to_return_++;
  space_.notify_all();
  if (errors_.count(index)) std::rethrow_exception(errors_[index]);
  *batch = std::move(done_[index]);
  done_.erase(index);
  return true;
}

}  // namespace rrr
