// rrr/export/exporters: files for the next tool, made from the per-frame files of an output folder
// (docs/outputs.md). `rrr reconstruct` writes them at the end of a run; `rrr convert` makes them
// afterwards from a finished (or stopped) folder.
//   colmap/      a COLMAP model whose points carry tracks (track_fusion.h), text or binary
//   transforms.json  nerfstudio's camera file (OpenGL camera axes, per-frame intrinsics)
//   points.ply   the coloured point cloud of the confident pixels
//   scene.glb    points, camera frustums and trajectory as a glTF scene (gltf_scene.h)
#pragma once

#include <cstdint>
#include <string>

#include "rrr/export/gltf_scene.h"
#include "rrr/export/output_folder.h"
#include "rrr/export/track_fusion.h"

namespace rrr {

enum class ColmapFormat { kText, kBinary };
// "text" / "binary"; InputError naming `field` otherwise.
ColmapFormat ParseColmapFormat(const std::string& name, const std::string& field);

// The tracked COLMAP model of the folder's frames (which need depth/ and conf/), written atomically
// into `out_dir` (created). Image names are NNNNNN.png (the files of color/).
TrackFusionSummary ExportColmap(const OutputFolder& folder, const std::string& out_dir,
                                const TrackFusionOptions& tracks, ColmapFormat format);

// nerfstudio's transforms.json at `path` (atomic): camera_model OPENCV (no distortion), per frame
// file_path (color/), depth_file_path (depth/, model units: nerfstudio's depth_unit_scale_factor 1),
// fl_x fl_y cx cy w h in nerfstudio's pixel-centre convention (cx + 0.5), transform_matrix = the
// c2w pose with the camera's y and z axes negated (OpenCV -> OpenGL camera axes); ply_file_path
// when the folder has points.ply. Paths are relative to the file's folder. Returns the frame count.
int64_t ExportNerfstudio(const OutputFolder& folder, const std::string& path);

// points.ply (binary, x y z, RGB, confidence) from every `stride`-th pixel in x and y whose
// confidence is at least the frame's `confidence_quantile` quantile, as the writer makes it without
// voxels. Returns the point count.
int64_t ExportPointCloud(const OutputFolder& folder, const std::string& path, double confidence_quantile, int stride);

// `rrr convert`: one exporter run on a finished (or stopped) output folder.
struct ConvertOptions {
  std::string to;   // colmap | nerfstudio | ply | glb
  std::string out;  // default: IN/colmap, IN/transforms.json, IN/points.ply, IN/scene.glb
  std::string colmap_format = "text";
  TrackFusionOptions colmap_tracks;
  double point_confidence_quantile = 0.5;
  int point_stride = 2;
  GltfSceneOptions glb_scene;    // as output.glb_scene of rrr reconstruct
  void Visit(OptionVisitor& v);  // the tunables (colmap_format, colmap_tracks.*, point_*, glb_scene.*)
  void Check() const;
};

struct ConvertResult {
  std::string path;  // what was written
  int64_t frames = 0, points = 0, bytes = 0;
  TrackFusionSummary tracks;  // colmap
};

ConvertResult ConvertOutputFolder(const std::string& in_dir, ConvertOptions options);

// The OpenGL-camera c2w of nerfstudio / NeRF from an OpenCV-camera c2w (x right, y down, z forward).
Eigen::Matrix4d OpenGlFromOpenCvCameraToWorld(const Eigen::Matrix4d& world_from_cam);

}  // namespace rrr
