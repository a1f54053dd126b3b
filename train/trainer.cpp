// train/trainer: the R^3 training loop (see trainer.h).
#include "train/trainer.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <tuple>
#include <sstream>

#include <nlohmann/json.hpp>

#include "data_loaders/clip_sampler.h"
#include "data_loaders/registry.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/core/log.h"
#include "rrr/core/stop_signal.h"
#include "rrr/model/autocast.h"
#include "rrr/model/checkpoint_loader.h"
#include "rrr/model/compute_threads.h"
#include "rrr/model/da3_network.h"
#include "rrr/model/model_config.h"
#include "train/checkpoint.h"
#include "train/clip_batch.h"
#include "train/depth_teacher.h"
#include "train/distributed.h"
#include "train/export.h"
#include "train/losses.h"
#include "train/metrics_log.h"
#include "train/optimizer.h"
#include "train/pose_targets.h"

namespace rrr {
namespace {

// Deterministic initial weights when no init checkpoint is given: matrices N(0, 0.02) (the ViT's
// DINOv2 scale), the camera and depth heads' matrices and kernels LeCun normal, biases 0 (the
// quaternion heads' the identity rotation), other vectors (norm weights, layer scales) 1.
void InitializeWeights(torch::nn::Module& network, int64_t seed) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(static_cast<uint64_t>(seed));
  auto ends_with = [](const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
  };
  for (auto& item : network.named_parameters(true)) {
    torch::Tensor p = item.value();
    const std::string& name = item.key();
    if (p.dim() >= 2 && (name.rfind("cam_dec.", 0) == 0 || name.rfind("head.", 0) == 0)) {
      // The heads are plain MLP / conv stacks (five linear maps deep on the pair path); N(0, 0.02)
      // shrinks a narrow model's signal ~3x per layer (0.02 sqrt(256)), so they get LeCun normal,
      // std 1/sqrt(fan_in) with fan_in = size(1) x kernel size as torch computes it.
      p.normal_(0.0, 1.0 / std::sqrt(static_cast<double>(p.numel() / p.size(0))));
    } else if (p.dim() >= 2) {
      p.normal_(0.0, 0.02);
    } else if (ends_with(name, "bias")) {
      p.zero_();
      // Quaternion heads start at the identity rotation (xyzw) rather than at a ~zero vector,
      // whose normalisation in the loss would amplify the first steps' gradients by 1 / |q|.
      if ((ends_with(name, "fc_qvec.bias") || ends_with(name, "fc_rel_qvec.bias")) && p.numel() == 4) p[3].fill_(1.0);
    } else {
      p.fill_(1.0);
    }
  }
}

// DIR/init_report.json: which tensors came from model.init_checkpoint, which kept their initial
// values, and which of the file's tensors the network does not have.
void WriteInitReport(const InitializationReport& init, const std::string& path) {
  nlohmann::json j;
  j["checkpoint"] = init.path;
  j["prefix"] = init.prefix;
  j["loaded"] = init.loaded;
  j["initialized"] = init.initialized;
  j["unused"] = init.unused;
  j["aliased"] = init.aliased;
  j["counts"] = {
      {"loaded", init.loaded.size()}, {"initialized", init.initialized.size()}, {"unused", init.unused.size()}};
  WriteFileAtomic(path, j.dump(2) + "\n");
}

// One micro-batch: the clips' tensors and, per clip, whether its depth target is the teacher's.
struct MicroBatch {
  ClipTensors tensors;
  std::vector<bool> teacher_depth;
  int64_t global_views = 0;             // views of the whole micro-batch over all ranks
  std::vector<std::size_t> components;  // per clip of this rank: the mixture entry it came from
};

// The training data as a deterministic sequence of global micro-batches, from which every rank
// takes its shard.
//
// An epoch's plan walks the mixture's (global, unsharded) clip order and packs clips into batches
// of one input shape and one view count v: the sampler draws each clip's length uniformly in
// [views_min, largest views_max], which maps uniformly onto the current [views_min, views_max(step)]
// (the view curriculum), and each (shape, v) has an open batch of W x floor(views_per_batch / v)
// clips with a view budget (data.views_per_batch), else of data.clips_per_batch clips. (Drawing v
// per batch and cutting it to the batch's shortest clip, as this once did without a budget, gave
// views_min nearly always: among 8 clips one is almost surely a short tail of its sequence.) A full
// batch is
// emitted; at the end of the epoch the open ones are emitted cut to a multiple of W clips. Micro-batch k is the k-th
// emitted batch over the epochs, a function of (seed, k) alone, which is all the sampler state a
// checkpoint needs; every rank computes the same plan and takes RankShard of each batch's clips,
// so the shards are disjoint and every rank runs the same number of micro-batches.
class ClipSource {
 public:
  ClipSource(const TrainOptions& options, int rank, int world_size)
      : options_(options), rank_(rank), world_size_(world_size), shapes_(options.data.ShapeOptions()) {
    std::vector<ClipSampler> components;
    std::vector<double> weights;
    const std::vector<TrainDatasetEntry> entries = options.data.Datasets();
    for (std::size_t c = 0; c < entries.size(); ++c) {
      const TrainDatasetEntry& entry = entries[c];
      const std::string key = options.data.mixture.empty() ? "data.dataset" : "data.mixture[" + std::to_string(c) + "]";
      const DatasetPtr dataset = OpenDataset(entry.dataset);
      std::vector<SequencePtr> sequences;
      for (const std::string& name : dataset->ListSequences()) {
        if (entry.max_sequences > 0 && static_cast<int64_t>(sequences.size()) >= entry.max_sequences) break;
        sequences.push_back(dataset->OpenSequence(name));
      }
      if (sequences.empty()) {
        throw InputError("option", key, "the dataset has no sequences", "at least one training sequence");
      }
      ClipSamplerOptions sampler_options;
      sampler_options.min_views = options.data.views_min;
      sampler_options.max_views = std::max(options.data.views_max, options.data.views_max_late);
      sampler_options.frames_per_batch = std::max(64, sampler_options.max_views);
      sampler_options.strides = options.data.strides;
      sampler_options.reverse_probability = options.data.reverse_probability;
      sampler_options.far_anchor_probability = options.data.far_anchor_probability;
      sampler_options.far_anchor_max_gap = options.data.far_anchor_max_gap;
      // The first dataset keeps the run's seed, so a one-dataset run samples as it always has.
      sampler_options.seed = options.seed + static_cast<int64_t>(c) * 1000003;
      // Every rank samples the global clip order; the plan shards it (see the class comment).
      sampler_options.rank = 0;
      sampler_options.world_size = 1;
      ClipSampler sampler(std::move(sequences), sampler_options);
      if (sampler.Clips(0).empty()) {
        throw InputError("option", key, "the sampler produced no clips",
                         "sequences with at least data.views_min frames");
      }
      descriptions_.push_back(entry.dataset.name + (entry.dataset.root.empty() ? "" : " (" + entry.dataset.root + ")") +
                              ": " + std::to_string(sampler.sequences().size()) + " sequences");
      components.push_back(std::move(sampler));
      weights.push_back(entry.weight);
      teacher_.push_back(entry.depth_target == DepthTarget::kTeacher);
    }
    sampler_ = std::make_unique<MixtureClipSampler>(std::move(components), std::move(weights), options.seed);
    for (std::size_t c = 0; c < descriptions_.size(); ++c) {
      descriptions_[c] += ", " + std::to_string(sampler_->clips_per_epoch(c)) + " clips per epoch" +
                          (teacher_[c] ? ", depth from the teacher" : "");
    }
    if (options.data.views_per_batch == 0) {
      RRR_CHECK(options.data.clips_per_batch >= world_size)
          << "clips_per_batch " << options.data.clips_per_batch << " < world size " << world_size;
    }
  }

  // One line per dataset: name, root, sequences, clips per (mixture) epoch, depth target.
  const std::vector<std::string>& descriptions() const { return descriptions_; }

  // This rank's share of global micro-batch `index`.
  MicroBatch Get(int64_t index) {
    const PlannedBatch& planned = Planned(index);
    std::vector<ClipRef> refs;
    for (const int64_t i : RankShard(static_cast<int64_t>(planned.clips.size()), rank_, world_size_)) {
      refs.push_back(planned.clips[static_cast<std::size_t>(i)]);
    }
    RRR_CHECK(!refs.empty()) << "micro-batch " << index << " has no clips for rank " << rank_;
    MicroBatch batch;
    batch.tensors =
        LoadClipTensors(sampler_->sequences(), refs, planned.views, planned.shape,
                        shapes_.mode == ClipShapeMode::kFixed ? ClipResize::kOfficialRule : ClipResize::kCoverCrop,
                        options_.data.cache_views ? &cache_ : nullptr);
    for (const ClipRef& r : refs) {
      batch.components.push_back(sampler_->ComponentOf(r.sequence));
      batch.teacher_depth.push_back(teacher_[batch.components.back()]);
    }
    batch.global_views = static_cast<int64_t>(planned.clips.size()) * planned.views;
    return batch;
  }

 private:
  struct PlannedBatch {
    std::vector<ClipRef> clips;  // all ranks' clips
    int views = 0;               // views per clip
    ViewShape shape;
  };

  // Global micro-batch `index`: plans epochs in order until one holds it.
  const PlannedBatch& Planned(int64_t index) {
    if (!loaded_ || index < epoch_start_) {
      epoch_ = 0;
      epoch_start_ = 0;
      PlanEpoch();
    }
    while (index >= epoch_start_ + static_cast<int64_t>(plan_.size())) {
      epoch_start_ += static_cast<int64_t>(plan_.size());
      ++epoch_;
      PlanEpoch();
    }
    return plan_[static_cast<std::size_t>(index - epoch_start_)];
  }

  // Upper end of the view-count range for global micro-batch `index` (the view curriculum).
  int ViewsMax(int64_t index) const {
    const int64_t step = index / options_.optimizer.accumulation_steps;
    const bool late = step >= static_cast<int64_t>(options_.data.curriculum_switch * options_.steps);
    return late ? options_.data.views_max_late : options_.data.views_max;
  }

  // Global clips of a batch whose clips have `views` views.
  int64_t Capacity(int views) const {
    if (options_.data.views_per_batch == 0 || views == 0) return options_.data.clips_per_batch;
    return static_cast<int64_t>(world_size_) * std::max(1, options_.data.views_per_batch / views);
  }

  // The view count of a clip of `length` frames in a micro-batch whose range is [views_min, views_max]:
  // the sampler draws lengths uniformly up to the run's largest views_max, and this maps them
  // uniformly onto the current range (the identity when the current range is the largest).
  int ClipViews(int length, int views_max) const {
    const int lo = options_.data.views_min;
    const int longest = std::max(options_.data.views_max, options_.data.views_max_late);
    if (length <= lo) return length;
    const int64_t shifted =
        static_cast<int64_t>(std::min(length, longest) - lo) * (views_max - lo + 1) / (longest - lo + 1);
    return lo + static_cast<int>(shifted);
  }

  void PlanEpoch() {
    loaded_ = true;
    plan_.clear();
    const std::vector<ClipRef> clips = sampler_->Clips(epoch_);
    if (clips.empty()) {
      throw InputError("option", "data", "the sampler produced no clips", "sequences with at least views_min frames");
    }
    // One open batch per (shape, views); emitted when full, the rest at the end in opening order.
    std::map<std::pair<ViewShape, int>, std::size_t> open;
    std::vector<PlannedBatch> pending;
    std::vector<bool> emitted;
    for (const ClipRef& clip : clips) {
      const ViewShape shape = ShapeOf(clip);
      const int views_max = ViewsMax(epoch_start_ + static_cast<int64_t>(plan_.size()));
      const int views = ClipViews(static_cast<int>(clip.frames.size()), views_max);
      const auto key = std::make_pair(shape, views);
      auto it = open.find(key);
      if (it == open.end()) {
        PlannedBatch batch;
        batch.shape = shape;
        batch.views = views;
        pending.push_back(std::move(batch));
        emitted.push_back(false);
        it = open.emplace(key, pending.size() - 1).first;
      }
      PlannedBatch& batch = pending[it->second];
      batch.clips.push_back(clip);
      if (static_cast<int64_t>(batch.clips.size()) >= Capacity(views)) {
        plan_.push_back(std::move(batch));
        emitted[it->second] = true;
        open.erase(it);
      }
    }
    // The epoch's last open batches, cut to a multiple of the world size, in the order they opened.
    for (std::size_t i = 0; i < pending.size(); ++i) {
      if (emitted[i]) continue;
      PlannedBatch& batch = pending[i];
      batch.clips.resize(batch.clips.size() - batch.clips.size() % static_cast<std::size_t>(world_size_));
      if (!batch.clips.empty()) plan_.push_back(std::move(batch));
    }
    if (plan_.empty()) {
      throw InputError("option", "data",
                       "an epoch has fewer clips of each shape than the " + std::to_string(world_size_) + " ranks",
                       "more clips per epoch, or fewer ranks");
    }
  }

  // The input shape of a clip: from its first frame's native size (read from the record, or from the
  // frame itself when the reader does not know it before loading).
  ViewShape ShapeOf(const ClipRef& clip) {
    if (shapes_.mode == ClipShapeMode::kFixed) return ClipShapeFor(0, 0, shapes_);
    const std::size_t first = clip.frames.front();
    const Sequence& sequence = *sampler_->sequences()[clip.sequence];
    const FrameRecord& record = sequence.record(first);
    int width = record.width, height = record.height;
    if (width <= 0 || height <= 0) {
      const auto key = std::make_pair(clip.sequence, first);
      auto it = native_sizes_.find(key);
      if (it == native_sizes_.end()) {
        const Frame frame = sequence.LoadFrame(first);
        it = native_sizes_.emplace(key, std::make_pair(frame.image.cols, frame.image.rows)).first;
      }
      std::tie(width, height) = it->second;
    }
    const ViewShape shape = ClipShapeFor(width, height, shapes_);
    if (shapes_seen_.insert(shape).second) {
      RRR_LOG(kInfo) << "data: input shape " << shape.ToString() << " (first clip: " << sequence.name() << ", " << width
                     << "x" << height << ")";
    }
    return shape;
  }

  const TrainOptions& options_;
  int rank_ = 0, world_size_ = 1;
  ClipShapeOptions shapes_;
  std::unique_ptr<MixtureClipSampler> sampler_;
  std::vector<bool> teacher_;  // per component: depth target is the teacher's
  std::vector<std::string> descriptions_;
  bool loaded_ = false;
  int64_t epoch_ = 0, epoch_start_ = 0;
  std::vector<PlannedBatch> plan_;
  std::map<std::pair<std::size_t, std::size_t>, std::pair<int, int>> native_sizes_;
  std::set<ViewShape> shapes_seen_;
  ViewCache cache_;
};

// Loss terms of one micro-batch; "total" is the optimised sum.
// `teacher` is null when no dataset of the run takes its depth from it.
std::map<std::string, torch::Tensor> ComputeLosses(const TrainOptions& options, const Da3Network& network,
                                                   const MicroBatch& micro_batch, const DepthTeacher* teacher,
                                                   const torch::Device& device) {
  const ClipTensors& batch = micro_batch.tensors;
  const SupervisedPairs pairs = options.loss.pairs;
  NetworkForwardOptions forward;
  forward.attention = GlobalAttentionMode::kCausal;
  forward.compute_depth = options.loss.depth_weight > 0;
  forward.compute_ray = false;
  forward.checkpoint_blocks = options.gradient_checkpointing;
  forward.pairs = pairs == SupervisedPairs::kAll ? RelativePairSet::kAll : RelativePairSet::kCausal;
  NetworkOutput out;
  {
    const BfloatAutocast autocast(options.precision == TrainPrecision::kBf16, device);
    out = network->forward(batch.images.to(device), forward);
  }
  // The losses run in fp32 whatever the forward's precision.
  for (torch::Tensor* t :
       {&out.depth, &out.depth_conf, &out.pose_enc, &out.relative.abs_pose_enc, &out.relative.rel_t,
        &out.relative.rel_q, &out.relative.rel_conf_r, &out.relative.rel_conf_t, &out.relative.fov_hw}) {
    if (t->defined() && t->scalar_type() != torch::kFloat32) *t = t->to(torch::kFloat32);
  }

  const std::vector<double> scale = SceneScales(batch.depth, batch.mask, batch.cameras, options.loss.scene_scale);
  const torch::Tensor valid = PoseValidity(batch.cameras).to(device);
  std::map<std::string, torch::Tensor> terms;
  torch::Tensor total;
  // The stage-1 loss on the absolute decoder (DA3's pose_enc, or R^3's absolute branch); stage 2
  // adds it with loss.absolute_pose_weight.
  auto absolute_pose_loss = [&] {
    const torch::Tensor pred = out.pose_enc.defined() ? out.pose_enc : out.relative.abs_pose_enc;
    RRR_CHECK(pred.defined()) << "the network has no absolute pose output";
    return ComputeAbsolutePoseLoss(pred, MakeAbsolutePoseTargets(batch.cameras, scale).to(device), valid);
  };
  if (options.stage == 1) {
    const AbsolutePoseLoss abs = absolute_pose_loss();
    terms["trans"] = abs.trans;
    terms["rot"] = abs.rot;
    terms["fov"] = abs.fov;
    total = abs.total;
  } else {
    RRR_CHECK(out.relative.rel_t.defined()) << "stage 2 needs the relative camera decoder (family r3)";
    RelativePoseTargets targets = MakeRelativePoseTargets(batch.cameras, scale);
    targets.rel_t = targets.rel_t.to(device);
    targets.rel_q = targets.rel_q.to(device);
    targets.valid = targets.valid.to(device);
    const RelativePoseLoss rel =
        ComputeRelativePoseLoss(out.relative.rel_t, out.relative.rel_q, out.relative.rel_conf_r,
                                out.relative.rel_conf_t, targets, pairs, options.loss.alpha);
    const torch::Tensor focal = ComputeFocalLoss(out.relative.fov_hw, MakeFovTargets(batch.cameras).to(device), valid);
    terms["rot"] = rel.rot;
    terms["trans"] = rel.trans;
    terms["rot_l1"] = rel.rot_l1;
    terms["trans_l1"] = rel.trans_l1;
    terms["focal"] = focal;
    total = rel.total + options.loss.focal_weight * focal;
    if (options.loss.absolute_pose_weight > 0) {
      const AbsolutePoseLoss abs = absolute_pose_loss();
      terms["abs_pose"] = abs.total;
      total = total + options.loss.absolute_pose_weight * abs.total;
    }
  }
  if (options.loss.depth_weight > 0) {
    // Ground truth, or the teacher's depth for clips of datasets with depth_target teacher; the
    // scene scale above stays the ground truth's.
    torch::Tensor depth_target = batch.depth, depth_mask = batch.mask;
    if (teacher != nullptr) {
      const TeacherDepth targets = teacher->Targets(batch, micro_batch.teacher_depth);
      depth_target = targets.depth;
      depth_mask = targets.mask;
    }
    const bool in_scene_unit = options.loss.depth_normalization == DepthNormalization::kSceneScale;
    const DepthLoss depth = ComputeDepthLoss(out.depth, out.depth_conf, depth_target.to(device), depth_mask.to(device),
                                             options.loss.alpha, in_scene_unit ? scale : std::vector<double>{});
    terms["depth"] = depth.total;
    terms["depth_l1"] = depth.l1;
    total = total + options.loss.depth_weight * depth.total;
  }
  terms["total"] = total;
  return terms;
}

}  // namespace

TrainerResult RunTraining(const TrainOptions& options_in, const TrainerControls& controls) {
  TrainOptions options = options_in;
  options.Check();
  RRR_CHECK(!controls.out_dir.empty()) << "no output folder";
  namespace fs = std::filesystem;
  CreateDirectories(controls.out_dir);
  if (options.threads > 0) SetComputeThreads(options.threads);
  const DistributedEnvironment environment = DistributedEnvironment::FromEnvironment();
  // Each rank works on its own device (cuda:LOCAL_RANK, or the CPU): model, teacher, batches.
  const torch::Device device = SelectRankDevice(options.device, environment.local_rank);
  const CollectiveBackend backend = ResolveCollectiveBackend(options.distributed.backend, device);
  std::unique_ptr<DataParallel> parallel;
  if (environment.distributed()) {
    parallel = std::make_unique<DataParallel>(environment, options.distributed.bucket_mb, std::chrono::minutes(5),
                                              backend, device);
  }
  const bool is_main = environment.rank == 0;

  const ModelConfig config = LoadModelConfig(options.model.config);
  Da3Network network(config, torch::TensorOptions().device(device));
  // Every tensor starts from the documented scheme; an init checkpoint then overwrites the ones it
  // has (DA3 weights leave R^3's pair head at the scheme's values).
  InitializeWeights(*network, options.seed);
  if (!options.model.init_checkpoint.empty()) {
    const InitializationReport init = LoadInitialization(network, options.model.init_checkpoint);
    if (is_main) {
      RRR_LOG(kInfo) << "init: " << init.path << ": " << init.loaded.size() << " tensors loaded, "
                     << init.initialized.size() << " initialised (not in the file), " << init.unused.size()
                     << " unused";
      WriteInitReport(init, (fs::path(controls.out_dir) / "init_report.json").string());
    }
  }
  network->train();

  TrainerResult result;
  for (const auto& p : network->parameters()) result.total_parameters += p.numel();
  const auto named = SelectTrainableParameters(*network, options.model.trainable);
  std::vector<torch::Tensor> trainable;
  for (const auto& item : named) trainable.push_back(item.second);
  result.trainable_parameters = CountElements(trainable);
  if (is_main) {
    RRR_LOG(kInfo) << "trainable parameters: " << result.trainable_parameters << " of " << result.total_parameters
                   << " (" << named.size() << " tensors)";
  }
  if (parallel) parallel->Broadcast(trainable);

  OptimizerStepper::GradientSync sync;
  if (parallel) sync = [&parallel](const std::vector<torch::Tensor>& grads) { parallel->AverageGradients(grads); };
  OptimizerStepper stepper(trainable, options.optimizer, sync);

  const CheckpointManager checkpoints((fs::path(controls.out_dir) / "checkpoints").string(),
                                      options.checkpoint.keep_last);
  // A run killed mid-write (SIGKILL) leaves its temporaries; they are never read as checkpoints. The
  // main rank removes them before any rank can write (the first save follows a collective step), so
  // a live write of another node's process on a shared file system is never taken for one.
  if (is_main) {
    if (const int stale = RemoveStaleTemporaries(controls.out_dir)) {
      RRR_LOG(kInfo) << controls.out_dir << ": removed " << stale << " temporary file(s) of an interrupted earlier run";
    }
  }
  TrainingState state;
  state.options_yaml = ToYaml(options);
  int64_t step = 0;
  if (options.checkpoint.resume) {
    const std::string latest = checkpoints.Latest();
    if (!latest.empty()) {
      const TrainingState loaded = LoadCheckpoint(latest, *network, &stepper.adamw());
      step = loaded.step;
      if (is_main) {
        RRR_LOG(kInfo) << "resumed from " << latest << " at step " << step;
      }
    } else {
      torch::manual_seed(static_cast<uint64_t>(options.seed));
    }
  } else {
    torch::manual_seed(static_cast<uint64_t>(options.seed));
  }
  result.first_step = step;

  std::unique_ptr<MetricsLog> log;
  if (is_main)
    log = std::make_unique<MetricsLog>((fs::path(controls.out_dir) / "metrics.jsonl").string(), step > 0 ? step : -1);
  ClipSource source(options, environment.rank, environment.world_size);
  if (is_main) {
    for (const std::string& line : source.descriptions()) RRR_LOG(kInfo) << "data: " << line;
  }
  std::unique_ptr<DepthTeacher> teacher;
  if (options.loss.depth_weight > 0 && options.data.UsesDepthTeacher()) {
    teacher =
        std::make_unique<DepthTeacher>(options.loss.depth_teacher, device, options.precision == TrainPrecision::kBf16);
    if (is_main) {
      RRR_LOG(kInfo) << "depth teacher: " << options.loss.depth_teacher.checkpoint;
    }
  }
  const int accumulation = options.optimizer.accumulation_steps;
  const auto start = std::chrono::steady_clock::now();
  int64_t views_seen = 0, global_views_seen = 0;

  auto save = [&](int64_t done) {
    state.step = done;
    state.sampler_state = "micro_batches=" + std::to_string(done * accumulation);
    if (is_main) checkpoints.Save(*network, stepper.adamw(), state);
    if (parallel) parallel->Barrier();
  };

  while (step < options.steps && (controls.stop_after_step < 0 || step < controls.stop_after_step)) {
    const auto step_start = std::chrono::steady_clock::now();
    std::map<std::string, double> sums;
    int64_t step_views = 0;
    std::vector<std::string> step_shapes;
    for (int m = 0; m < accumulation; ++m) {
      const int64_t index = controls.fixed_batch ? 0 : step * accumulation + m;
      const MicroBatch batch = source.Get(index);
      views_seen += batch.tensors.images.size(0) * batch.tensors.images.size(1);
      step_views += batch.global_views;
      global_views_seen += batch.global_views;
      step_shapes.push_back(std::to_string(batch.tensors.images.size(4)) + "x" +
                            std::to_string(batch.tensors.images.size(3)));
      result.micro_batches.push_back(
          {step_shapes.back(), batch.tensors.images.size(0), batch.tensors.images.size(1), batch.components});
      const std::map<std::string, torch::Tensor> terms = ComputeLosses(options, network, batch, teacher.get(), device);
      const double total = terms.at("total").item<double>();
      if (!std::isfinite(total)) throw Error("training loss is not finite at step " + std::to_string(step));
      stepper.Backward(terms.at("total"));
      for (const auto& t : terms) sums[t.first] += t.second.item<double>() / accumulation;
    }
    RRR_CHECK(stepper.ReadyToStep());
    const StepReport report = stepper.Step(step);
    if (parallel) {
      for (auto& s : sums) s.second = parallel->Mean(s.second);
    }
    result.step_losses.push_back(sums["total"]);
    result.step_views.push_back(step_views);
    result.step_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - step_start).count());
    ++step;

    if (is_main && (step % options.log.every == 0 || step == options.steps)) {
      MetricsRecord record;
      record.step = step;
      record.learning_rate = report.learning_rate;
      record.grad_norm = report.grad_norm;
      record.elapsed_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      record.views_per_second =
          record.elapsed_seconds > 0 ? static_cast<double>(global_views_seen) / record.elapsed_seconds : 0.0;
      record.views = step_views;
      record.shapes = step_shapes;
      record.rss_mb = PeakResidentMegabytes();
      record.losses = sums;
      log->Append(record);
      if (options.log.progress) {
        RRR_LOG(kInfo) << ProgressLine(record, options.steps, result.first_step);
      }
    }
    const bool saved =
        step % options.checkpoint.every == 0 || step == options.steps || step == controls.stop_after_step;
    if (saved) save(step);
    // SIGINT / SIGTERM under StopSignals (rrr/core/stop_signal.h): stop after this step with a
    // checkpoint. Ranks agree first, so that none goes on into a collective the others left.
    bool stop = StopRequested();
    if (parallel) stop = parallel->Mean(stop ? 1.0 : 0.0) > 0.0;
    if (stop && step < options.steps) {
      result.stop_signal = StopRequested() ? StopSignal() : SIGTERM;  // SIGTERM: another rank's request
      if (!saved) save(step);
      if (is_main) {
        RRR_LOG(kWarning) << StopSignalName(result.stop_signal) << ": stopped after step " << step
                          << " with a checkpoint; the same command resumes from it";
      }
      break;
    }
  }
  result.steps_done = step;
  result.views_seen = views_seen;
  if (step == options.steps && is_main) {
    result.final_weights = (fs::path(controls.out_dir) / "final.safetensors").string();
    ExportWeights(*network, config, result.final_weights, ExportDtype::kF32, options.data.image_width,
                  options.data.image_height);
  }
  return result;
}

}  // namespace rrr
