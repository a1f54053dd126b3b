// data_loaders/eval_readers/dl3dv_benchmark: nerfstudio transforms.json scenes.
#include "data_loaders/eval_readers/dl3dv_benchmark.h"

#include <algorithm>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

SequencePtr OpenDl3dvScene(const std::string& root, const std::string& name, int64_t downscale) {
  const std::string dir = JoinPath(root, name);
  const std::string path = JoinPath(dir, "transforms.json");
  const nlohmann::json j = ReadJsonFile(path);
  const double n = static_cast<double>(downscale);
  PinholeIntrinsics k{JsonNumber(j, "fl_x", path) / n, JsonNumber(j, "fl_y", path) / n,
                      JsonNumber(j, "cx", path) / n - 0.5, JsonNumber(j, "cy", path) / n - 0.5};
  k.Check(path);
  std::vector<NerfstudioFrame> items = ReadNerfstudioFrames(j, path);
  if (downscale > 1) {
    // images_N/ holds the same file names as images/ (the sort order stays).
    for (std::size_t i = 0; i < items.size(); ++i) {
      std::string& file = items[i].file_path;
      const auto slash = file.find('/');
      if (slash == std::string::npos) {
        throw InputError(path, "frames[" + std::to_string(i) + "].file_path", "'" + file + "' has no folder",
                         "images/<file>");
      }
      file = "images_" + std::to_string(downscale) + file.substr(slash);
    }
  }
  std::vector<FrameRecord> records;
  for (const NerfstudioFrame& item : items) {
    FrameRecord rec;
    rec.name = FileStem(item.file_path);
    rec.timestamp = static_cast<double>(records.size());
    rec.has_pose = true;
    rec.world_from_cam = OpenCvFromOpenGlCamera(item.c2w_gl);
    rec.has_intrinsics = true;
    rec.intrinsics = k;
    rec.files["image"] = JoinPath(dir, item.file_path);
    records.push_back(std::move(rec));
  }
  if (records.empty()) throw InputError(path, "frames", "is empty", "at least one frame");
  SequenceInfo info{"dl3dv_benchmark", name, false, false, false, true};
  return std::make_shared<Sequence>(info, std::move(records), [](const FrameRecord& rec) {
    Frame f;
    f.image = ReadRgbImage(rec.files.at("image"));
    return f;
  });
}

}  // namespace

void RegisterDl3dvBenchmark(DatasetRegistry& registry) {
  registry.Register("dl3dv_benchmark", "DL3DV-Benchmark scenes (nerfstudio transforms.json, OpenGL c2w)",
                    [](const DatasetOptions& o) -> DatasetPtr {
                      o.RequireKnownParams({"downscale"});
                      const int64_t downscale = o.IntParam("downscale", 1, 1);
                      RequireDirectory(o.root, "DL3DV-Benchmark root");
                      std::vector<std::string> names;
                      for (const std::string& scene : ListSubdirectories(o.root))
                        if (IsFile(JoinPath(o.root, scene + "/transforms.json"))) names.push_back(scene);
                      DatasetInfo info{"dl3dv_benchmark", "DL3DV-Benchmark", false, false, false, true};
                      const std::string root = o.root;
                      return std::make_unique<ListedDataset>(
                          info, o, names,
                          [root, downscale](const std::string& name) { return OpenDl3dvScene(root, name, downscale); });
                    });
}

}  // namespace rrr
