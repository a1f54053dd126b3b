// tests/export/plane_folder: the plane scene (plane_scene.h) written as an output folder of `rrr
// reconstruct` in the true formats -- camera/*.npz, depth/ and conf/*.npy, color/*.png,
// trajectory.tum -- for the exporter and viewer tests.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include "rrr/export/output_folder.h"
#include "rrr/geometry/trajectory.h"
#include "rrr/io/image_io.h"
#include "rrr/io/npy.h"
#include "rrr/io/trajectory_io.h"
#include "tests/export/plane_scene.h"

namespace rrr::test {

inline std::string Stem(int k) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%06d", k);
  return buf;
}

// The scene's frames as `rrr reconstruct` writes them.
inline void WriteFolder(const std::filesystem::path& dir, const PlaneScene& scene) {
  for (const char* sub : {"camera", "depth", "conf", "color"}) std::filesystem::create_directories(dir / sub);
  Trajectory trajectory;
  for (size_t k = 0; k < scene.depth.size(); ++k) {
    const int i = static_cast<int>(k);
    const Rigid3& pose = scene.world_from_cam[k];
    WriteCameraFile((dir / "camera" / (Stem(i) + ".npz")).string(), pose, scene.intrinsics);
    WriteNpy((dir / "depth" / (Stem(i) + ".npy")).string(),
             MakeNpyFloat32({scene.height, scene.width}, scene.depth[k].data()));
    WriteNpy((dir / "conf" / (Stem(i) + ".npy")).string(),
             MakeNpyFloat32({scene.height, scene.width}, scene.confidence[k].data()));
    Image8 image(scene.width, scene.height, 3);
    image.pixels = scene.rgb[k];
    WriteImage8((dir / "color" / (Stem(i) + ".png")).string(), image);
    trajectory.timestamps.push_back(static_cast<double>(k));
    trajectory.world_from_cam.push_back(pose);
  }
  WriteTumTrajectory((dir / "trajectory.tum").string(), trajectory);
}

}  // namespace rrr::test
