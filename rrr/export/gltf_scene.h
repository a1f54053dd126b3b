// rrr/export/gltf_scene: scene.glb, a binary glTF 2.0 file any glTF viewer opens (Blender, three.js,
// Windows 3D Viewer, https://gltf-viewer.donmccurdy.com): the coloured point cloud, a frustum per
// camera and the trajectory, from an output folder's points.ply, camera/ and trajectory.tum.
//
// glTF's axes are right-handed with +y up; rrr's world is the first camera's OpenCV frame (y down,
// z forward), so the root node turns the scene by 180 degrees about x and the first camera looks
// along -z, as a glTF camera does. Units are the model's. The points are subsampled evenly to
// `max_points`; frustums (depth: `frustum_size` x the largest extent of the camera path, or of the
// points when the cameras barely move) for at most `max_frustums` cameras, keyframes green, the
// others blue; the trajectory orange. Points and lines use KHR_materials_unlit (their colours are
// not lit). Layout: 12-byte header, a JSON chunk and a BIN chunk, each padded to 4 bytes.
#pragma once

#include <cstdint>
#include <string>

#include "rrr/core/options.h"
#include "rrr/export/output_folder.h"

namespace rrr {

struct GltfSceneOptions {
  int64_t max_points = 2000000;  // points.ply subsampled evenly to at most this many
  int max_frustums = 500;        // cameras drawn (every k-th beyond that)
  double frustum_size = 0.03;    // frustum depth as a fraction of the scene's extent
  void Visit(OptionVisitor& v);
  void Check(const std::string& prefix = "") const;
};

struct GltfSceneSummary {
  int64_t points = 0, frustums = 0, bytes = 0;
};

// Writes `path` atomically. The folder needs camera/ (and trajectory.tum for exact poses); points.ply
// is optional (a scene of cameras only), keyframes.json colours the keyframes.
GltfSceneSummary ExportGltfScene(const OutputFolder& folder, const std::string& path,
                                 const GltfSceneOptions& options = {});

}  // namespace rrr
