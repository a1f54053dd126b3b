// rrr/export/output_folder: reads back the per-frame files of an `rrr reconstruct` output folder
// (docs/outputs.md): camera/NNNNNN.npz (pose c2w 4x4, intrinsics 3x3), depth/ and conf/NNNNNN.npy,
// color/NNNNNN.png. Poses come from trajectory.tum when it holds a line per frame (written with the
// shortest decimal that reads back exactly, where the npz holds float32), checked against the npz
// pose. Every file is validated (shapes, dtypes, finite values, a rotation, sizes that
// agree); an error names the file and the field.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "rrr/geometry/camera.h"
#include "rrr/geometry/rigid3.h"
#include "rrr/io/pil_resize.h"  // Image8
#include "rrr/io/trajectory_io.h"

namespace rrr {

struct OutputFrame {
  int64_t index = 0;  // the output index (NNNNNN)
  std::string stem;   // "NNNNNN"
  Rigid3 world_from_cam;
  PinholeIntrinsics intrinsics;
  int width = 0, height = 0;  // of the network image (from depth/, else color/)
  std::vector<float> depth;   // (height, width) z-depth; empty when not read or absent
  std::vector<float> confidence;
  Image8 color;  // RGB; empty (0 x 0) when not read or absent
};

// Writes a camera/NNNNNN.npz as `rrr reconstruct` does (atomic): `pose` float32 (4, 4) world_from_cam,
// `intrinsics` float32 (3, 3). OutputFolder::Read reads it back.
void WriteCameraFile(const std::string& path, const Rigid3& world_from_cam, const PinholeIntrinsics& intrinsics);

// What keyframes.json says of the accepted frames, by output index.
struct RunEvents {
  std::set<int64_t> keyframes;          // frames admitted to the keyframe bank
  std::vector<int64_t> rejected_after;  // per frame the gate rejected: the last accepted frame before it (-1: none)
};
// `dir`/keyframes.json's events; empty when the file is absent (a run still going); InputError naming
// the file when it is not the JSON rrr writes.
RunEvents ReadRunEvents(const std::string& dir);

class OutputFolder {
 public:
  // Lists camera/NNNNNN.npz; they must be numbered 0 .. N-1 without a gap (an InputError names the
  // first one missing). A folder without camera files is an InputError. `frames` >= 0: exactly the
  // first `frames` frames (the writer's own, whatever an earlier run into the folder left after them).
  explicit OutputFolder(const std::string& dir, int64_t frames = -1);

  const std::string& dir() const { return dir_; }
  int64_t size() const { return count_; }
  bool has_depth() const;  // depth/ and conf/ hold a file for frame 0
  bool has_color() const;  // color/ holds a file for frame 0

  // Frame `index`'s camera, and its depth + confidence and colour when asked for and present. A frame
  // whose depth is asked for and present for frame 0 but missing for it is an InputError.
  OutputFrame Read(int64_t index, bool depth, bool color) const;

  // The frame's image size from color/'s PNG header (else the depth map's shape), without decoding
  // the image; (0, 0) when the frame has neither.
  std::pair<int, int> ImageSize(int64_t index) const;

  std::string CameraPath(int64_t index) const;
  std::string DepthPath(int64_t index) const;
  std::string ConfidencePath(int64_t index) const;
  std::string ColorPath(int64_t index) const;

 private:
  std::string dir_;
  int64_t count_ = 0;
  std::vector<Rigid3> tum_poses_;  // from trajectory.tum, one per frame; empty: the npz poses
};

}  // namespace rrr
