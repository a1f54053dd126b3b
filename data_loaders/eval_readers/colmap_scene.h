// data_loaders/eval_readers/colmap_scene: a sequence from a COLMAP sparse model, shared by the
// ETH3D and RobustNeRF readers.
//
// One frame per registered image, in image-name order (the capture order of these datasets).
// Pose = WorldFromCamFromExtrinsic(image's cam_from_world); intrinsics =
// IntrinsicsFromColmapCamera (pixel-centre shift applied), after dividing the camera's focal
// lengths and principal point by `downscale` when the images come from a downscaled folder
// (images_N/, as LLFF-style releases ship them).
#pragma once

#include <functional>
#include <string>

#include "data_loaders/sequence.h"

namespace rrr {

struct ColmapSceneLayout {
  std::string dataset;     // registry name, for messages
  std::string name;        // sequence name
  std::string model_dir;   // folder of cameras/images/points3D (.bin or .txt)
  std::string image_dir;   // image file = image_dir / image name
  double downscale = 1.0;  // images are the model's resolution / downscale
  bool metric = false;
  bool dynamic = false;
  // Depth file of an image (empty = no depth), and how to read it given the camera size.
  std::function<std::string(const std::string& image_name)> depth_path;
  std::function<cv::Mat(const std::string& path, int width, int height)> read_depth;
  // Distractor flag of an image name (RobustNeRF clutter); null = none.
  std::function<bool(const std::string& image_name)> is_distractor;
};

SequencePtr OpenColmapScene(const ColmapSceneLayout& layout);

}  // namespace rrr
