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
  if (!j.contains("frames") || !j["frames"].is_array())
    throw InputError(path, "frames", "missing", "an array of frames");
  struct Item {
    std::string file;
    Eigen::Matrix4d c2w_gl;
  };
  std::vector<Item> items;
  for (std::size_t i = 0; i < j["frames"].size(); ++i) {
    const nlohmann::json& f = j["frames"][i];
    const std::string where = "frames[" + std::to_string(i) + "]";
    std::string file = JsonString(f, "file_path", path + ":" + where);
    if (downscale > 1) {
      const auto slash = file.find('/');
      if (slash == std::string::npos)
        throw InputError(path, where + ".file_path", "'" + file + "' has no folder", "images/<file>");
      file = "images_" + std::to_string(downscale) + file.substr(slash);
    }
    if (!f.contains("transform_matrix") || !f["transform_matrix"].is_array() || f["transform_matrix"].size() != 4) {
      throw InputError(path, where + ".transform_matrix", "missing or not 4x4", "a 4x4 array");
    }
    Item item{file, Eigen::Matrix4d::Zero()};
    for (int r = 0; r < 4; ++r) {
      const nlohmann::json& row = f["transform_matrix"][r];
      if (!row.is_array() || row.size() != 4)
        throw InputError(path, where + ".transform_matrix", "row is not 4 numbers", "a 4x4 array");
      for (int c = 0; c < 4; ++c) {
        if (!row[c].is_number()) throw InputError(path, where + ".transform_matrix", "not a number", "numbers");
        item.c2w_gl(r, c) = row[c].get<double>();
      }
    }
    if (!item.c2w_gl.allFinite()) throw InputError(path, where + ".transform_matrix", "not finite", "finite numbers");
    items.push_back(std::move(item));
  }
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.file < b.file; });
  std::vector<FrameRecord> records;
  for (const Item& item : items) {
    FrameRecord rec;
    rec.name = FileStem(item.file);
    rec.timestamp = static_cast<double>(records.size());
    rec.has_pose = true;
    rec.world_from_cam = OpenCvFromOpenGlCamera(item.c2w_gl);
    rec.has_intrinsics = true;
    rec.intrinsics = k;
    rec.files["image"] = JoinPath(dir, item.file);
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
