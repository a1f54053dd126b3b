// data_loaders/readers/hypersim: reader for HyperSim (apple/ml-hypersim), registry name "hypersim".
//
// Layout under the root (the official release; docs/datasets.md section 5):
//   metadata_camera_parameters.csv                      M_proj_*, image size, meters scale per scene
//   metadata_images_split_scene_v1.csv                  official split (only for split train/val/test)
//   <scene ai_VVV_NNN>/_detail/metadata_scene.csv       meters_per_asset_unit (optional)
//   <scene>/_detail/cam_XX/camera_keyframe_orientations.hdf5   (N,3,3) c2w rotations, OpenGL axes
//   <scene>/_detail/cam_XX/camera_keyframe_positions.hdf5      (N,3) camera centres, asset units
//   <scene>/images/scene_cam_XX_geometry_hdf5/frame.IIII.depth_meters.hdf5   ray distance, metres
//   <scene>/images/scene_cam_XX_geometry_hdf5/frame.IIII.render_entity_id.hdf5  -1 = no geometry (optional)
//   <scene>/images/scene_cam_XX_final_preview/frame.IIII.tonemap.jpg   colour preview, or
//   <scene>/images/scene_cam_XX_final_hdf5/frame.IIII.color.hdf5       linear HDR colour
// One sequence per camera trajectory, named "<scene>/cam_XX"; its frames are the frame ids IIII
// that have a depth file, in increasing order; the frame id is the row of the keyframe arrays.
//
// Conversions (data_loaders/conversions*.h):
//   * depth: HDF5 dataset "dataset" (float16 in the release) is the Euclidean distance from the
//     camera centre -> z-depth with ZDepthFromRayDistanceMap; NaN and render_entity_id == -1 -> 0.
//   * intrinsics: HyperSimIntrinsicsFromProjection(M_proj, W, H) (HyperSim's pixel centres are at
//     +0.5, so cx = (1 - M02) W/2 - 0.5 in rrr's integer-centre convention).
//   * pose: R_gl from the orientations file -> OpenCvFromOpenGlCamera; positions times
//     meters_per_asset_unit (metadata_scene.csv, else the CSV column
//     settings_units_info_meters_scale).
//   * colour: tonemap.jpg when present, else the HDR colour tone-mapped by TonemapHyperSimColor.
// Assumptions: tilt-shift scenes (M01, M02, M12, M21, M31 not 0) are kept and approximated by a
// pinhole camera (CUT3R drops scenes with non-zero skew); the skew is logged at debug level.
// Splits: "all" (every scene, as CUT3R trains) or "train" / "val" / "test" from the official split
// file (scenes whose split_partition_name matches). Static, metric.
#pragma once

#include <string>

#include <Eigen/Core>

#include "data_loaders/registry.h"

namespace rrr {

void RegisterHyperSim(DatasetRegistry& registry);

// The row of metadata_camera_parameters.csv for one scene.
struct HyperSimSceneCamera {
  int width = 0, height = 0;
  double meters_per_asset_unit = 0.0;
  Eigen::Matrix4d m_proj = Eigen::Matrix4d::Zero();
};
// InputError naming the file when the scene has no row or a field is malformed.
HyperSimSceneCamera ReadHyperSimSceneCamera(const std::string& csv_path, const std::string& scene);

}  // namespace rrr
