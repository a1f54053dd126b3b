// data_loaders/eval_readers/colmap_scene: COLMAP model -> lazily loaded sequence.
#include "data_loaders/eval_readers/colmap_scene.h"

#include <algorithm>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"
#include "rrr/io/colmap_model.h"

namespace rrr {

SequencePtr OpenColmapScene(const ColmapSceneLayout& layout) {
  RequireDirectory(layout.model_dir, layout.dataset + " COLMAP model folder");
  const ColmapModel model = ReadColmapModel(layout.model_dir);
  std::vector<const ColmapImage*> images;
  for (const auto& [id, image] : model.images) images.push_back(&image);
  std::sort(images.begin(), images.end(), [](const ColmapImage* a, const ColmapImage* b) { return a->name < b->name; });
  std::vector<FrameRecord> records;
  std::map<std::string, std::pair<int, int>> camera_size;
  for (const ColmapImage* image : images) {
    const auto cam = model.cameras.find(image->camera_id);
    if (cam == model.cameras.end()) {
      throw InputError(layout.model_dir + "/images", image->name,
                       "refers to camera " + std::to_string(image->camera_id), "a camera listed in cameras");
    }
    ColmapCamera scaled = cam->second;
    const bool single_focal =
        scaled.model.rfind("SIMPLE_", 0) == 0 || scaled.model == "RADIAL" || scaled.model == "RADIAL_FISHEYE";
    for (int i = 0; i < (single_focal ? 3 : 4) && i < static_cast<int>(scaled.params.size()); ++i) {
      scaled.params[i] /= layout.downscale;
    }
    FrameRecord rec;
    rec.name = FileStem(image->name);
    rec.timestamp = static_cast<double>(records.size());
    rec.has_pose = true;
    rec.world_from_cam = WorldFromCamFromExtrinsic(image->CamFromWorld());
    RequireFinitePose(rec.world_from_cam, layout.model_dir + "/images", image->name);
    rec.has_intrinsics = true;
    rec.intrinsics = IntrinsicsFromColmapCamera(scaled, layout.model_dir);
    // COLMAP sizes are int64; beyond int they would wrap.
    const std::string cameras = layout.model_dir + "/cameras", camera = "camera " + std::to_string(image->camera_id);
    rec.width = StoredImageSize(static_cast<double>(cam->second.width), cameras, camera + " width");
    rec.height = StoredImageSize(static_cast<double>(cam->second.height), cameras, camera + " height");
    rec.files["image"] = JoinPath(layout.image_dir, image->name);
    if (layout.depth_path) {
      const std::string depth = layout.depth_path(image->name);
      if (!depth.empty()) rec.files["depth"] = depth;
    }
    rec.distractor = layout.is_distractor && layout.is_distractor(image->name);
    records.push_back(std::move(rec));
  }
  if (records.empty()) throw InputError(layout.model_dir, "images", "no registered images", "at least one image");
  SequenceInfo info{
      layout.dataset, layout.name, layout.metric, layout.dynamic, static_cast<bool>(layout.depth_path), true};
  auto read_depth = layout.read_depth;
  return std::make_shared<Sequence>(info, std::move(records), [read_depth](const FrameRecord& rec) {
    Frame f;
    f.image = ReadRgbImage(rec.files.at("image"));
    const auto depth = rec.files.find("depth");
    if (depth != rec.files.end() && read_depth) f.depth = read_depth(depth->second, rec.width, rec.height);
    return f;
  });
}

}  // namespace rrr
