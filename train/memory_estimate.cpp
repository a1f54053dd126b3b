// train/memory_estimate: see memory_estimate.h.
#include "train/memory_estimate.h"

#include <c10/core/Allocator.h>
#include <c10/util/ThreadLocalDebugInfo.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <mutex>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "rrr/core/enum_names.h"
#include "rrr/core/error.h"
#include "rrr/model/attention.h"
#include "rrr/model/autocast.h"
#include "rrr/model/da3_network.h"
#include "rrr/model/model_config.h"
#include "train/distributed.h"
#include "train/optimizer.h"

namespace rrr {
namespace {

// Counts the live bytes of the CPU tensors allocated while it is installed, through LibTorch's
// memory-profiling hook (the CPU allocator reports every allocation and free to it), and keeps the
// peak. Only blocks allocated while it is installed count, by the sizes it saw them allocated with:
// the allocator's own size table outlives a tracker, so a free it reports for a block allocated
// before (at an address a tracked block once had) must not be subtracted.
class AllocationTracker : public c10::MemoryReportingInfoBase {
 public:
  // LibTorch 1.13 passes the totals as int64_t and 2.x as size_t: each build overrides one of these.
  void reportMemoryUsage(void* ptr, int64_t alloc_size, int64_t /*total_allocated*/, int64_t /*reserved*/,
                         c10::Device /*device*/) {
    Record(ptr, alloc_size);
  }
  void reportMemoryUsage(void* ptr, int64_t alloc_size, size_t /*total_allocated*/, size_t /*reserved*/,
                         c10::Device /*device*/) {
    Record(ptr, alloc_size);
  }
  bool memoryProfilingEnabled() const override { return true; }
  double peak() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<double>(peak_);
  }

 private:
  void Record(void* ptr, int64_t alloc_size) {
    // The autograd engine and LibTorch's thread pools carry the hook to their threads.
    const std::lock_guard<std::mutex> lock(mutex_);
    if (alloc_size > 0) {
      sizes_[ptr] = alloc_size;
      live_ += alloc_size;
      peak_ = std::max(peak_, live_);
    } else {
      const auto it = sizes_.find(ptr);
      if (it == sizes_.end()) return;  // allocated before this tracker
      live_ -= it->second;
      sizes_.erase(it);
    }
  }
  std::mutex mutex_;
  std::unordered_map<void*, int64_t> sizes_;
  int64_t live_ = 0, peak_ = 0;
};

int64_t TokensPerFrame(const ModelConfig& config, const ViewShape& shape) {
  const int64_t p = config.backbone.patch_size;
  return 1 + (shape.height / p) * (shape.width / p);
}

// Attention-probability elements one clip of S views of N tokens keeps for the backward pass with the
// math kernel: every local block S H N^2, every frame-causal global block H N^2 S (S + 1) / 2. With
// gradient checkpointing only the block being recomputed holds them: the largest block's.
double CausalScoreElements(const ModelConfig& config, bool checkpointing, int64_t s, int64_t n) {
  const auto& b = config.backbone;
  const double global = b.NumGlobalBlocks(), local = b.depth - global, h = b.num_heads;
  const double local_block = s * h * n * n, global_block = h * n * n * s * (s + 1) / 2.0;
  if (checkpointing) return std::max(local > 0 ? local_block : 0.0, global > 0 ? global_block : 0.0);
  return local * local_block + global * global_block;
}

// The transient score elements of a no-gradient full-attention forward (the teacher): the largest
// chunk of one global block, bounded as rrr/model/attention.cpp bounds it.
double FullScoreElements(const ModelConfig& config, int64_t s, int64_t n) {
  const double h = config.backbone.num_heads, tokens = static_cast<double>(s) * n;
  return std::min(h * tokens * tokens, static_cast<double>(int64_t{1} << 25));
}

// The peak live bytes of one training forward and backward of `network` on `clips` clips of `views`
// views of `shape`, as the trainer runs it, beyond the parameters and their gradients.
double MeasureTraining(Da3Network& network, const TrainOptions& options, int64_t clips, int64_t views,
                       const ViewShape& shape) {
  const torch::Tensor images = torch::randn({clips, views, 3, shape.height, shape.width});
  // The gradients exist before the step (as after the first optimiser step), so what the tracker sees
  // is the activations and the backward's transients.
  for (auto& p : network->parameters()) {
    p.mutable_grad() = p.requires_grad() ? torch::zeros_like(p) : torch::Tensor();
  }
  NetworkForwardOptions forward;
  forward.attention = GlobalAttentionMode::kCausal;
  forward.compute_depth = options.loss.depth_weight > 0;
  forward.compute_ray = false;
  forward.checkpoint_blocks = options.gradient_checkpointing;
  forward.pairs = options.loss.pairs == SupervisedPairs::kAll ? RelativePairSet::kAll : RelativePairSet::kCausal;
  auto tracker = std::make_shared<AllocationTracker>();
  {
    c10::DebugInfoGuard guard(c10::DebugInfoKind::PROFILER_STATE, tracker);
    NetworkOutput out;
    {
      const BfloatAutocast autocast(options.precision == TrainPrecision::kBf16, torch::Device(torch::kCPU));
      out = network->forward(images, forward);
    }
    torch::Tensor loss = torch::zeros({}, torch::kFloat32);
    for (const torch::Tensor* t :
         {&out.depth, &out.depth_conf, &out.pose_enc, &out.relative.abs_pose_enc, &out.relative.rel_t,
          &out.relative.rel_q, &out.relative.rel_conf_r, &out.relative.rel_conf_t, &out.relative.fov_hw}) {
      if (t->defined() && t->requires_grad()) loss = loss + t->to(torch::kFloat32).sum();
    }
    if (loss.requires_grad()) loss.backward();
  }
  for (auto& p : network->parameters()) p.mutable_grad() = torch::Tensor();
  return tracker->peak();
}

// The peak live bytes of the teacher's no-gradient forward on `clips` x `views` views of `shape`.
double MeasureTeacher(Da3Network& teacher, bool bf16, int64_t clips, int64_t views, const ViewShape& shape) {
  const torch::Tensor images = torch::randn({clips, views, 3, shape.height, shape.width});
  torch::NoGradGuard no_grad;
  NetworkForwardOptions forward;
  forward.attention = GlobalAttentionMode::kFull;
  forward.compute_ray = false;
  forward.compute_camera = false;
  auto tracker = std::make_shared<AllocationTracker>();
  {
    c10::DebugInfoGuard guard(c10::DebugInfoKind::PROFILER_STATE, tracker);
    const BfloatAutocast autocast(bf16, torch::Device(torch::kCPU));
    const NetworkOutput out = teacher->forward(images, forward);
    (void)out;
  }
  return tracker->peak();
}

// Least squares of y ~ X beta (X row-major, `columns` wide), by the normal equations in double.
std::vector<double> LeastSquares(const std::vector<std::vector<double>>& x, const std::vector<double>& y) {
  const std::size_t k = x.front().size();
  std::vector<std::vector<double>> a(k, std::vector<double>(k + 1, 0.0));
  for (std::size_t r = 0; r < x.size(); ++r) {
    for (std::size_t i = 0; i < k; ++i) {
      for (std::size_t j = 0; j < k; ++j) a[i][j] += x[r][i] * x[r][j];
      a[i][k] += x[r][i] * y[r];
    }
  }
  for (std::size_t i = 0; i < k; ++i) {  // Gauss-Jordan with partial pivoting
    std::size_t pivot = i;
    for (std::size_t r = i + 1; r < k; ++r) {
      if (std::abs(a[r][i]) > std::abs(a[pivot][i])) pivot = r;
    }
    std::swap(a[i], a[pivot]);
    if (std::abs(a[i][i]) < 1e-300) continue;  // a column the probes do not vary: its coefficient stays 0
    for (std::size_t r = 0; r < k; ++r) {
      if (r == i) continue;
      const double f = a[r][i] / a[i][i];
      for (std::size_t c = i; c <= k; ++c) a[r][c] -= f * a[i][c];
    }
  }
  std::vector<double> beta(k, 0.0);
  for (std::size_t i = 0; i < k; ++i) beta[i] = std::abs(a[i][i]) < 1e-300 ? 0.0 : a[i][k] / a[i][i];
  return beta;
}

// A memory model over (clips B, views S) at one input shape, fitted to probe measurements at that
// shape: a V + c + q B Q(S), V = B S views, Q(S) the attention-probability elements the math kernel
// keeps for the backward pass (0 with the fused kernel) and q their bytes per element. q is fitted
// within [0, the probabilities' element size] when every block keeps its probabilities (they are in
// the probes' peak); with gradient checkpointing it is the element size: the probes' few views peak
// in the depth head, long clips in the recomputed block that holds them.
struct MemoryModel {
  double per_view = 0, constant = 0, score_bytes = 0;
  std::function<double(int64_t)> scores;  // score elements of one clip of S views
  double Linear(int64_t clips, int64_t views) const { return std::max(0.0, per_view * clips * views + constant); }
  double operator()(int64_t clips, int64_t views) const {
    return Linear(clips, views) + score_bytes * clips * scores(views);
  }
};

// Probes at the run's shape: one clip of 1, 2 and 3 views and two clips of one view.
template <typename Measure>
MemoryModel Fit(Measure measure, const ViewShape& shape, double element_bytes, bool fit_score_bytes,
                std::function<double(int64_t)> scores) {
  MemoryModel model;
  model.scores = std::move(scores);
  std::vector<std::vector<double>> x;
  std::vector<double> y;
  for (const auto& [clips, views] : {std::pair{1, 1}, std::pair{2, 1}, std::pair{1, 2}, std::pair{1, 3}}) {
    y.push_back(measure(clips, views, shape));
    x.push_back({static_cast<double>(clips * views), 1.0, clips * model.scores(views)});
  }
  model.score_bytes = element_bytes;
  if (fit_score_bytes) {
    model.score_bytes = std::clamp(LeastSquares(x, y)[2], 0.0, element_bytes);
  }
  for (std::size_t r = 0; r < y.size(); ++r) {  // the linear part given q
    y[r] -= model.score_bytes * x[r][2];
    x[r].pop_back();
  }
  const std::vector<double> beta = LeastSquares(x, y);
  // Never below a probe: where the probes' peak does not grow with the views (it falls from 1 to 3
  // views at 518x518 under bf16 and checkpointing) the per-view part is 0 and the constant the largest probe.
  model.per_view = std::max(0.0, beta[0]);
  model.constant = beta[1];
  for (std::size_t r = 0; r < y.size(); ++r) {
    model.constant = std::max(model.constant, y[r] - model.per_view * x[r][0]);
  }
  return model;
}

// The element size of attention probabilities under the run's precision (bf16 autocast may keep
// them in bf16 or fp32 depending on the LibTorch version's autocast lists).
double ProbabilityBytes(bool bf16) {
  torch::NoGradGuard no_grad;
  const BfloatAutocast autocast(bf16, torch::Device(torch::kCPU));
  const torch::Tensor q = torch::randn({1, 2, 4}), k = torch::randn({1, 2, 4});
  return static_cast<double>(torch::softmax(torch::bmm(q, k.transpose(1, 2)), -1).element_size());
}

// The largest input shape a run can produce.
ViewShape LargestShape(const TrainDataOptions& data) {
  const ClipShapeOptions shapes = data.ShapeOptions();
  switch (shapes.mode) {
    case ClipShapeMode::kBuckets: {
      ViewShape best;
      for (const double aspect : shapes.aspect_ratios) {
        const ViewShape s = AspectShape(aspect, shapes.long_side, shapes.patch);
        if (static_cast<int64_t>(s.width) * s.height > static_cast<int64_t>(best.width) * best.height) best = s;
      }
      return best;
    }
    case ClipShapeMode::kNative: return AspectShape(1.0, shapes.long_side, shapes.patch);
    default: return {data.image_width, data.image_height};
  }
}

double CurrentResidentBytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return 0.0;
  long pages = 0, resident = 0;
  const int read = std::fscanf(f, "%ld %ld", &pages, &resident);
  std::fclose(f);
  return read == 2 ? static_cast<double>(resident) * 4096.0 : 0.0;
}

std::string Megabytes(double bytes) {
  char text[32];
  std::snprintf(text, sizeof(text), "%10.1f MB", bytes / (1024.0 * 1024.0));
  return text;
}

}  // namespace

TrainingMemoryEstimate EstimateTrainingMemory(const TrainOptions& options_in) {
  TrainOptions options = options_in;
  options.Check();
  TrainingMemoryEstimate e;
  e.runtime = CurrentResidentBytes();
  e.attention_kernel = AttentionKernelName(AutogradAttentionKernel());  // training runs with gradients
  const bool math = AutogradAttentionKernel() == AttentionKernel::kMath;

  const ModelConfig config = LoadModelConfig(options.model.config);
  Da3Network network(config);
  network->train();
  const auto trainable = SelectTrainableParameters(*network, options.model.trainable);
  for (const auto& p : network->parameters()) e.total_parameters += p.numel();
  for (const auto& item : trainable) e.trainable_parameters += item.second.numel();
  e.parameters = 4.0 * static_cast<double>(e.total_parameters);
  e.gradients = 4.0 * static_cast<double>(e.trainable_parameters);
  e.optimizer = 8.0 * static_cast<double>(e.trainable_parameters);  // AdamW: exp_avg, exp_avg_sq

  // The largest micro-batch of the run: the maximum over its view counts at the largest shape.
  e.shape = LargestShape(options.data);
  const int64_t tokens = TokensPerFrame(config, e.shape);
  const int max_views = std::max(options.data.views_max, options.data.views_max_late);
  const int world = DistributedEnvironment::FromEnvironment().world_size;
  const bool bf16 = options.precision == TrainPrecision::kBf16;
  const bool checkpointing = options.gradient_checkpointing;
  const double probability_bytes = ProbabilityBytes(bf16);
  auto scores = [&config, &tokens, math, checkpointing](int64_t s) {
    return math ? CausalScoreElements(config, checkpointing, s, tokens) : 0.0;
  };
  // The fit runs with the depth head on one frame per pass, so that its slope is what every view
  // keeps; the per-pass transients of the real chunk come from one more probe (three views in one
  // pass against three passes of one) and count for min(V, chunk) views.
  const int chunk = config.head.frame_chunk;
  network->head()->set_frame_chunk(1);
  const MemoryModel model =
      Fit([&](int64_t b, int64_t s, const ViewShape& shape) { return MeasureTraining(network, options, b, s, shape); },
          e.shape, probability_bytes, /*fit_score_bytes=*/!checkpointing, scores);
  network->head()->set_frame_chunk(chunk);
  const int wide = std::min(3, chunk);
  const double per_pass_view =
      wide > 1
          ? std::max(0.0, (MeasureTraining(network, options, 1, wide, e.shape) - model.Linear(1, wide)) / (wide - 1))
          : 0.0;
  auto activations = [&](int64_t clips, int64_t views) {
    return model(clips, views) + per_pass_view * (std::min<int64_t>(clips * views, chunk) - 1);
  };
  for (int v = options.data.views_min; v <= max_views; ++v) {
    const int64_t clips = options.data.views_per_batch > 0 ? std::max(1, options.data.views_per_batch / v)
                                                           : (options.data.clips_per_batch + world - 1) / world;
    const double a = activations(clips, v);
    if (a > e.activations) {
      e.activations = a;
      e.clips = clips;
      e.views = v;
    }
  }
  e.batch = static_cast<double>(e.clips) * e.views * e.shape.height * e.shape.width * (3 * 4 + 4 + 1);

  if (options.loss.depth_weight > 0 && options.data.UsesDepthTeacher()) {
    const ModelConfig teacher_config = LoadModelConfig(options.loss.depth_teacher.model_config);
    Da3Network teacher(teacher_config);
    teacher->eval();
    for (const auto& p : teacher->parameters()) e.teacher_parameters += p.numel();
    e.teacher = 4.0 * static_cast<double>(e.teacher_parameters);
    const int64_t teacher_tokens = TokensPerFrame(teacher_config, e.shape);
    const int teacher_chunk = teacher_config.head.frame_chunk;
    teacher->head()->set_frame_chunk(1);
    const MemoryModel teacher_model =
        Fit([&](int64_t b, int64_t s, const ViewShape& shape) { return MeasureTeacher(teacher, bf16, b, s, shape); },
            e.shape, probability_bytes, /*fit_score_bytes=*/true,
            [&teacher_config, teacher_tokens, math](int64_t s) {
              return math ? FullScoreElements(teacher_config, s, teacher_tokens) : 0.0;
            });
    teacher->head()->set_frame_chunk(teacher_chunk);
    const int teacher_wide = std::min(3, teacher_chunk);
    const double teacher_per_pass_view = teacher_wide > 1
                                             ? std::max(0.0, (MeasureTeacher(teacher, bf16, 1, teacher_wide, e.shape) -
                                                              teacher_model.Linear(1, teacher_wide)) /
                                                                 (teacher_wide - 1))
                                             : 0.0;
    e.teacher_activations = teacher_model(e.clips, e.views) +
                            teacher_per_pass_view * (std::min<int64_t>(e.clips * e.views, teacher_chunk) - 1);
  }
  return e;
}

double MeasureTrainingActivations(const TrainOptions& options, int64_t clips, int64_t views, const ViewShape& shape) {
  Da3Network network(LoadModelConfig(options.model.config));
  network->train();
  SelectTrainableParameters(*network, options.model.trainable);
  return MeasureTraining(network, options, clips, views, shape);
}

std::string FormatMemoryEstimate(const TrainingMemoryEstimate& e, const TrainOptions& options) {
  std::ostringstream out;
  out << "memory per rank (device " << options.device << ", precision "
      << EnumName(options.precision, TrainPrecisionNames()) << ", gradient checkpointing "
      << (options.gradient_checkpointing ? "on" : "off") << ", " << e.attention_kernel << " attention)\n";
  out << "  parameters        " << Megabytes(e.parameters) << "  (" << e.total_parameters << " fp32)\n";
  out << "  gradients         " << Megabytes(e.gradients) << "  (" << e.trainable_parameters << " trainable)\n";
  out << "  AdamW state       " << Megabytes(e.optimizer) << "\n";
  if (e.teacher_parameters > 0) {
    out << "  depth teacher     " << Megabytes(e.teacher) << "  (" << e.teacher_parameters << " parameters)\n";
    out << "  teacher forward   " << Megabytes(e.teacher_activations) << "\n";
  }
  out << "  activations       " << Megabytes(e.activations) << "  (largest micro-batch: " << e.clips << " clip(s) x "
      << e.views << " views at " << e.shape.ToString() << ")\n";
  out << "  input batch       " << Megabytes(e.batch) << "\n";
  out << "  runtime           " << Megabytes(e.runtime) << "  (this process before building anything)\n";
  out << "  total             " << Megabytes(e.total()) << "\n";
  out << "trainable parameters: " << e.trainable_parameters << " of " << e.total_parameters << "\n";
  out << "not included: the CUDA context and kernel workspaces, allocator fragmentation, the view cache";
  return out.str();
}

}  // namespace rrr
