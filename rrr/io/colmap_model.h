// rrr/io/colmap_model: COLMAP sparse models (cameras, images, points3D), text and binary,
// read and written.
//
// Several evaluation datasets ship COLMAP models (DL3DV, ETH3D, RobustNeRF, MapFree,
// ScanNet++), and rrr writes a colmap/ text model for 3DGS and NeRF tools. Layout as COLMAP
// documents it (src/colmap/scene/reconstruction_io; CUT3R's read_write_model.py):
//  cameras   CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]           (.bin: int32 id, int32 model id,
//            uint64 width, uint64 height, float64 params)
//  images    IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, then a line of (X Y POINT3D_ID)...
//            (.bin: int32 id, float64 qw qx qy qz tx ty tz, int32 camera id, NUL-terminated
//            name, uint64 count, count x (float64 x, float64 y, int64 point3D id))
//  points3D  POINT3D_ID X Y Z R G B ERROR (IMAGE_ID POINT2D_IDX)...  (.bin: uint64 id,
//            float64 xyz, uint8 rgb, float64 error, uint64 track length, (int32, int32)...)
// The pose of an image is cam_from_world (world-to-camera), quaternion in w x y z order
// (Hamilton), OpenCV camera axes; a point2D id of -1 means "no 3D point". All binary
// values are little-endian. Every count, length and id is validated on reading.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "rrr/geometry/rigid3.h"

namespace rrr {

struct ColmapCamera {
  int camera_id = 0;
  std::string model;  // SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, ...
  int64_t width = 0, height = 0;
  std::vector<double> params;  // model-dependent (PINHOLE: fx fy cx cy)
};

struct ColmapPoint2D {
  double x = 0.0, y = 0.0;  // pixels, COLMAP convention (pixel centres at +0.5)
  int64_t point3D_id = -1;  // -1 = not triangulated
};

struct ColmapImage {
  int image_id = 0;
  std::array<double, 4> qvec = {1.0, 0.0, 0.0, 0.0};  // cam_from_world rotation, qw qx qy qz
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();     // cam_from_world translation
  int camera_id = 0;
  std::string name;
  std::vector<ColmapPoint2D> points2D;

  Rigid3 CamFromWorld() const;  // normalises the quaternion
  void SetCamFromWorld(const Rigid3& cam_from_world);
};

struct ColmapPoint3D {
  int64_t point3D_id = 0;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  // point3D_in_world
  std::array<uint8_t, 3> rgb = {0, 0, 0};
  double error = -1.0;                     // mean reprojection error (COLMAP writes -1 when unknown)
  std::vector<std::pair<int, int>> track;  // (image_id, point2D_idx)
};

struct ColmapModel {
  std::map<int, ColmapCamera> cameras;
  std::map<int, ColmapImage> images;
  std::map<int64_t, ColmapPoint3D> points3D;
};

// Number of parameters of a COLMAP camera model, or -1 for an unknown name / id.
int ColmapModelNumParams(const std::string& model);
int ColmapModelId(const std::string& model);
std::string ColmapModelName(int model_id);

// Reads <dir>/{cameras,images,points3D}.bin when cameras.bin exists, else the .txt files.
ColmapModel ReadColmapModel(const std::string& dir);
ColmapModel ReadColmapModelText(const std::string& dir);
ColmapModel ReadColmapModelBinary(const std::string& dir);
// Write the three files atomically into an existing (or created) folder.
void WriteColmapModelText(const std::string& dir, const ColmapModel& model);
void WriteColmapModelBinary(const std::string& dir, const ColmapModel& model);

// Parsers of single files' contents (`source` names the file in errors).
std::map<int, ColmapCamera> ParseColmapCamerasText(const std::string& text, const std::string& source);
std::map<int, ColmapImage> ParseColmapImagesText(const std::string& text, const std::string& source);
std::map<int64_t, ColmapPoint3D> ParseColmapPoints3DText(const std::string& text, const std::string& source);
std::map<int, ColmapCamera> ParseColmapCamerasBinary(const std::string& bytes, const std::string& source);
std::map<int, ColmapImage> ParseColmapImagesBinary(const std::string& bytes, const std::string& source);
std::map<int64_t, ColmapPoint3D> ParseColmapPoints3DBinary(const std::string& bytes, const std::string& source);

}  // namespace rrr
