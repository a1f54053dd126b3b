// data_loaders/eval_readers/tum_rgbd: readers for TUM RGB-D ("tum_rgbd") and Bonn RGB-D Dynamic
// ("bonn"), which share the TUM file format.
//
// Layout under the root: one folder per sequence (e.g. rgbd_dataset_freiburg3_walking_xyz,
// rgbd_bonn_balloon2) holding rgb.txt and depth.txt ("timestamp path" lines, '#' comments),
// groundtruth.txt ("timestamp tx ty tz qx qy qz qw", c2w), rgb/<ts>.png and depth/<ts>.png.
// Each rgb frame is associated with the nearest depth and ground-truth timestamps within
// `max_dt` seconds (default 0.02, as prepare_tum.py); frames without both are dropped. Pose
// = the nearest ground-truth pose, not interpolated (the peers' rule).
//
// Conversions: depth DepthFromUint16(kTumDepthUnit) (value / 5000 m, 0 = invalid). Poses are used
// as stored (TUM ground truth is the optical centre's c2w). Intrinsics are not in the files: TUM
// uses the published per-sensor values chosen by "freiburg1/2/3" in the sequence name
// (fr1 517.3 516.5 318.6 255.3, fr2 520.9 521.0 325.1 249.7, fr3 535.4 539.2 320.1 247.6);
// Bonn uses fx 542.822841, fy 542.576870, cx 315.593520, cy 237.756098 (docs/datasets.md marks
// these "(verify)"; assumed as CUT3R's eval uses them). Assumption for Bonn: groundtruth.txt is
// used directly as the camera pose, as MonST3R / CUT3R do (the raw Bonn ground truth is the
// marker body; the peers apply no hand-eye correction).
//
// Evaluation subsets (params): first=N (skip N associated frames), stride=S, max_frames=M
// (0 = all). Defaults are the peers' subsets: TUM stride 3, 90 frames (prepare_tum.py); Bonn
// frames [30:140] (first 30, 110 frames, prepare_bonn.py). Also: max_dt=seconds.
// Dynamic, metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterTumRgbd(DatasetRegistry& registry);
void RegisterBonn(DatasetRegistry& registry);

}  // namespace rrr
