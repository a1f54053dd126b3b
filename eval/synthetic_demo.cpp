// eval/synthetic_demo: see synthetic_demo.h.
#include "eval/synthetic_demo.h"

#include <torch/torch.h>

#include <chrono>
#include <filesystem>

#include "data_loaders/frame_folder.h"
#include "data_loaders/synthetic_scene.h"
#include "eval/pair_evaluation.h"
#include "rrr/core/error.h"
#include "rrr/core/log.h"
#include "rrr/export/pictures.h"
#include "rrr/geometry/rotation.h"
#include "rrr/io/trajectory_io.h"
#include "rrr/model/checkpoint_loader.h"
#include "rrr/model/da3_network.h"
#include "rrr/reconstruct/reconstruct_run.h"
#include "rrr/reconstruct/reconstructor.h"
#include "train/clip_batch.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;

// Ground truth with frame indices as timestamps (trajectory.tum's convention).
Trajectory IndexedTrajectory(const SyntheticScene& scene) {
  Trajectory t;
  for (int i = 0; i < scene.num_frames(); ++i) t.Append(static_cast<double>(i), scene.Pose(i));
  return t;
}

// The chaining baseline: two-frame clips (i-1, i), edges composed (see the header).
Trajectory ChainConsecutiveEdges(const std::string& checkpoint, const std::string& model_config,
                                 const SyntheticSceneOptions& scene_options, int width, int height) {
  const Da3Network network(LoadReconstructionNetwork(checkpoint, model_config, "cpu"));
  torch::NoGradGuard no_grad;
  const std::vector<SequencePtr> sequences = {MakeSyntheticSequence(scene_options)};
  Trajectory chained;
  Rigid3 world_from_cam = Rigid3::Identity();
  chained.Append(0.0, world_from_cam);
  for (int i = 1; i < scene_options.frames; ++i) {
    ClipRef pair;
    pair.frames = {static_cast<std::size_t>(i - 1), static_cast<std::size_t>(i)};
    const ClipTensors clip = LoadClipTensors(sequences, {pair}, 2, width, height);
    NetworkForwardOptions forward;
    forward.attention = GlobalAttentionMode::kCausal;
    forward.compute_depth = false;  // poses only
    forward.compute_ray = false;
    forward.pairs = RelativePairSet::kCausal;
    const NetworkOutput out = network->forward(clip.images, forward);
    const torch::Tensor t = out.relative.rel_t[0][0][1].to(torch::kDouble);
    const torch::Tensor q = out.relative.rel_q[0][0][1].to(torch::kDouble);
    Eigen::Quaterniond rotation =
        QuaternionFromXyzw(q[0].item<double>(), q[1].item<double>(), q[2].item<double>(), q[3].item<double>());
    rotation.normalize();
    const Rigid3 edge(rotation, Eigen::Vector3d(t[0].item<double>(), t[1].item<double>(), t[2].item<double>()));
    world_from_cam = world_from_cam * edge.Inverse();  // c2w_i = c2w_{i-1} (w2c_i c2w_{i-1})^-1
    chained.Append(static_cast<double>(i), world_from_cam);
  }
  return chained;
}

// Each segment of the run with 3 or more poses in `estimate` (Umeyama's minimum), scored alone.
std::vector<DemoSegmentMetrics> EvaluateSegments(const Trajectory& ground_truth, const Trajectory& estimate,
                                                 const std::vector<WrittenSegment>& written,
                                                 const std::string& estimate_path) {
  std::vector<DemoSegmentMetrics> segments;
  for (const WrittenSegment& w : written) {
    DemoSegmentMetrics m;
    m.segment = w;
    Trajectory part;
    for (std::size_t k = 0; k < estimate.size(); ++k) {
      const double t = estimate.timestamps[k];
      if (t >= static_cast<double>(w.first) && t <= static_cast<double>(w.last)) {
        part.Append(t, estimate.world_from_cam[k]);
      }
    }
    if (part.size() < 3) continue;
    const std::string name = estimate_path + " segment " + std::to_string(w.id);
    TrajectoryMetricsOptions options;  // Sim(3), timestamps = frame indices
    m.sim3 = EvaluateTrajectory(ground_truth, part, options, "synthetic ground truth", name);
    options.align = AlignmentMode::kSE3;
    m.se3 = EvaluateTrajectory(ground_truth, part, options, "synthetic ground truth", name);
    segments.push_back(std::move(m));
  }
  return segments;
}

}  // namespace

void SyntheticDemoOptions::Check() const {
  RequireOption(!checkpoint.empty(), "checkpoint", "no checkpoint given", "an R^3 safetensors file");
  RequireOption(!out_dir.empty(), "out", "no output folder given", "a folder path");
  RequireOption(frames >= 3, "frames", "too few frames for a trajectory", ">= 3");
  RequireOption(seed >= 0, "seed", "must not be negative", ">= 0");
  RequireOption(!align_edges || metric_depth, "align-edges", "given without --metric-depth",
                "--metric-depth as well: the edges are aligned to the rendered depth maps");
}

double IdentityBaselineAte(const std::vector<Eigen::Vector3d>& positions) {
  RRR_CHECK(!positions.empty()) << "identity baseline of an empty trajectory";
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : positions) centroid += p;
  centroid /= static_cast<double>(positions.size());
  double sum = 0;
  for (const auto& p : positions) sum += (p - centroid).squaredNorm();
  return std::sqrt(sum / static_cast<double>(positions.size()));
}

SyntheticDemoResult RunSyntheticDemo(const SyntheticDemoOptions& options) {
  options.Check();
  SyntheticDemoResult result;
  int width = 0, height = 0;
  if (!CheckpointInputSize(options.checkpoint, &width, &height)) {
    width = 518;
    height = 392;
  }
  result.image_width = width;
  result.image_height = height;
  SyntheticSceneOptions scene_options;
  scene_options.seed = options.seed;
  scene_options.frames = options.frames;
  scene_options.width = width;
  scene_options.height = height;
  scene_options.reverse = options.reverse;
  scene_options.Check();

  result.sequence_dir = (fs::path(options.out_dir) / "sequence").string();
  result.reconstruction_dir = (fs::path(options.out_dir) / "reconstruction").string();
  RRR_LOG(kInfo) << "rendering " << options.frames << " frames of synthetic scene " << options.seed << " at " << width
                 << "x" << height << (options.reverse ? ", played backwards," : "") << " into " << result.sequence_dir;
  WriteSyntheticSequence(scene_options, result.sequence_dir);
  const SyntheticScene scene(scene_options);
  const Trajectory ground_truth = IndexedTrajectory(scene);

  ReconstructRunOptions run;
  run.input = (fs::path(result.sequence_dir) / "color").string();
  run.checkpoint = options.checkpoint;
  run.model_config = options.model_config;
  run.out_dir = result.reconstruction_dir;
  run.mode = options.mode;
  run.preset = options.preset;
  run.input_options.size = std::max(width, height);
  if (options.metric_depth) run.reconstructor.metric_depth = (fs::path(result.sequence_dir) / "depth").string();
  if (options.known_intrinsics) {
    const PinholeIntrinsics k = scene.Intrinsics();
    run.reconstructor.intrinsics = {k.fx, k.fy, k.cx, k.cy};
  }
  std::vector<std::string> overrides = options.overrides;
  if (options.align_edges) overrides.insert(overrides.begin(), "stream.metric.align_edges=true");
  ResolveReconstructOptions(run, overrides);
  const auto start = std::chrono::steady_clock::now();
  const ReconstructRunReport report = RunReconstruction(run);
  result.reconstruct_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.frames = report.frames;
  result.accepted = report.written;
  result.units = report.units;

  TrajectoryMetricsOptions metrics;  // Sim(3), timestamps = frame indices
  const std::string estimate_path = (fs::path(result.reconstruction_dir) / "trajectory.tum").string();
  const Trajectory estimate = ReadTumTrajectory(estimate_path);
  result.reconstruction = EvaluateTrajectory(ground_truth, estimate, metrics, "synthetic ground truth", estimate_path);
  if (options.metric_depth) {
    TrajectoryMetricsOptions se3 = metrics;
    se3.align = AlignmentMode::kSE3;
    result.metric = EvaluateTrajectory(ground_truth, estimate, se3, "synthetic ground truth", estimate_path);
    result.segments = EvaluateSegments(ground_truth, estimate, report.segments, estimate_path);
  }
  result.chaining = EvaluateTrajectory(
      ground_truth, ChainConsecutiveEdges(options.checkpoint, options.model_config, scene_options, width, height),
      metrics, "synthetic ground truth", "chaining baseline");
  result.identity_ate_rmse = IdentityBaselineAte(ground_truth.Positions());

  // eval-pairs' default clip shape (8 frames at stride 2), as many clips as fit end to end over the
  // sequence; a short sequence gets one clip of the frames it has.
  PairEvaluationOptions pairs;
  pairs.checkpoint = options.checkpoint;
  pairs.model_config = options.model_config;
  pairs.synthetic_seed = options.seed;
  pairs.synthetic_frames = options.frames;
  if (options.reverse) pairs.synthetic_params = {"reverse=1"};
  pairs.sequences = 1;
  pairs.stride = 2;
  pairs.views = std::min(8, (options.frames - 1) / pairs.stride + 1);
  pairs.clips_per_sequence = std::max(1, options.frames / ((pairs.views - 1) * pairs.stride + 1));
  pairs.image_width = width;
  pairs.image_height = height;
  result.pairs_forward = EvaluatePairs(pairs);
  pairs.reverse = true;
  result.pairs_backward = EvaluatePairs(pairs);
  result.pair_views = pairs.views;
  result.pair_stride = pairs.stride;
  // The run drew trajectory.png without a ground truth; the demo has one.
  if (run.output.pictures && result.accepted > 0) {
    result.trajectory_picture = (fs::path(result.reconstruction_dir) / "trajectory.png").string();
    ExportTrajectoryPicture(result.reconstruction_dir, result.trajectory_picture, &ground_truth);
  }
  return result;
}

}  // namespace rrr
