// rrr/geometry/rgbd_alignment: dense RGB-D alignment of two frames with metric depth -- the relative
// pose that makes the reference frame's back-projected pixels land, in the target frame, on the same
// intensity and the same depth (a photometric and a depth residual per pixel, the "hybrid" term of
// dense RGB-D odometry). Gauss-Newton on SE(3), coarse to fine over an image pyramid, Huber weights,
// from an initial pose (the network's edge in metres). Used by the reconstructor to measure a pair
// edge against sensor depth (stream.metric.align_edges, docs/streaming.md "Metric scale").
// Eigen only; pixel (u, v) is the point (u, v), as everywhere in rrr.
#pragma once

#include <vector>

#include "rrr/geometry/camera.h"
#include "rrr/geometry/rigid3.h"

namespace rrr {

// One frame: grey levels in [0, 1] and metric z-depth (metres; 0 or non-finite = no depth), both
// width x height, row-major.
struct RgbdView {
  int width = 0, height = 0;
  const float* gray = nullptr;
  const float* depth = nullptr;
  PinholeIntrinsics intrinsics;
};

struct RgbdAlignmentOptions {
  int levels = 3;                 // pyramid levels (each halves the size)
  int iterations = 12;            // Gauss-Newton iterations per level at most
  double depth_weight = 1.0;      // weight of the relative depth residual against the grey-level one
  // Weight of the grey-level residual on the halved levels. Fine textures alias when halved and pull
  // a coarse descent into a wrong minimum; on the synthetic scenes, depth alone there recovers twice as
  // many starts 6-9 degrees off (12 of 20 against 6).
  double coarse_gray_weight = 0.0;
  double huber_gray = 0.05;       // Huber threshold of the grey-level residual
  double huber_depth = 0.02;      // Huber threshold of the relative depth residual
  // Correspondences whose relative depth residual exceeds depth_gate * 2^level are left out of a
  // level's iteration (occluded, or not aligned yet at a coarse level).
  double depth_gate = 0.05;
  // A pixel agrees when it lands on a depth within inlier_depth of its own (relative) and on a grey
  // level within inlier_gray: depth alone agrees on a plane for any shift along it, and a periodic
  // texture on that plane (a chequered floor) leaves minima a period apart.
  double inlier_depth = 0.03;
  double inlier_gray = 0.1;
  double min_depth = 1e-3;        // metres
  double stop_step = 1e-5;        // update norm (radians / metres) that ends a level
  // Weight, per residual, of the pose's departure from the pose its pass started from (metres and
  // radians, squared): keeps directions the images leave unconstrained near the start.
  double prior_weight = 1e-3;
  int final_passes = 3;  // passes at full resolution after the pyramid's, each re-centring that pull
  // Starts of the descent: the initial pose with its translation times each factor (0: the rotation
  // alone). Each is descended over the coarse levels, the two that agree best (overlap) at full
  // resolution, and the better result wins.
  std::vector<double> length_starts = {1.0, 0.0, 0.5, 2.0};
};

struct RgbdAlignment {
  Rigid3 target_from_reference;  // the aligned pose (the initial one when nothing could be aligned)
  // Of the reference pixels with depth at full resolution: the share that agrees (inlier_depth,
  // inlier_gray), and the grey-level RMS residual of those.
  double overlap = 0.0;
  double gray_rmse = 0.0;
  int iterations = 0;  // Gauss-Newton iterations over all levels and starts
};

// From the initial pose with each of options.length_starts.
RgbdAlignment AlignRgbd(const RgbdView& reference, const RgbdView& target, const Rigid3& initial_target_from_reference,
                        const RgbdAlignmentOptions& options = {});
// From each of `starts` (target_from_reference); the best agreement wins. `starts` must not be empty.
RgbdAlignment AlignRgbd(const RgbdView& reference, const RgbdView& target, const std::vector<Rigid3>& starts,
                        const RgbdAlignmentOptions& options = {});
// One alignment of a batch: two views and the starts of the descent.
struct RgbdAlignmentTask {
  RgbdView reference, target;
  std::vector<Rigid3> starts;
};
// Each task aligned as AlignRgbd(reference, target, starts, options), on up to `threads` threads (the
// calling one among them); the results in the tasks' order, the same for any thread count.
std::vector<RgbdAlignment> AlignRgbdTasks(const std::vector<RgbdAlignmentTask>& tasks, int threads,
                                          const RgbdAlignmentOptions& options = {});

// The initial pose with its translation times each of options.length_starts.
std::vector<Rigid3> LengthStarts(const Rigid3& initial, const RgbdAlignmentOptions& options);

// Grey levels in [0, 1] of an interleaved 8-bit image (1 or 3 channels; Rec. 601 weights).
std::vector<float> GrayLevels(const unsigned char* pixels, int width, int height, int channels);

}  // namespace rrr
