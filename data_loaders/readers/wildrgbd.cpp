// data_loaders/readers/wildrgbd: WildRGB-D categories and scenes -> frames.
#include "data_loaders/readers/wildrgbd.h"

#include <memory>
#include <set>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

constexpr char kName[] = "wildrgbd";

Frame LoadWildRgbdFrame(const FrameRecord& record) {
  Frame frame;
  frame.image = ReadRgbImage(record.files.at("image"));
  const std::string& depth_path = record.files.at("depth");
  frame.depth = DepthFromUint16(ReadUint16Image(depth_path), kMillimetre, {}, depth_path);
  frame.intrinsics = record.intrinsics;
  return frame;
}

SequencePtr OpenWildRgbdSequence(const std::string& root, const std::string& name) {
  const std::string category = name.substr(0, name.find('/')), scene = name.substr(name.find('/') + 1);
  const std::string dir = JoinPath(root, category + "/scenes/" + scene);
  const std::string meta_path = JoinPath(dir, "metadata");
  const nlohmann::json meta = ReadJsonFile(meta_path);
  const std::vector<double> kv = JsonNumbers(meta, "K", meta_path, 9);
  Eigen::Matrix3d k;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) k(r, c) = kv[3 * c + r];  // column-major
  }
  const PinholeIntrinsics intrinsics = PinholeIntrinsics::FromMatrix(k);
  intrinsics.Check(meta_path);
  const std::string pose_path = JoinPath(dir, "cam_poses.txt");
  std::vector<long> lines;
  const auto rows = ReadNumberTable(pose_path, 0, &lines);
  std::vector<FrameRecord> records;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].size() != 17) {
      throw InputError(pose_path, LineLocation(lines[i]), "has " + std::to_string(rows[i].size()) + " numbers",
                       "frame_idx and 16 numbers of the 4x4 c2w matrix");
    }
    FrameRecord rec;
    const long long id = StoredInteger(rows[i][0], pose_path, LineLocation(lines[i]) + ", frame_idx");
    rec.index = static_cast<int64_t>(records.size());
    rec.name = ZeroPad(id, 5);
    rec.timestamp = static_cast<double>(id);
    rec.world_from_cam = Rigid3::FromMatrix(Matrix4FromRowMajor(rows[i], 1, pose_path, LineLocation(lines[i])));
    rec.has_pose = true;
    rec.intrinsics = intrinsics;
    rec.has_intrinsics = true;
    rec.files["image"] = JoinPath(dir, "rgb/" + rec.name + ".png");
    rec.files["depth"] = JoinPath(dir, "depth/" + rec.name + ".png");
    records.push_back(std::move(rec));
  }
  return std::make_shared<Sequence>(SequenceInfo{kName, name, true, false, true, true}, std::move(records),
                                    LoadWildRgbdFrame);
}

std::set<std::string> TrainList(const std::string& path) {
  const nlohmann::json j = ReadJsonFile(path);
  if (!j.is_object() || !j.contains("train") || !j["train"].is_array()) {
    throw InputError(path, "train", "missing or not a list", "a \"train\" list of scene names");
  }
  std::set<std::string> names;
  for (const auto& e : j["train"]) {
    if (!e.is_string()) throw InputError(path, "train", "entry is not a string", "scene names");
    std::string s = e.get<std::string>();
    if (s.rfind("scenes/", 0) == 0) s = s.substr(7);
    names.insert(s);
  }
  return names;
}

DatasetPtr OpenWildRgbd(const DatasetOptions& options) {
  options.RequireKnownParams({});
  if (options.split != "train" && options.split != "test" && options.split != "all") {
    throw InputError("option", "split", "unknown WildRGB-D split '" + options.split + "'", "train, test or all");
  }
  RequireDirectory(options.root, "WildRGB-D root");
  std::vector<std::string> names;
  for (const std::string& category : ListSubdirectories(options.root)) {
    const std::string scenes_dir = JoinPath(options.root, category + "/scenes");
    if (!IsDirectory(scenes_dir)) continue;
    std::set<std::string> train;
    if (options.split != "all") {
      const std::set<std::string> a = TrainList(JoinPath(options.root, category + "/camera_eval_list.json"));
      const std::set<std::string> b = TrainList(JoinPath(options.root, category + "/nvs_list.json"));
      for (const std::string& s : a) {
        if (b.count(s)) train.insert(s);
      }
    }
    for (const std::string& scene : ListSubdirectories(scenes_dir)) {
      if (!IsFile(JoinPath(scenes_dir, scene + "/cam_poses.txt"))) continue;
      const bool in_train = train.count(scene) > 0;
      if (options.split == "all" || (options.split == "train") == in_train) names.push_back(category + "/" + scene);
    }
  }
  const std::string root = options.root;
  return std::make_unique<ListedDataset>(
      DatasetInfo{kName, "WildRGB-D object scans (split " + options.split + ")", true, false, true, true}, options,
      names, [root](const std::string& name) { return OpenWildRgbdSequence(root, name); });
}

}  // namespace

void RegisterWildRgbd(DatasetRegistry& registry) {
  registry.Register(kName, "WildRGB-D: mm depth, column-major K metadata, c2w cam_poses.txt", OpenWildRgbd);
}

}  // namespace rrr
