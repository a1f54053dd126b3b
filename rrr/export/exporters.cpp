// rrr/export/exporters: see exporters.h.
#include "rrr/export/exporters.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/export/frame_points.h"
#include "rrr/io/colmap_model.h"
#include "rrr/io/ply.h"

namespace rrr {
namespace fs = std::filesystem;

const std::vector<std::string>& ColmapFormatNames() {
  static const std::vector<std::string> names = {"text", "binary"};
  return names;
}

const std::vector<std::string>& ExportTargetNames() {
  static const std::vector<std::string> names = {"colmap", "nerfstudio", "ply", "glb"};
  return names;
}

TrackFusionSummary ExportColmap(const OutputFolder& folder, const std::string& out_dir,
                                const TrackFusionOptions& tracks, ColmapFormat format) {
  if (!folder.has_depth()) {
    throw InputError(folder.dir(), "depth/", "no depth maps (the run had output.depth off)",
                     "depth/ and conf/NNNNNN.npy: the tracks are built from them");
  }
  TrackFusion fusion(tracks);
  std::vector<std::string> names;
  for (int64_t i = 0; i < folder.size(); ++i) {
    const OutputFrame f = folder.Read(i, true, true);
    if (f.depth.empty()) throw InputError(folder.DepthPath(i), "", "missing", "a depth map for every camera file");
    TrackFusionFrame frame;
    frame.world_from_cam = f.world_from_cam;
    frame.intrinsics = f.intrinsics;
    frame.width = f.width;
    frame.height = f.height;
    frame.depth = f.depth.data();
    frame.confidence = f.confidence.data();
    frame.rgb = f.color.pixels.empty() ? nullptr : f.color.pixels.data();
    fusion.AddFrame(frame);
    names.push_back(f.stem + ".png");
  }
  TrackFusionSummary summary;
  const ColmapModel model = fusion.Finish(names, &summary);
  CreateDirectories(out_dir);
  if (format == ColmapFormat::kBinary) {
    WriteColmapModelBinary(out_dir, model);
  } else {
    WriteColmapModelText(out_dir, model);
  }
  return summary;
}

Eigen::Matrix4d OpenGlFromOpenCvCameraToWorld(const Eigen::Matrix4d& world_from_cam) {
  Eigen::Matrix4d gl = world_from_cam;
  gl.col(1) = -gl.col(1);
  gl.col(2) = -gl.col(2);
  return gl;
}

namespace {

// `target` relative to the folder `base` (both made absolute), with forward slashes.
std::string RelativePath(const std::string& target, const fs::path& base) {
  return fs::absolute(target)
      .lexically_normal()
      .lexically_relative(fs::absolute(base).lexically_normal())
      .generic_string();
}

}  // namespace

int64_t ExportNerfstudio(const OutputFolder& folder, const std::string& path) {
  if (!folder.has_color()) {
    throw InputError(folder.dir(), "color/", "no images (the run had output.color off)",
                     "color/NNNNNN.png: nerfstudio trains on them");
  }
  const fs::path base = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
  const bool depth = folder.has_depth();
  nlohmann::json frames = nlohmann::json::array();
  for (int64_t i = 0; i < folder.size(); ++i) {
    if (!fs::exists(folder.ColorPath(i)))
      throw InputError(folder.ColorPath(i), "", "missing", "an image for every camera file");
    const OutputFrame f = folder.Read(i, false, false);
    const auto [width, height] = folder.ImageSize(i);  // from the PNG header: no image is decoded
    const Eigen::Matrix4d gl = OpenGlFromOpenCvCameraToWorld(f.world_from_cam.Matrix());
    nlohmann::json matrix = nlohmann::json::array();
    // + 0.0: a negated zero is written as 0, not -0.
    for (int r = 0; r < 4; ++r) matrix.push_back({gl(r, 0) + 0.0, gl(r, 1) + 0.0, gl(r, 2) + 0.0, gl(r, 3) + 0.0});
    nlohmann::json frame = {{"file_path", RelativePath(folder.ColorPath(i), base)},
                            {"fl_x", f.intrinsics.fx},
                            {"fl_y", f.intrinsics.fy},
                            {"cx", f.intrinsics.cx + 0.5},
                            {"cy", f.intrinsics.cy + 0.5},
                            {"w", width},
                            {"h", height},
                            {"transform_matrix", matrix}};
    if (depth) frame["depth_file_path"] = RelativePath(folder.DepthPath(i), base);
    frames.push_back(frame);
  }
  nlohmann::json out = {{"camera_model", "OPENCV"}, {"frames", frames}};
  const fs::path ply = fs::path(folder.dir()) / "points.ply";
  if (fs::exists(ply)) out["ply_file_path"] = RelativePath(ply.string(), base);
  WriteFileAtomic(path, out.dump(2) + "\n");
  return folder.size();
}

int64_t ExportPointCloud(const OutputFolder& folder, const std::string& path, double confidence_quantile, int stride) {
  RequireOption(confidence_quantile >= 0.0 && confidence_quantile < 1.0, "confidence_quantile", "out of range",
                "a value in [0, 1)");
  RequireOption(stride >= 1, "stride", "must be at least 1", "an integer >= 1");
  if (!folder.has_depth()) {
    throw InputError(folder.dir(), "depth/", "no depth maps (the run had output.depth off)",
                     "depth/ and conf/NNNNNN.npy: the points are their unprojections");
  }
  PlyStreamWriter ply(path, true, true);
  for (int64_t i = 0; i < folder.size(); ++i) {
    const OutputFrame f = folder.Read(i, true, true);
    if (f.depth.empty()) throw InputError(folder.DepthPath(i), "", "missing", "a depth map for every camera file");
    ForEachConfidentPoint(
        f.depth.data(), f.confidence.data(), f.color.pixels.empty() ? nullptr : f.color.pixels.data(), f.width,
        f.height, f.intrinsics, f.world_from_cam, confidence_quantile, stride,
        [&](const Eigen::Vector3d& x, const std::array<uint8_t, 3>& rgb, float c) { ply.Add(x, rgb, c); });
  }
  const int64_t count = ply.count();
  ply.Finish();
  return count;
}

void HandOffOptions::Visit(OptionVisitor& v) {
  v.EnumField("colmap_format", colmap_format, ColmapFormatNames(),
              "text (cameras.txt ...) or binary (cameras.bin ...)");
  v.Section("colmap_tracks", colmap_tracks, "fusion of the COLMAP points and their tracks");
  v.Field("point_confidence_quantile", point_confidence_quantile,
          "points.ply: per frame, keep pixels whose confidence is at least this quantile (0 keeps all)");
  v.Field("point_stride", point_stride, "points.ply: unproject every N-th pixel in x and y");
  v.Section("glb_scene", glb_scene, "what scene.glb holds");
}

void HandOffOptions::Check(const std::string& prefix) const {
  colmap_tracks.Check(prefix + "colmap_tracks.");
  glb_scene.Check(prefix + "glb_scene.");
  RequireOption(point_confidence_quantile >= 0.0 && point_confidence_quantile < 1.0,
                prefix + "point_confidence_quantile", "out of range", "a value in [0, 1)");
  RequireOption(point_stride >= 1, prefix + "point_stride", "must be at least 1", "an integer >= 1");
}

ConvertResult ConvertOutputFolder(const std::string& in_dir, ConvertOptions options) {
  options.Check();
  const OutputFolder folder(in_dir);
  ConvertResult r;
  r.frames = folder.size();
  const fs::path in(in_dir);
  switch (options.to) {
    case ExportTarget::kColmap:
      r.path = options.out.empty() ? (in / "colmap").string() : options.out;
      r.tracks = ExportColmap(folder, r.path, options.hand_off.colmap_tracks, options.hand_off.colmap_format);
      r.points = r.tracks.points;
      break;
    case ExportTarget::kNerfstudio:
      r.path = options.out.empty() ? (in / "transforms.json").string() : options.out;
      ExportNerfstudio(folder, r.path);
      break;
    case ExportTarget::kGlb: {
      r.path = options.out.empty() ? (in / "scene.glb").string() : options.out;
      const GltfSceneSummary glb = ExportGltfScene(folder, r.path, options.hand_off.glb_scene);
      r.points = glb.points;
      r.bytes = glb.bytes;
      break;
    }
    case ExportTarget::kPly:
      r.path = options.out.empty() ? (in / "points.ply").string() : options.out;
      r.points =
          ExportPointCloud(folder, r.path, options.hand_off.point_confidence_quantile, options.hand_off.point_stride);
      break;
  }
  return r;
}

}  // namespace rrr
