// eval/benchmark_pointmap: the sparse-view point-map benchmarks (7-Scenes, NRGBD) of CUT3R's
// eval/mv_recon (launch.py with criterion Regr3D_t_ScaleShiftInv), run over a method's outputs in
// the per-frame layout (docs/outputs.md: depth/NNNNNN.npy + camera/NNNNNN.npz pose and intrinsics).
//
// Per scene (docs/eval_metrics.md section 2):
//  1. Keyframes: frames 0, k, 2k, ... of the reader's sequence with k = kf_every (7-Scenes, CUT3R
//     200) or, with kf_cap_half_length, k = min(kf_every, N / 2) (NRGBD, CUT3R 500); at most
//     max_frames of them (0 = all). Output NNNNNN must be the NNNNNN-th keyframe.
//  2. Point maps, per pixel: GT = unprojected GT depth in the GT camera-0 frame; prediction =
//     unprojected predicted depth with the predicted intrinsics, in the predicted camera-0 frame.
//     Predictions of another size than the GT: the GT depth and its validity are resized to the
//     prediction's size with nearest-neighbour sampling (cv2.INTER_NEAREST, as dust3r's
//     rescale_image_depthmap) and the GT intrinsics scaled about pixel centres (dust3r's
//     camera_matrix_of_crop); the aspect ratios must agree within 1 %. Valid = GT depth > 0 and
//     a finite prediction.
//  3. Shift: each cloud minus its own joint median z over the valid pixels of all views (the
//     lower middle value, torch.nanmedian). Scale: per cloud, centre = per-axis lower median, scale
//     = lower median of |p - centre|; the prediction is multiplied by gt_scale / clip(pred_scale,
//     1e-3, 1e3) (not re-centred).
//  4. Centre crop crop_size x crop_size of every view (rows H/2 - c/2 .. H/2 + c/2, integer
//     halves, as launch.py), the GT shift added back to both clouds' z, both mapped to the world
//     by the GT camera-0 pose; the valid pixels of the crop form the two clouds.
//  5. EvaluatePointmap (eval/pointmap_metrics.h): ICP (0.1), 30-NN normals, Acc / Comp / NC with
//     means and medians. Dataset value = the arithmetic mean over scenes.
// The clouds handed to the metric are written as <out>/<scene>/pred.ply and gt.ply (float64), so
// `rrr eval-pointmap --pred pred.ply --gt gt.ply` reproduces each scene's numbers.
#pragma once

#include <string>
#include <vector>

#include "data_loaders/sequence.h"
#include "eval/benchmark_pose.h"
#include "eval/pointmap_metrics.h"
#include "rrr/core/options.h"

namespace rrr {

struct PointmapBenchmarkOptions {
  std::string dataset;                      // reader registry name: 7scenes | nrgbd
  std::vector<std::string> dataset_params;  // reader params other than the subset (e.g. depth=proj)
  std::vector<std::string> sequences;       // restrict to these (empty = all the reader lists)
  int kf_every = 200;                       // keyframe stride (CUT3R: 7-Scenes 200, NRGBD 500)
  bool kf_cap_half_length = false;          // stride = min(kf_every, N / 2) (CUT3R's NRGBD rule)
  int64_t max_frames = 0;                   // at most this many keyframes (0 = all)
  int crop_size = 224;                      // centre crop of every view after alignment (0 = none)
  PointmapEvalOptions metrics;              // ICP, normals

  void Visit(OptionVisitor& v);
  void Check() const;
};

// Built-in options (= configs/eval/<name>.yaml): "sevenscenes_pointmap", "nrgbd_pointmap".
PointmapBenchmarkOptions PointmapBenchmarkPreset(const std::string& benchmark);
std::vector<std::string> PointmapBenchmarkNames();

// The keyframes of step 1 of one reader sequence.
SequencePtr PointmapBenchmarkFrames(const SequencePtr& sequence, const PointmapBenchmarkOptions& options);

struct PointmapSceneResult {
  std::string name;
  std::size_t frames = 0;
  PointmapMetrics metrics;
  double gt_shift_z = 0, pred_shift_z = 0, gt_scale = 0, pred_scale = 0;  // step 3
  SequenceRunStats stats;
  std::vector<Eigen::Vector3d> pred_points, gt_points;  // the metric's inputs (step 4)
};

struct PointmapBenchmarkResult {
  std::string benchmark;
  PointmapBenchmarkOptions options;
  std::vector<PointmapSceneResult> scenes;
  PointmapMetrics mean;  // arithmetic means over scenes of acc ... nc2_med (icp fields unset)
  double mean_fps = 0.0, peak_memory_mb = 0.0;
  std::size_t num_with_stats = 0;
};

PointmapBenchmarkResult RunPointmapBenchmark(const std::string& benchmark, const PointmapBenchmarkOptions& options,
                                             const std::string& root, const std::string& predictions_dir);

// <out>/results.json, <out>/results.md (the paper's layout: Acc / Comp / NC mean and median per
// scene and the mean), and per scene <out>/<scene>/{metrics.json, pred.ply, gt.ply}, atomically.
void WritePointmapBenchmarkResult(const PointmapBenchmarkResult& result, const std::string& out_dir);
std::string PointmapBenchmarkMarkdown(const PointmapBenchmarkResult& result);

}  // namespace rrr
