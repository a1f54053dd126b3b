// data_loaders/eval_readers/robustnerf: LLFF-style COLMAP binary scenes with distractors.
#include "data_loaders/eval_readers/robustnerf.h"

#include "data_loaders/eval_readers/colmap_scene.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"

namespace rrr {

void RegisterRobustNerf(DatasetRegistry& registry) {
  registry.Register(
      "robustnerf", "RobustNeRF scenes (COLMAP binary, images[_N]/; clutter frames flagged)",
      [](const DatasetOptions& o) -> DatasetPtr {
        o.RequireKnownParams({"downscale"});
        const int64_t downscale = o.IntParam("downscale", 1, 1);
        RequireDirectory(o.root, "RobustNeRF root");
        std::vector<std::string> names;
        for (const std::string& scene : ListSubdirectories(o.root))
          if (IsDirectory(JoinPath(o.root, scene + "/sparse/0"))) names.push_back(scene);
        DatasetInfo info{"robustnerf", "RobustNeRF", false, false, false, true};
        const std::string root = o.root;
        return std::make_unique<ListedDataset>(info, o, names, [root, downscale](const std::string& name) {
          ColmapSceneLayout layout;
          layout.dataset = "robustnerf";
          layout.name = name;
          layout.model_dir = JoinPath(root, name + "/sparse/0");
          layout.image_dir =
              JoinPath(root, name + (downscale == 1 ? "/images" : "/images_" + std::to_string(downscale)));
          layout.downscale = static_cast<double>(downscale);
          layout.is_distractor = [](const std::string& image) {
            return image.find("clutter") != std::string::npos || image.find("extra") != std::string::npos;
          };
          return OpenColmapScene(layout);
        });
      });
}

}  // namespace rrr
