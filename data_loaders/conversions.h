// data_loaders/conversions: every dataset-specific encoding turned into the common
// representation (frame.h), each in one named, tested place.
//
// Readers never scale, flip or invert inline; they call one of these, so a unit or axis bug is
// fixed once and every reader that shares the encoding is covered by the same test. Facts and
// sources per dataset: docs/datasets.md. Training-only encodings that only one reader uses may
// live in conversions_extra.h instead; a conversion exists in exactly one of the two.
//
// Output depth maps are CV_32FC1 z-depth with 0 = invalid (non-finite, negative, and the
// dataset's invalid codes all become 0).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "rrr/geometry/camera.h"
#include "rrr/geometry/rigid3.h"

namespace rrr {

// ---- Depth units --------------------------------------------------------------------------

// Metres per stored unit of the common integer depth encodings.
constexpr double kMillimetre = 1e-3;             // ScanNet, ARKitScenes, 7-Scenes, NRGBD, WildRGBD, ASE
constexpr double kCentimetre = 1e-2;             // Virtual KITTI 2
constexpr double kKittiDepthUnit = 1.0 / 256.0;  // KITTI depth annotations
constexpr double kTumDepthUnit = 1.0 / 5000.0;   // TUM RGB-D, Bonn

// uint16 (CV_16UC1) depth -> float metres: value * metres_per_unit. 0 and every code in
// `invalid_codes` (e.g. 65535 for 7-Scenes, VKITTI2 sky) become 0. InputError(source, ...) when
// `raw` is not CV_16UC1.
cv::Mat DepthFromUint16(const cv::Mat& raw, double metres_per_unit, const std::vector<uint16_t>& invalid_codes = {},
                        const std::string& source = "");

// Mask (CV_8UC1, 255 = set) of the pixels of a uint16 map equal to `code` (e.g. VKITTI2 sky 65535).
cv::Mat MaskOfUint16Code(const cv::Mat& raw, uint16_t code);

// uint16 PNG whose words are IEEE float16 bit patterns (CO3Dv2, Dynamic Replica) -> float32,
// times `scale` (CO3D's scale_adjustment). Non-finite and negative values become 0.
cv::Mat DepthFromFloat16Bits(const cv::Mat& raw, double scale = 1.0, const std::string& source = "");
// The inverse, for writing fixtures and caches: float32 -> uint16 words holding float16 bits.
cv::Mat Float16BitsFromDepth(const cv::Mat& depth);

// Euclidean distance from the camera centre (HyperSim, ASE after unprojection) -> z-depth:
// z = d / |K^-1 (u + offset, v + offset, 1)|. HyperSim uses pixel centres (offset 0.5).
cv::Mat ZDepthFromRayDistanceMap(const cv::Mat& distance, const PinholeIntrinsics& intrinsics,
                                 double pixel_offset = 0.0);

// Stereo disparity in pixels -> depth = focal_times_baseline / disparity; disparity <= 0 or
// non-finite -> 0 (Spring: fx * 0.065 m).
cv::Mat DepthFromDisparity(const cv::Mat& disparity, double focal_times_baseline);

// Sets depth outside [min_depth, max_depth] to 0, in place (e.g. 7-Scenes and NRGBD drop > 10 m).
void ZeroDepthOutsideRange(cv::Mat& depth, double min_depth, double max_depth);

// ---- Camera poses -------------------------------------------------------------------------

// c2w with OpenGL camera axes (x right, y up, z backward: nerfstudio, NRGBD, HyperSim) ->
// c2w with OpenCV axes: world_from_cam * diag(1, -1, -1).
Rigid3 OpenCvFromOpenGlCamera(const Rigid3& world_from_cam_gl);
// A 4x4 c2w matrix with OpenGL axes, as stored in transforms.json / poses.txt.
Rigid3 OpenCvFromOpenGlCamera(const Eigen::Matrix4d& world_from_cam_gl);

// w2c extrinsics (COLMAP, Sintel .cam, VKITTI2, Spring, ARKitScenes, MapFree) -> c2w pose.
// The SE(3) inverse [R^T | -R^T t].
Rigid3 WorldFromCamFromExtrinsic(const Rigid3& cam_from_world);

// TartanAir: c2w of a body frame with x forward, y right, z down (NED) -> c2w of the OpenCV
// camera (x right = body y, y down = body z, z forward = body x). The world frame is unchanged.
Rigid3 OpenCvFromNedCamera(const Rigid3& world_from_body);

// PyTorch3D cameras (CO3Dv2, Dynamic Replica): row-vector convention X_cam = X_world R + T with
// camera axes x left, y up, z forward. Returns the c2w pose in OpenCV axes
// (w2c: R_cv = R^T with rows 0 and 1 negated, t_cv = (-T0, -T1, T2); then inverted).
Rigid3 WorldFromCamFromPyTorch3D(const Eigen::Matrix3d& R, const Eigen::Vector3d& T);

// PyTorch3D NDC intrinsics -> pixels for an image of width x height.
// format "ndc_isotropic": s = min(W, H) / 2 for both axes; "ndc_norm_image_bounds": s = (W/2, H/2).
// f_px = f_ndc * s, c_px = (W/2, H/2) - pp_ndc * s. InputError for another format.
PinholeIntrinsics IntrinsicsFromPyTorch3DNdc(const Eigen::Vector2d& focal_length_ndc,
                                             const Eigen::Vector2d& principal_point_ndc, int width, int height,
                                             const std::string& format, const std::string& source = "");

// COLMAP camera -> pinhole intrinsics in rrr's pixel convention. COLMAP puts the centre of the
// top-left pixel at (0.5, 0.5); rrr at (0, 0), so cx = cx_colmap - 0.5, cy = cy_colmap - 0.5.
// SIMPLE_PINHOLE / PINHOLE are exact; for models with distortion (SIMPLE_RADIAL, RADIAL, OPENCV,
// FULL_OPENCV, OPENCV_FISHEYE, THIN_PRISM_FISHEYE, ...) the pinhole part is returned and
// *has_distortion is set, so the caller can say that the image is not undistorted.
struct ColmapCamera;
PinholeIntrinsics IntrinsicsFromColmapCamera(const ColmapCamera& camera, const std::string& source,
                                             bool* has_distortion = nullptr);

// ---- File encodings -----------------------------------------------------------------------

// Sintel .dpt: float32 tag 202021.25, int32 width, int32 height, width*height float32
// row-major (little-endian). InputError naming the file for a bad tag, size or length.
cv::Mat ReadSintelDepth(const std::string& path);
void WriteSintelDepth(const std::string& path, const cv::Mat& depth);  // atomic

// Sintel .cam: float32 tag, 9 float64 K (row-major), 12 float64 3x4 w2c [R | t] (row-major).
struct SintelCamera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Rigid3 cam_from_world;  // as stored (w2c); the pose is WorldFromCamFromExtrinsic(cam_from_world)
};
SintelCamera ReadSintelCamera(const std::string& path);
void WriteSintelCamera(const std::string& path, const SintelCamera& camera);  // atomic

// ETH3D ground-truth depth: raw little-endian float32 H x W, no header (files named *.JPG).
// The file size must be exactly width * height * 4. Invalid values (0, inf) become 0.
cv::Mat ReadRawFloat32Depth(const std::string& path, int width, int height);

// ---- HDF5 (HyperSim, Spring) --------------------------------------------------------------

// One numeric HDF5 dataset, converted to double by the HDF5 library whatever its stored type.
struct Hdf5Array {
  std::vector<int64_t> shape;
  std::vector<double> values;  // row-major (C order, as HDF5 stores it)
  int64_t size() const;
};
// Reads dataset `dataset_name` ("dataset" for HyperSim, "disparity" for Spring .dsp5). InputError
// naming the file and dataset when it cannot be opened, is not numeric or is too large.
// Thread-safe (HDF5 calls are serialised: Debian's HDF5 is not built thread-safe).
Hdf5Array ReadHdf5Dataset(const std::string& path, const std::string& dataset_name);
// A 2D array (or 3D with a trailing size-1 axis) as a CV_32FC1 Mat; InputError otherwise.
cv::Mat Hdf5ArrayToMat(const Hdf5Array& array, const std::string& source);
// Writes one dataset (float32 when `as_float32`, else float64) into a new file, for fixtures.
void WriteHdf5Dataset(const std::string& path, const std::string& dataset_name, const std::vector<int64_t>& shape,
                      const std::vector<double>& values, bool as_float32 = true);

}  // namespace rrr
