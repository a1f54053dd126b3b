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
#include <vector>

#include "rrr/export/gltf_scene.h"
#include "rrr/export/output_folder.h"
#include "rrr/export/track_fusion.h"

namespace rrr {

enum class ColmapFormat { kText, kBinary };           // text (cameras.txt ...), binary (cameras.bin ...)
const std::vector<std::string>& ColmapFormatNames();  // in enumerator order

// What `rrr convert` makes (--to).
enum class ExportTarget { kColmap, kNerfstudio, kPly, kGlb };  // colmap, nerfstudio, ply, glb
const std::vector<std::string>& ExportTargetNames();           // in enumerator order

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

// How the hand-off files are made: one set of options, which `rrr reconstruct` holds as output.* and
// `rrr convert` as its --set names (visited flat: colmap_format, colmap_tracks.*, point_*, glb_scene.*).
struct HandOffOptions {
  ColmapFormat colmap_format = ColmapFormat::kText;
  TrackFusionOptions colmap_tracks;        // how the COLMAP points and their tracks are fused
  double point_confidence_quantile = 0.5;  // points.ply: per frame, keep pixels whose confidence is >= this quantile
  int point_stride = 2;                    // points.ply: unproject every N-th pixel in x and y
  GltfSceneOptions glb_scene;              // what scene.glb holds
  void Visit(OptionVisitor& v);
  void Check(const std::string& prefix) const;  // errors name "<prefix><field>"
};

// `rrr convert`: one exporter run on a finished (or stopped) output folder.
struct ConvertOptions {
  ExportTarget to = ExportTarget::kPly;
  std::string out;          // default: IN/colmap, IN/transforms.json, IN/points.ply, IN/scene.glb
  HandOffOptions hand_off;  // the tunables, as the run's output.* had them by default
  void Visit(OptionVisitor& v) { hand_off.Visit(v); }
  void Check() const { hand_off.Check(""); }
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
