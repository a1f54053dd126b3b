// data_loaders/clip_prefetcher: loads and preprocesses the batches of a ClipSampler epoch on
// worker threads ahead of the consumer.
//
// Batches come out in the sampler's order whatever the number of threads, and each view's
// augmentation is drawn from a generator seeded by (seed, epoch, batch, clip, view), so the
// output does not depend on thread scheduling. `threads` = 0 loads synchronously in Next().
// At most `queue_depth` batches are held ahead of the consumer (bounded memory).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "data_loaders/clip_sampler.h"
#include "data_loaders/view_preprocess.h"

namespace rrr {

struct LoadedClip {
  std::size_t sequence = 0;
  std::vector<std::size_t> frames;
  std::vector<NetworkView> views;
  double scene_scale = 1.0;  // NormalizeClipScene's factor (when normalize_scene)
};
using LoadedBatch = std::vector<LoadedClip>;

struct ClipPrefetcherOptions {
  int threads = 2;              // worker threads (0 = load in Next())
  int queue_depth = 4;          // batches held ahead of the consumer
  bool normalize_scene = true;  // apply NormalizeClipScene to clips with poses
  ViewPreprocessOptions preprocess;
};

class ClipPrefetcher {
 public:
  ClipPrefetcher(const ClipSampler& sampler, int64_t epoch, const ClipPrefetcherOptions& options);
  ~ClipPrefetcher();
  ClipPrefetcher(const ClipPrefetcher&) = delete;
  ClipPrefetcher& operator=(const ClipPrefetcher&) = delete;

  std::size_t num_batches() const { return batches_.size(); }
  // The next batch in order; false after the last. Rethrows a loading error (naming the file).
  bool Next(LoadedBatch* batch);

 private:
  LoadedBatch Load(std::size_t index) const;
  void Work();

  const ClipSampler& sampler_;
  int64_t epoch_;
  ClipPrefetcherOptions options_;
  std::vector<ClipBatch> batches_;
  std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::size_t next_to_load_ = 0, next_to_return_ = 0;
  std::map<std::size_t, LoadedBatch> done_;
  std::map<std::size_t, std::exception_ptr> errors_;
  bool stop_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace rrr
