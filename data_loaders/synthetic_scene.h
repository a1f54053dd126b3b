// data_loaders/synthetic_scene: procedural scenes rendered exactly on the CPU, for tests,
// demos and CPU training.
//
// A scene is a textured box-shaped room holding spheres and boxes (some of which may move from
// frame to frame), seen by a pinhole camera that travels along a smooth closed path with both
// rotation (yaw, pitch, roll) and translation. Every pixel is ray-cast against the analytic
// primitives, so depth is exact up to float32 rounding: the z-depth of the first hit of the ray
// through pixel (u, v) (pixel (u, v) is the point (u, v), no +0.5, as everywhere in rrr).
// Colours are procedural textures of the hit point's world position (checkers and stripes per
// surface), so they are consistent across views. Optional distractor frames show a different
// room (another seed) and are flagged `distractor`.
//
// Everything is a deterministic function of the options (including the seed): the random
// numbers come from std::mt19937_64 mapped to [0, 1) by bit arithmetic, not by the
// implementation-defined std:: distributions.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "data_loaders/frame.h"
#include "data_loaders/registry.h"
#include "rrr/core/options.h"

namespace rrr {

struct SyntheticSceneOptions {
  int width = 160;                 // image width in pixels
  int height = 120;                // image height in pixels
  int frames = 24;                 // number of frames of the camera path
  int64_t seed = 0;                // scene and path randomness
  double fov_degrees = 70.0;       // horizontal field of view
  int static_objects = 6;          // spheres and boxes standing in the room
  int moving_objects = 0;          // spheres that move between frames (frames become dynamic)
  int distractor_every = 0;        // every k-th frame (k > 0) shows another room; 0 = none
  double path_radius = 0.8;        // radius of the camera path around the room centre (m)
  double path_step_degrees = 5.0;  // how far along the circular path the camera moves per frame
  double room_half_size = 4.0;     // room is [-s, s]^2 x [0, 3] metres
  // Play the sequence backwards: frame i shows frame frames-1-i of the forward sequence (camera,
  // moving objects and distractors alike), so the camera circles the room the other way round.
  bool reverse = false;

  void Visit(OptionVisitor& v);
  void Check() const;  // InputError naming the field
};

// One rendered scene: frame i is Render(i); Pose(i) and Intrinsics() are known without rendering.
class SyntheticScene {
 public:
  explicit SyntheticScene(const SyntheticSceneOptions& options);
  ~SyntheticScene();
  SyntheticScene(SyntheticScene&&) noexcept;
  SyntheticScene& operator=(SyntheticScene&&) noexcept;

  const SyntheticSceneOptions& options() const { return options_; }
  int num_frames() const { return options_.frames; }
  PinholeIntrinsics Intrinsics() const;
  Rigid3 Pose(int frame) const;  // world_from_cam, OpenCV axes
  bool IsDistractor(int frame) const;

  // Image, exact z-depth, validity (every pixel hits the room, so all valid), dynamic mask of
  // the moving objects, pose, intrinsics; metric = true, timestamp = frame / 10 s.
  Frame Render(int frame) const;

  // Distance t along the ray origin + t * direction (direction need not be unit) to the first
  // surface of the scene at frame `frame`; +inf if nothing is hit. Exposed so tests can decide
  // visibility from the true geometry.
  double CastRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, int frame) const;

  struct Geometry;  // the primitives (opaque; defined in the .cpp)

 private:
  SyntheticSceneOptions options_;
  std::unique_ptr<Geometry> geometry_;             // the scene
  std::unique_ptr<Geometry> distractor_geometry_;  // the other room of distractor frames
  // The frame of the forward sequence that frame `frame` shows (options_.reverse).
  int ForwardFrame(int frame) const { return options_.reverse ? options_.frames - 1 - frame : frame; }
};

// The scene as a sequence (frames rendered lazily, on LoadFrame).
SequencePtr MakeSyntheticSequence(const SyntheticSceneOptions& options, const std::string& name = "synthetic");

// Renders every frame and writes the sequence in the frame-folder layout (frame_folder.h):
// color/, depth/, camera/ and trajectory.tum under `out_dir`. Returns the number of frames.
int WriteSyntheticSequence(const SyntheticSceneOptions& options, const std::string& out_dir);

// Registers "synthetic": sequences "scene_000" ... generated on the fly (no root needed; root
// is ignored). Params: scenes=N (default 4; scene k uses seed base_seed + k), frames, width,
// height, seed, moving_objects, distractor_every, reverse (0 or 1).
void RegisterSyntheticDataset(DatasetRegistry& registry);

}  // namespace rrr
