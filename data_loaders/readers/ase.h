// data_loaders/readers/ase: reader for Aria Synthetic Environments (projectaria_tools), registry
// name "ase".
//
// Layout under the root (docs/datasets.md section 1; the unzipped train/test chunks):
//   <scene id>/rgb/vignetteNNNNNNN.jpg       704x704 fisheye RGB (sensor orientation)
//   <scene id>/depth/depthNNNNNNN.png        uint16 mm, distance along each pixel's ray
//   <scene id>/trajectory.csv                header + one row per RGB frame: T_world_device
// One sequence per scene folder (numeric names sorted as numbers); frame i = trajectory row i.
//
// Conversions (conversions_extra.h): the fixed ASE RGB calibration (AseRgbCalibration, Fisheye624)
// is resampled onto a pinhole camera of the same size with focal length params focal=<px>
// (default 297.6375381033778, the fisheye's own f) and principal point at the image centre, through
// MakeFisheyeToPinholeMaps: colour bilinear, depth nearest; pinhole pixels whose ray leaves the
// fisheye's valid radius are black with depth 0. The ray distance becomes z-depth along the
// pinhole ray: z = d * 1e-3 / |K^-1 (u, v, 1)|. Pose: camera c2w = T_world_device *
// AseDeviceFromRgbCamera() (projectaria_tools stores that transform as T_Device_Camera, verified
// in CameraCalibration's constructor); trajectory columns are read by name (tx_world_device ..
// qw_world_device, quaternion x y z w, tracking_timestamp_us) or, without those names, by position
// (timestamp 1, translation 3..5, quaternion xyzw 6..9, as projectaria's readers.py).
// Assumption: images stay in the sensor orientation (no 90 degree rotation); K and pose agree
// with it. Static, metric.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterAse(DatasetRegistry& registry);

}  // namespace rrr
