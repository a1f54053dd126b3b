// eval/synthetic_demo: `rrr demo`, the README's main job -- a real result without downloads.
//
// Renders a seeded procedural sequence (data_loaders/synthetic_scene.h) in the frame-folder layout,
// reconstructs it with a checkpoint through the same code path as `rrr reconstruct`
// (rrr/reconstruct/reconstruct_run.h), and scores the trajectory against the ground truth (ATE after a
// Sim(3) Umeyama fit, RPE; eval/trajectory_metrics.h) next to two baselines:
//  * identity: every camera at one pose. A constant trajectory's best Sim(3) fit collapses it to the
//    ground truth's centroid, so its ATE is the RMS distance of the ground-truth centres from their
//    centroid (computed directly; Umeyama itself is degenerate on a constant trajectory);
//  * chaining: the same network on each consecutive pair (i-1, i) alone, a two-frame clip, and the
//    edges composed c2w_i = c2w_{i-1} T_{i-1 -> i}^{-1} (dead reckoning, no keyframes, no fusion).
// Timestamps are frame indices on both sides (trajectory.tum's convention).
//
// It also scores the network's pair head on the demo sequence itself (eval/pair_evaluation.h):
// clips of 8 frames at stride 2 spread over the sequence, forwards and played backwards. The
// identity baseline is the same both ways; a model that reads the images scores about the same both
// ways, one that learnt the synthetic cameras' usual direction of travel does well forwards only.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "eval/pair_evaluation.h"
#include "eval/trajectory_metrics.h"
#include "rrr/reconstruct/reconstruction_mode.h"
#include "rrr/reconstruct/reconstruction_writer.h"

namespace rrr {

struct SyntheticDemoOptions {
  std::string checkpoint;    // R^3 safetensors (default in the command: the bundled one)
  std::string model_config;  // empty: the checkpoint's stored config
  std::string out_dir;       // sequence/ (the rendered input) and reconstruction/ (the outputs)
  int64_t seed = 1000;       // scene seed; training used 0 .. scenes-1
  int frames = 60;
  ReconstructionMode mode = ReconstructionMode::kStream;
  // The bundled model was trained on clips of up to 9 views: its context is the anchor and the 7 most
  // recent frames, with a new segment every 30 frames (the paper preset's keyframe bank grows it to
  // tens of frames; docs/streaming.md, "Presets").
  std::string preset = "short-context";
  std::vector<std::string> overrides;  // --set for the reconstruction ("stream.gate.enabled=false")
  // Anchor the reconstruction to the rendered depth (rrr reconstruct --metric-depth sequence/depth)
  // and score it in metres too (SE(3) alignment, no scale).
  bool metric_depth = false;
  // With metric_depth, also align each edge to the depth maps (stream.metric.align_edges; beyond the
  // paper, docs/streaming.md "Metric scale").
  bool align_edges = false;
  // Reconstruct with the rendered camera's intrinsics (rrr reconstruct --intrinsics), as an RGB-D
  // camera's calibration would give them, instead of the focal head's.
  bool known_intrinsics = false;
  // Render the sequence played backwards (SyntheticSceneOptions::reverse): the camera circles the
  // room the other way round from the training scenes'.
  bool reverse = false;
  void Check() const;
};

// With metric_depth: one segment of the reconstruction (as keyframes.json lists them), its own frames
// scored alone, so each segment's metric anchoring is checked on its own (a reset starts a new scale).
struct DemoSegmentMetrics {
  WrittenSegment segment;  // frames, the scale the run applied and whether it is metric
  TrajectoryMetrics sim3;  // its frames, Sim(3)-aligned: sim3.alignment.scale() is 1 in metres
  TrajectoryMetrics se3;   // the same frames SE(3)-aligned (no scale fit)
};

struct SyntheticDemoResult {
  TrajectoryMetrics reconstruction;  // rrr reconstruct's trajectory.tum vs ground truth
  TrajectoryMetrics chaining;        // the chaining baseline
  TrajectoryMetrics metric;          // with metric_depth: SE(3)-aligned (reconstruction's Sim(3) scale: 1 = metres)
  std::string units;                 // keyframes.json's units of the reconstruction
  std::vector<DemoSegmentMetrics> segments;  // with metric_depth: each segment of 3 or more frames
  double identity_ate_rmse = 0.0;    // the identity baseline
  int64_t frames = 0, accepted = 0;
  int image_width = 0, image_height = 0;
  double reconstruct_seconds = 0.0;
  std::string sequence_dir, reconstruction_dir;
  std::string trajectory_picture;  // reconstruction_dir/trajectory.png with the ground truth, or empty
  // The pair head on the demo sequence: `clips` clips of `pair_views` frames at `pair_stride`,
  // forwards and played backwards (the same frames, so the same identity baseline).
  PairEvaluationResult pairs_forward, pairs_backward;
  int pair_views = 0, pair_stride = 0;
};

SyntheticDemoResult RunSyntheticDemo(const SyntheticDemoOptions& options);

// RMS distance of the positions from their centroid: the ATE of a constant trajectory.
double IdentityBaselineAte(const std::vector<Eigen::Vector3d>& ground_truth_positions);

}  // namespace rrr
