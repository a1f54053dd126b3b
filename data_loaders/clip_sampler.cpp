// data_loaders/clip_sampler: deterministic ordered clips, rank sharding and dynamic batches.
#include "data_loaders/clip_sampler.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "rrr/core/error.h"

namespace rrr {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Platform-independent integers from mt19937_64 (the std:: distributions are implementation-defined).
class Random {
 public:
  explicit Random(uint64_t seed) : engine_(seed) {}
  // Uniform in [0, n).
  uint64_t Below(uint64_t n) { return n <= 1 ? 0 : engine_() % n; }
  template <typename T>
  void Shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[Below(i)]);
  }

 private:
  std::mt19937_64 engine_;
};

// True with probability p; draws nothing when p is 0.
bool Chance(Random& rng, double p) {
  return p > 0 && static_cast<double>(rng.Below(1ull << 30)) < p * static_cast<double>(1ull << 30);
}

}  // namespace

void ClipSamplerOptions::Visit(OptionVisitor& v) {
  v.Field("min_views", min_views, "fewest frames per clip");
  v.Field("max_views", max_views, "most frames per clip");
  v.Field("strides", strides, "temporal strides; one is drawn per clip");
  v.Field("max_view_angle_degrees", max_view_angle_degrees,
          "overlap criterion: largest angle between consecutive optical axes (0 = off)");
  v.Field("max_baseline", max_baseline, "overlap criterion: largest distance between consecutive centres (0 = off)");
  v.Field("frames_per_batch", frames_per_batch, "dynamic-batch budget of frames");
  v.Field("reverse_probability", reverse_probability, "chance that a clip is played backwards");
  v.Field("far_anchor_probability", far_anchor_probability,
          "chance that a clip starts with a far first frame (stream-shaped clips)");
  v.Field("far_anchor_max_gap", far_anchor_max_gap, "largest gap in frames between a far first frame and the clip");
  v.Field("seed", seed, "sampling seed");
  v.Field("rank", rank, "this process's rank");
  v.Field("world_size", world_size, "number of ranks");
}

void ClipSamplerOptions::Check() const {
  RequireOption(min_views >= 1, "min_views", "must be positive", ">= 1");
  RequireOption(max_views >= min_views, "max_views", "is below min_views", ">= min_views");
  RequireOption(!strides.empty(), "strides", "is empty", "at least one stride");
  for (int s : strides) RequireOption(s >= 1, "strides", "has a stride below 1", "strides >= 1");
  RequireOption(max_view_angle_degrees >= 0 && max_view_angle_degrees <= 180, "max_view_angle_degrees", "out of range",
                "0..180");
  RequireOption(max_baseline >= 0, "max_baseline", "is negative", ">= 0");
  RequireOption(frames_per_batch >= max_views, "frames_per_batch", "is below max_views", ">= max_views");
  RequireOption(reverse_probability >= 0 && reverse_probability <= 1, "reverse_probability", "out of range",
                "in [0, 1]");
  RequireOption(far_anchor_probability >= 0 && far_anchor_probability <= 1, "far_anchor_probability", "out of range",
                "in [0, 1]");
  RequireOption(far_anchor_probability == 0 || far_anchor_max_gap >= 1, "far_anchor_max_gap",
                "must be at least 1 when far_anchor_probability > 0", ">= 1");
  RequireOption(world_size >= 1, "world_size", "must be positive", ">= 1");
  RequireOption(rank >= 0 && rank < world_size, "rank", "out of range", "0..world_size-1");
}

ClipSampler::ClipSampler(std::vector<SequencePtr> sequences, const ClipSamplerOptions& options)
    : sequences_(std::move(sequences)), options_(options) {
  options_.Check();
  for (const SequencePtr& s : sequences_) RRR_CHECK(s != nullptr) << "null sequence";
}

bool ClipSampler::Overlaps(const FrameRecord& a, const FrameRecord& b) const {
  if (options_.max_view_angle_degrees <= 0 && options_.max_baseline <= 0) return true;
  if (!a.has_pose || !b.has_pose) return true;  // nothing to judge by
  if (options_.max_view_angle_degrees > 0) {
    const double c = a.world_from_cam.rotation().col(2).dot(b.world_from_cam.rotation().col(2));
    if (std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / kPi > options_.max_view_angle_degrees) return false;
  }
  if (options_.max_baseline > 0 &&
      (a.world_from_cam.translation() - b.world_from_cam.translation()).norm() > options_.max_baseline) {
    return false;
  }
  return true;
}

std::vector<ClipRef> ClipSampler::Clips(int64_t epoch) const {
  Random rng(static_cast<uint64_t>(options_.seed) * 0x9E3779B97F4A7C15ull ^
             static_cast<uint64_t>(epoch) * 0xBF58476D1CE4E5B9ull);
  std::vector<ClipRef> clips;
  for (std::size_t s = 0; s < sequences_.size(); ++s) {
    const std::size_t n = sequences_[s]->size();
    if (n < static_cast<std::size_t>(options_.min_views)) continue;
    std::size_t start = rng.Below(static_cast<uint64_t>(options_.min_views));  // random phase of the tiling
    while (start < n) {
      const int views = options_.min_views + static_cast<int>(rng.Below(options_.max_views - options_.min_views + 1));
      std::size_t stride = static_cast<std::size_t>(options_.strides[rng.Below(options_.strides.size())]);
      // Shrink the stride, then the clip, until it fits in what is left of the sequence.
      while (stride > 1 && start + (views - 1) * stride >= n) --stride;
      ClipRef clip;
      clip.sequence = s;
      for (std::size_t f = start; f < n && clip.frames.size() < static_cast<std::size_t>(views); f += stride) {
        if (!clip.frames.empty() && !Overlaps(sequences_[s]->record(clip.frames.back()), sequences_[s]->record(f))) {
          break;  // camera jump: the clip ends here
        }
        clip.frames.push_back(f);
      }
      const std::size_t used = clip.frames.empty() ? 1 : (clip.frames.back() - start + 1);
      if (clip.frames.size() >= static_cast<std::size_t>(options_.min_views)) {
        // Each chance is drawn only when enabled, so runs without the option sample as before it existed.
        const bool reversed = Chance(rng, options_.reverse_probability);
        if (reversed) std::reverse(clip.frames.begin(), clip.frames.end());
        if (Chance(rng, options_.far_anchor_probability)) {
          const int64_t gap = 1 + static_cast<int64_t>(rng.Below(static_cast<uint64_t>(options_.far_anchor_max_gap)));
          const int64_t first = static_cast<int64_t>(clip.frames.front());
          const int64_t anchor =
              std::clamp<int64_t>(reversed ? first + gap : first - gap, 0, static_cast<int64_t>(n) - 1);
          if (anchor != first) {
            clip.frames.insert(clip.frames.begin(), static_cast<std::size_t>(anchor));
            if (clip.frames.size() > static_cast<std::size_t>(options_.max_views)) clip.frames.pop_back();
          }
        }
        clips.push_back(std::move(clip));
      }
      start += std::max<std::size_t>(used, 1);
    }
  }
  rng.Shuffle(clips);
  // Shard: the same number of clips on every rank.
  const std::size_t per_rank = clips.size() / options_.world_size;
  std::vector<ClipRef> mine;
  for (std::size_t i = 0; i < per_rank; ++i) mine.push_back(std::move(clips[i * options_.world_size + options_.rank]));
  return mine;
}

std::vector<ClipBatch> ClipSampler::Batches(int64_t epoch) const {
  std::vector<ClipBatch> batches;
  ClipBatch current;
  int frames = 0;
  for (ClipRef& clip : Clips(epoch)) {
    const int n = static_cast<int>(clip.frames.size());
    if (!current.empty() && frames + n > options_.frames_per_batch) {
      batches.push_back(std::move(current));
      current.clear();
      frames = 0;
    }
    frames += n;
    current.push_back(std::move(clip));
  }
  if (!current.empty()) batches.push_back(std::move(current));
  return batches;
}

MixtureClipSampler::MixtureClipSampler(std::vector<ClipSampler> components, std::vector<double> weights, int64_t seed)
    : components_(std::move(components)), seed_(seed) {
  RRR_CHECK(!components_.empty() && components_.size() == weights.size())
      << components_.size() << " components, " << weights.size() << " weights";
  double weight_sum = 0.0;
  for (const double w : weights) {
    RRR_CHECK(std::isfinite(w) && w > 0) << "mixture weight " << w;
    weight_sum += w;
  }
  epoch_sizes_.resize(components_.size());
  int64_t total = 0;
  for (std::size_t c = 0; c < components_.size(); ++c) {
    offsets_.push_back(sequences_.size());
    for (const SequencePtr& s : components_[c].sequences()) sequences_.push_back(s);
    RRR_CHECK(EpochSize(c, 0) > 0) << "mixture component " << c << " has no clips";
    total += EpochSize(c, 0);
  }
  for (std::size_t c = 0; c < components_.size(); ++c) {
    per_epoch_.push_back(std::max<int64_t>(1, std::llround(static_cast<double>(total) * weights[c] / weight_sum)));
  }
}

int64_t MixtureClipSampler::EpochSize(std::size_t c, int64_t k) const {
  std::vector<int64_t>& sizes = epoch_sizes_[c];
  while (static_cast<int64_t>(sizes.size()) <= k) {
    sizes.push_back(static_cast<int64_t>(components_[c].Clips(static_cast<int64_t>(sizes.size())).size()));
  }
  return sizes[static_cast<std::size_t>(k)];
}

std::size_t MixtureClipSampler::ComponentOf(std::size_t sequence) const {
  RRR_CHECK(sequence < sequences_.size()) << "sequence " << sequence << " of " << sequences_.size();
  const auto next = std::upper_bound(offsets_.begin(), offsets_.end(), sequence);
  return static_cast<std::size_t>(next - offsets_.begin()) - 1;
}

std::vector<ClipRef> MixtureClipSampler::Clips(int64_t epoch) const {
  if (components_.size() == 1) return components_[0].Clips(epoch);
  std::vector<ClipRef> clips;
  for (std::size_t c = 0; c < components_.size(); ++c) {
    // Stream positions [begin, end) of component c, read from its epochs in order.
    const int64_t begin = epoch * per_epoch_[c], end = begin + per_epoch_[c];
    int64_t k = 0, start = 0;
    for (; start + EpochSize(c, k) <= begin; ++k) {
      RRR_CHECK(k < begin + 1000) << "mixture component " << c << " produces no clips";
      start += EpochSize(c, k);
    }
    for (int64_t position = begin; position < end; ++k) {
      std::vector<ClipRef> part = components_[c].Clips(k);
      // Epoch 0 has clips (checked at construction); a long run of empty epochs means none will come.
      RRR_CHECK(!part.empty() || k < 1000) << "mixture component " << c << " produces no clips";
      for (int64_t i = position - start; i < static_cast<int64_t>(part.size()) && position < end; ++i, ++position) {
        ClipRef clip = std::move(part[static_cast<std::size_t>(i)]);
        clip.sequence += offsets_[c];
        clips.push_back(std::move(clip));
      }
      start += static_cast<int64_t>(part.size());
    }
  }
  Random rng(static_cast<uint64_t>(seed_) * 0xD1B54A32D192ED03ull ^
             static_cast<uint64_t>(epoch) * 0x94D049BB133111EBull);
  rng.Shuffle(clips);
  return clips;
}

}  // namespace rrr
