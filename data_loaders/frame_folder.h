// data_loaders/frame_folder: the per-frame folder layout shared by `rrr synth`, `rrr reconstruct`,
// the official R^3 demo and CUT3R:
//
//   <dir>/color/NNNNNN.png    8-bit RGB
//   <dir>/depth/NNNNNN.npy    float32 H x W z-depth (0 = invalid)
//   <dir>/camera/NNNNNN.npz   `pose` float32 4x4 world_from_cam (camera-to-world, OpenCV axes),
//                             `intrinsics` float32 3x3 pinhole K in pixels of the colour image
//   <dir>/trajectory.tum      "timestamp tx ty tz qx qy qz qw" per frame, camera-to-world
//
// NNNNNN is the 0-based frame index, zero-padded to 6 digits. The reader ("frame_folder" in the
// registry) takes a root that is either one such folder or a folder of them (one sequence each).
#pragma once

#include <string>
#include <vector>

#include "data_loaders/frame.h"
#include "data_loaders/registry.h"

namespace rrr {

// Writes frame `index` (image, depth, camera) into `dir`, creating the sub-folders. Every file is
// written atomically. A frame without depth writes no depth file.
void WriteFrameToFolder(const std::string& dir, int64_t index, const Frame& frame);
// Writes trajectory.tum from the frames' timestamps and poses (atomic).
void WriteFolderTrajectory(const std::string& dir, const std::vector<double>& timestamps,
                           const std::vector<Rigid3>& world_from_cam);

// "000012"
std::string FrameFileStem(int64_t index);

// Opens one frame folder as a sequence: frames are the color/*.png files in index order; camera
// files are read when the sequence is opened (poses and intrinsics are known up front), images
// and depth on LoadFrame. Missing camera files, or a trajectory.tum whose pose count differs,
// are InputErrors naming the file.
SequencePtr OpenFrameFolder(const std::string& dir, const std::string& name = "");

void RegisterFrameFolderDataset(DatasetRegistry& registry);

}  // namespace rrr
