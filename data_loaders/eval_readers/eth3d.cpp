// data_loaders/eval_readers/eth3d: ETH3D DSLR scenes with raw float ground-truth depth.
#include "data_loaders/eval_readers/eth3d.h"

#include "data_loaders/conversions.h"
#include "data_loaders/eval_readers/colmap_scene.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"

namespace rrr {

void RegisterEth3d(DatasetRegistry& registry) {
  registry.Register(
      "eth3d", "ETH3D high-res DSLR scenes (COLMAP text, raw float32 ground-truth depth)",
      [](const DatasetOptions& o) -> DatasetPtr {
        o.RequireKnownParams({"images"});
        const std::string images = o.Param("images", "distorted");
        if (images != "distorted" && images != "undistorted") {
          throw InputError("option", "params.images", "unknown value '" + images + "'", "distorted or undistorted");
        }
        RequireDirectory(o.root, "ETH3D root");
        const std::string calib = images == "distorted" ? "dslr_calibration_jpg" : "dslr_calibration_undistorted";
        std::vector<std::string> names;
        for (const std::string& scene : ListSubdirectories(o.root))
          if (IsDirectory(JoinPath(o.root, scene + "/" + calib))) names.push_back(scene);
        DatasetInfo info{"eth3d", "ETH3D DSLR", true, false, images == "distorted", true};
        const std::string root = o.root;
        return std::make_unique<ListedDataset>(info, o, names, [root, calib, images](const std::string& name) {
          ColmapSceneLayout layout;
          layout.dataset = "eth3d";
          layout.name = name;
          layout.model_dir = JoinPath(root, name + "/" + calib);
          layout.image_dir = JoinPath(root, name + "/images");
          layout.metric = true;
          if (images == "distorted") {
            const std::string depth_dir = JoinPath(root, name + "/ground_truth_depth");
            layout.depth_path = [depth_dir](const std::string& image) { return JoinPath(depth_dir, image); };
            layout.read_depth = ReadRawFloat32Depth;
          }
          return OpenColmapScene(layout);
        });
      });
}

}  // namespace rrr
