// train/trainer: the R^3 training loop (see trainer.h).
#include "train/trainer.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>

#include "data_loaders/clip_sampler.h"
#include "data_loaders/registry.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/core/log.h"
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

// One micro-batch: the clips' tensors and, per clip, whether its depth target is the teacher's.
struct MicroBatch {
  ClipTensors tensors;
  std::vector<bool> teacher_depth;
};

class ClipSource {
 public:
  ClipSource(const TrainOptions& options, int rank, int world_size) : options_(options) {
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
      // The first dataset keeps the run's seed, so a one-dataset run samples as it always has.
      sampler_options.seed = options.seed + static_cast<int64_t>(c) * 1000003;
      sampler_options.rank = rank;
      sampler_options.world_size = world_size;
      ClipSampler sampler(std::move(sequences), sampler_options);
      if (sampler.Clips(0).empty()) {
        throw InputError("option", key, "the sampler produced no clips",
                         "sequences with at least data.views_min frames");
      }
      descriptions_.push_back(entry.dataset.name + (entry.dataset.root.empty() ? "" : " (" + entry.dataset.root + ")") +
                              ": " + std::to_string(sampler.sequences().size()) + " sequences");
      components.push_back(std::move(sampler));
      weights.push_back(entry.weight);
      teacher_.push_back(entry.depth_target == "teacher");
    }
    sampler_ = std::make_unique<MixtureClipSampler>(std::move(components), std::move(weights), options.seed);
    for (std::size_t c = 0; c < descriptions_.size(); ++c) {
      descriptions_[c] += ", " + std::to_string(sampler_->clips_per_epoch(c)) + " clips per epoch" +
                          (teacher_[c] ? ", depth from the teacher" : "");
    }
    clips_per_rank_ =
        static_cast<int64_t>(RankShard(options.data.clips_per_batch, rank, world_size).size());
    RRR_CHECK(clips_per_rank_ > 0) << "clips_per_batch " << options.data.clips_per_batch << " < world size "
                                   << world_size;
  }

  // One line per dataset: name, root, sequences, clips per (mixture) epoch, depth target.
  const std::vector<std::string>& descriptions() const { return descriptions_; }

  // The clips of global micro-batch `index` (epoch-ordered, cut to a common view count).
  MicroBatch Get(int64_t index, int64_t step) {
    std::vector<ClipRef> refs;
    int64_t cursor = index * clips_per_rank_;
    while (static_cast<int64_t>(refs.size()) < clips_per_rank_) {
      const std::vector<ClipRef>& epoch = Epoch(cursor);
      refs.push_back(epoch[static_cast<std::size_t>(cursor - epoch_start_)]);
      ++cursor;
    }
    // View count of this micro-batch: uniform in [views_min, views_max(step)], from (seed, index).
    const bool late = step >= static_cast<int64_t>(options_.data.curriculum_switch * options_.steps);
    const int views_max = late ? options_.data.views_max_late : options_.data.views_max;
    std::mt19937_64 rng(static_cast<uint64_t>(options_.seed) * 1000003ULL + static_cast<uint64_t>(index));
    int views = options_.data.views_min + static_cast<int>(rng() % static_cast<uint64_t>(
                                                               views_max - options_.data.views_min + 1));
    for (const ClipRef& r : refs) views = std::min(views, static_cast<int>(r.frames.size()));

    MicroBatch batch;
    batch.tensors = LoadClipTensors(sampler_->sequences(), refs, views, options_.data.image_width,
                                    options_.data.image_height, options_.data.cache_views ? &cache_ : nullptr);
    for (const ClipRef& r : refs) batch.teacher_depth.push_back(teacher_[sampler_->ComponentOf(r.sequence)]);
    return batch;
  }

 private:
  // The epoch holding global clip position `cursor` (positions count over epochs).
  const std::vector<ClipRef>& Epoch(int64_t cursor) {
    if (!loaded_ || cursor < epoch_start_ || cursor >= epoch_start_ + static_cast<int64_t>(epoch_clips_.size())) {
      if (!loaded_ || cursor < epoch_start_) {
        epoch_ = 0;
        epoch_start_ = 0;
      }
      for (;;) {
        epoch_clips_ = sampler_->Clips(epoch_);
        if (epoch_clips_.empty()) {
          throw InputError("option", "data", "the sampler produced no clips",
                           "sequences with at least views_min frames");
        }
        if (cursor < epoch_start_ + static_cast<int64_t>(epoch_clips_.size())) break;
        epoch_start_ += static_cast<int64_t>(epoch_clips_.size());
        ++epoch_;
      }
      loaded_ = true;
    }
    return epoch_clips_;
  }

  const TrainOptions& options_;
  std::unique_ptr<MixtureClipSampler> sampler_;
  std::vector<bool> teacher_;  // per component: depth target is the teacher's
  std::vector<std::string> descriptions_;
  int64_t clips_per_rank_ = 1;
  bool loaded_ = false;
  int64_t epoch_ = 0, epoch_start_ = 0;
  std::vector<ClipRef> epoch_clips_;
  ViewCache cache_;
};

// Loss terms of one micro-batch; "total" is the optimised sum.
// `teacher` is null when no dataset of the run takes its depth from it.
std::map<std::string, torch::Tensor> ComputeLosses(const TrainOptions& options, const Da3Network& network,
                                                   const MicroBatch& micro_batch, const DepthTeacher* teacher,
                                                   const torch::Device& device) {
  const ClipTensors& batch = micro_batch.tensors;
  const SupervisedPairs pairs = options.loss.pairs == "all" ? SupervisedPairs::kAll : SupervisedPairs::kCausal;
  NetworkForwardOptions forward;
  forward.attention = GlobalAttentionMode::kCausal;
  forward.compute_depth = options.loss.depth_weight > 0;
  forward.compute_ray = false;
  forward.checkpoint_blocks = options.gradient_checkpointing;
  forward.pairs = pairs == SupervisedPairs::kAll ? RelativePairSet::kAll : RelativePairSet::kCausal;
  NetworkOutput out;
  {
    const BfloatAutocast autocast(options.precision == "bf16", device);
    out = network->forward(batch.images.to(device), forward);
  }
  // The losses run in fp32 whatever the forward's precision.
  for (torch::Tensor* t : {&out.depth, &out.depth_conf, &out.pose_enc, &out.relative.abs_pose_enc, &out.relative.rel_t,
                           &out.relative.rel_q, &out.relative.rel_conf_r, &out.relative.rel_conf_t, &out.relative.fov_hw}) {
    if (t->defined() && t->scalar_type() != torch::kFloat32) *t = t->to(torch::kFloat32);
  }

  const std::vector<double> scale = SceneScales(batch.depth, batch.mask, batch.cameras);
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
    const RelativePoseLoss rel = ComputeRelativePoseLoss(out.relative.rel_t, out.relative.rel_q,
                                                         out.relative.rel_conf_r, out.relative.rel_conf_t,
                                                         targets, pairs, options.loss.alpha);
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
    const DepthLoss depth = ComputeDepthLoss(out.depth, out.depth_conf, depth_target.to(device),
                                             depth_mask.to(device), options.loss.alpha);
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
  const torch::Device device(options.device == "cuda" ? torch::kCUDA : torch::kCPU);
  if (device.is_cuda() && !torch::cuda::is_available()) {
    throw InputError("option", "device", "cuda requested but no CUDA device is available", "cpu");
  }

  if (options.threads > 0) SetComputeThreads(options.threads);
  const DistributedEnvironment environment = DistributedEnvironment::FromEnvironment();
  std::unique_ptr<DataParallel> parallel;
  if (environment.distributed()) parallel = std::make_unique<DataParallel>(environment, options.distributed.bucket_mb);
  const bool is_main = environment.rank == 0;

  const ModelConfig config = LoadModelConfig(options.model.config);
  Da3Network network(config, torch::TensorOptions().device(device));
  if (!options.model.init_checkpoint.empty()) {
    LoadCheckpoint(network, options.model.init_checkpoint);
  } else {
    InitializeWeights(*network, options.seed);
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
  if (is_main) log = std::make_unique<MetricsLog>((fs::path(controls.out_dir) / "metrics.jsonl").string(),
                                                  step > 0 ? step : -1);
  ClipSource source(options, environment.rank, environment.world_size);
  if (is_main) {
    for (const std::string& line : source.descriptions()) RRR_LOG(kInfo) << "data: " << line;
  }
  std::unique_ptr<DepthTeacher> teacher;
  if (options.loss.depth_weight > 0 && options.data.UsesDepthTeacher()) {
    teacher = std::make_unique<DepthTeacher>(options.loss.depth_teacher, device, options.precision == "bf16");
    if (is_main) RRR_LOG(kInfo) << "depth teacher: " << options.loss.depth_teacher.checkpoint;
  }
  const int accumulation = options.optimizer.accumulation_steps;
  const auto start = std::chrono::steady_clock::now();
  int64_t views_seen = 0;

  auto save = [&](int64_t done) {
    state.step = done;
    state.sampler_state = "micro_batches=" + std::to_string(done * accumulation);
    if (is_main) checkpoints.Save(*network, stepper.adamw(), state);
    if (parallel) parallel->Barrier();
  };

  while (step < options.steps && (controls.stop_after_step < 0 || step < controls.stop_after_step)) {
    const auto step_start = std::chrono::steady_clock::now();
    std::map<std::string, double> sums;
    for (int m = 0; m < accumulation; ++m) {
      const int64_t index = controls.fixed_batch ? 0 : step * accumulation + m;
      const MicroBatch batch = source.Get(index, step);
      views_seen += batch.tensors.images.size(0) * batch.tensors.images.size(1);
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
    result.step_seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - step_start).count());
    ++step;

    if (is_main && (step % options.log.every == 0 || step == options.steps)) {
      MetricsRecord record;
      record.step = step;
      record.learning_rate = report.learning_rate;
      record.grad_norm = report.grad_norm;
      record.elapsed_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      record.views_per_second = record.elapsed_seconds > 0
                                    ? static_cast<double>(views_seen) * environment.world_size / record.elapsed_seconds
                                    : 0.0;
      record.rss_mb = PeakResidentMegabytes();
      record.losses = sums;
      log->Append(record);
      if (options.log.progress) {
        RRR_LOG(kInfo) << ProgressLine(record, options.steps);
      }
    }
    if (step % options.checkpoint.every == 0 || step == options.steps || step == controls.stop_after_step) {
      save(step);
    }
  }
  result.steps_done = step;
  result.views_seen = views_seen;
  if (step == options.steps && is_main) {
    result.final_weights = (fs::path(controls.out_dir) / "final.safetensors").string();
    ExportWeights(*network, config, result.final_weights, "f32", options.data.image_width,
                  options.data.image_height);
  }
  return result;
}

}  // namespace rrr
