// data_loaders/conversions_extra: the dataset conversions the training readers need beyond
// data_loaders/conversions.h, each in one named, tested place.
//
//  * Fisheye624 (Aria / ASE RGB camera): projection, unprojection, the fixed ASE calibration,
//    and the pixel maps that resample a fisheye image onto a pinhole camera.
//  * OmniWorld-Game's nonlinear 16-bit depth code.
//  * HyperSim's OpenGL projection matrix -> pinhole intrinsics, and its HDR colour tone map.
//  * Pose interpolation between two stamped poses (ARKitScenes trajectories are sampled at
//    other times than the images).
//
// Pixel convention: as everywhere in rrr (rrr/geometry/camera.h), pixel (u, v) is the point
// (u, v) itself -- the centre of the pixel in column u, row v has integer coordinates.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "rrr/geometry/camera.h"
#include "rrr/geometry/rigid3.h"

namespace rrr {

// The "Fisheye624" model of projectaria_tools (FisheyeRadTanThinPrism<6, true, true, true>):
// one focal length f, principal point (cx, cy), six radial coefficients k on theta
// (theta_d = theta (1 + k0 theta^2 + ... + k5 theta^12)), two tangential p and four thin-prism s.
// Pixel convention: projectaria_tools' (pixel centres at integer coordinates, the same as rrr:
// its rescale maps c -> s (c + 0.5) - 0.5).
struct Fisheye624 {
  double f = 1.0, cx = 0.0, cy = 0.0;
  std::array<double, 6> k{};
  std::array<double, 2> p{};
  std::array<double, 4> s{};

  // Point in camera coordinates (z > 0) -> pixel.
  Eigen::Vector2d Project(const Eigen::Vector3d& point_in_cam) const;
  // Pixel -> ray (x, y, 1) in camera coordinates (Newton iterations, as projectaria_tools).
  // Only meaningful for pixels whose ray is less than 90 degrees off the optical axis.
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel) const;
  // The calibration of the same camera after scaling the image by `scale` (projectaria_tools'
  // scaleParams: f and c scale about the pixel-area origin, distortion unchanged).
  Fisheye624 Scaled(double scale) const;
};

// The fixed RGB calibration of Aria Synthetic Environments at 704 or 1408 pixels square
// (projectaria_tools AseCalibrationProvider::getAseRgbCalibration). Throws InputError for
// any other size.
Fisheye624 AseRgbCalibration(int image_size);
// Radius around the principal point inside which ASE RGB pixels are valid (1415/4 px at 704).
double AseRgbValidRadius(int image_size);
// device_from_camera of the ASE RGB camera. projectaria_tools names the C++ variable
// T_Camera_Device but passes it as the T_Device_Camera argument of CameraCalibration,
// i.e. it maps camera coordinates to device coordinates.
Rigid3 AseDeviceFromRgbCamera();

// For every pixel (u, v) of a pinhole image of size width x height with intrinsics
// `pinhole`, the fisheye pixel its ray hits: map_x / map_y row-major (cv::remap layout), and
// in ray_norm the length of the pinhole ray K^-1 (u, v, 1), so that z-depth = ray distance /
// ray_norm. Rays that miss the fisheye's valid radius (or are >= 90 degrees off axis) get
// map value -1.
struct FisheyeToPinholeMaps {
  int width = 0, height = 0;
  std::vector<float> map_x, map_y, ray_norm;
};
FisheyeToPinholeMaps MakeFisheyeToPinholeMaps(const Fisheye624& fisheye, double valid_radius,
                                              const PinholeIntrinsics& pinhole, int width, int height);

// OmniWorld-Game depth PNG value -> metres (yangzhou24/OmniWorld scripts/utils.py load_depth):
// d = v / 65535; invalid (returns 0) when d < 0.0015 (too near) or d > 65500 / 65535 (sky);
// otherwise depth = d / (far - d (far - near)) / 0.004 with near = 1, far = 1000.
double OmniWorldDepthFromPng(uint16_t value);
// The same on a whole CV_16UC1 map -> CV_32FC1 metres, 0 = invalid (the official loader's -1).
// InputError(source, ...) when `raw` is not CV_16UC1.
cv::Mat OmniWorldDepthFromPng(const cv::Mat& raw, const std::string& source);

// HyperSim's OpenGL-style projection matrix M_proj (metadata_camera_parameters.csv) and
// image size -> pinhole intrinsics in rrr's pixel convention. HyperSim's own convention puts
// pixel centres at +0.5 (preprocess_hypersim.py uses u - W/2 + 0.5), so cx = (1 - M02) W/2 - 0.5
// and cy = (1 + M12) H/2 - 0.5. `skew` receives -M01 W/2 (peers drop scenes where it is not 0).
PinholeIntrinsics HyperSimIntrinsicsFromProjection(const Eigen::Matrix4d& m_proj, int width, int height,
                                                   double* skew = nullptr);

// HyperSim linear HDR colour (CV_32FC3, RGB, from frame.IIII.color.hdf5) -> CV_8UC3 RGB with the
// official tone map (ml-hypersim code/python/tools/dataset_generate_images_tonemap_jpg.py):
// brightness = 0.3 R + 0.59 G + 0.11 B; scale = 0.8^2.2 / (90th percentile of brightness over
// `valid` pixels, numpy's linear interpolation), 0 when that percentile is below 1e-4;
// out = clamp((scale * rgb)^(1/2.2), 0, 1) * 255, rounded. `valid` (CV_8UC1) may be empty (all).
cv::Mat TonemapHyperSimColor(const cv::Mat& hdr_rgb, const cv::Mat& valid);

// The pose at time t between (t0, a) and (t1, b), t0 < t1: translation linear, rotation
// spherical-linear (shortest arc). t outside [t0, t1] extrapolates nothing: it is an error.
Rigid3 InterpolatePose(double t0, const Rigid3& a, double t1, const Rigid3& b, double t);

}  // namespace rrr
