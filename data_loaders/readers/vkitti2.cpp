// data_loaders/readers/vkitti2: Virtual KITTI 2 scenes, variations and cameras -> frames.
#include "data_loaders/readers/vkitti2.h"

#include <map>
#include <memory>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

constexpr char kName[] = "vkitti2";
constexpr uint16_t kSkyCode = 65535;

Frame LoadVkittiFrame(const FrameRecord& record) {
  Frame frame;
  frame.image = ReadRgbImage(record.files.at("image"));
  const std::string& depth_path = record.files.at("depth");
  const cv::Mat raw = ReadUint16Image(depth_path);
  frame.depth = DepthFromUint16(raw, kCentimetre, {kSkyCode}, depth_path);
  frame.sky_mask = MaskOfUint16Code(raw, kSkyCode);
  frame.intrinsics = record.intrinsics;
  return frame;
}

struct VkittiLayout {
  std::string rgb, depth, text;  // roots of the three trees (equal in the merged layout)
};

SequencePtr OpenVkittiSequence(const VkittiLayout& layout, const std::string& name) {
  // name = SceneXX/<variation>/Camera_K
  const std::size_t cut = name.rfind('/');
  const std::string scene_var = name.substr(0, cut), camera = name.substr(cut + 1);
  const long long cam_id = TrailingNumber(camera);
  const std::string text_dir = JoinPath(layout.text, scene_var);
  const std::string k_path = JoinPath(text_dir, "intrinsic.txt"), e_path = JoinPath(text_dir, "extrinsic.txt");
  std::vector<long> k_lines, e_lines;
  const auto k_rows = ReadNumberTable(k_path, 1, &k_lines);
  const auto e_rows = ReadNumberTable(e_path, 1, &e_lines);
  std::map<long long, PinholeIntrinsics> intrinsics;
  for (std::size_t i = 0; i < k_rows.size(); ++i) {
    if (k_rows[i].size() != 6) {
      throw InputError(k_path, LineLocation(k_lines[i]), "has " + std::to_string(k_rows[i].size()) + " numbers",
                       "frame cameraID fx fy cx cy");
    }
    const std::string line = LineLocation(k_lines[i]);
    if (StoredInteger(k_rows[i][1], k_path, line + ", cameraID") != cam_id) continue;
    const PinholeIntrinsics k{k_rows[i][2], k_rows[i][3], k_rows[i][4], k_rows[i][5]};
    k.Check(k_path + ":" + std::to_string(k_lines[i]));
    intrinsics[StoredInteger(k_rows[i][0], k_path, line + ", frame")] = k;
  }
  const std::string rgb_dir = JoinPath(layout.rgb, scene_var + "/frames/rgb/" + camera);
  const std::string depth_dir = JoinPath(layout.depth, scene_var + "/frames/depth/" + camera);
  std::vector<FrameRecord> records;
  for (std::size_t i = 0; i < e_rows.size(); ++i) {
    if (e_rows[i].size() != 18) {
      throw InputError(e_path, LineLocation(e_lines[i]), "has " + std::to_string(e_rows[i].size()) + " numbers",
                       "frame cameraID and 16 numbers of the 4x4 w2c matrix");
    }
    if (StoredInteger(e_rows[i][1], e_path, LineLocation(e_lines[i]) + ", cameraID") != cam_id) continue;
    const long long id = StoredInteger(e_rows[i][0], e_path, LineLocation(e_lines[i]) + ", frame");
    const auto k = intrinsics.find(id);
    if (k == intrinsics.end()) {
      throw InputError(k_path, "frame " + std::to_string(id), "no intrinsics for camera " + std::to_string(cam_id),
                       "one intrinsics row per extrinsics row");
    }
    FrameRecord rec;
    rec.index = static_cast<int64_t>(records.size());
    rec.name = ZeroPad(id, 5);
    rec.timestamp = static_cast<double>(id);
    const Eigen::Matrix4d w2c = Matrix4FromRowMajor(e_rows[i], 2, e_path, LineLocation(e_lines[i]));
    rec.world_from_cam = WorldFromCamFromExtrinsic(Rigid3::FromMatrix(w2c));
    RequireFinitePose(rec.world_from_cam, e_path, LineLocation(e_lines[i]));
    rec.has_pose = true;
    rec.intrinsics = k->second;
    rec.has_intrinsics = true;
    rec.files["image"] = JoinPath(rgb_dir, "rgb_" + rec.name + ".jpg");
    rec.files["depth"] = JoinPath(depth_dir, "depth_" + rec.name + ".png");
    records.push_back(std::move(rec));
  }
  return std::make_shared<Sequence>(SequenceInfo{kName, name, true, true, true, true}, std::move(records),
                                    LoadVkittiFrame);
}

DatasetPtr OpenVirtualKitti2(const DatasetOptions& options) {
  options.RequireKnownParams({"camera"});
  const std::string camera = options.Param("camera", "both");
  if (camera != "0" && camera != "1" && camera != "both") {
    throw InputError("option", "params camera", "unknown camera '" + camera + "'", "0, 1 or both");
  }
  RequireDirectory(options.root, "Virtual KITTI 2 root");
  VkittiLayout layout;
  if (IsDirectory(JoinPath(options.root, "vkitti_2.0.3_rgb"))) {
    layout = {JoinPath(options.root, "vkitti_2.0.3_rgb"), JoinPath(options.root, "vkitti_2.0.3_depth"),
              JoinPath(options.root, "vkitti_2.0.3_textgt")};
  } else {
    layout = {options.root, options.root, options.root};
  }
  std::vector<std::string> scenes;
  for (const std::string& s : ListSubdirectories(layout.text)) {
    if (s.rfind("Scene", 0) == 0) scenes.push_back(s);
  }
  if (options.split == "train" && !scenes.empty()) {
    scenes.pop_back();
  } else if (options.split == "test" && !scenes.empty()) {
    scenes = {scenes.back()};
  } else if (options.split != "all" && options.split != "train" && options.split != "test") {
    throw InputError("option", "split", "unknown Virtual KITTI 2 split '" + options.split + "'", "train, test or all");
  }
  std::vector<std::string> names;
  for (const std::string& scene : scenes) {
    for (const std::string& variation : ListSubdirectories(JoinPath(layout.text, scene))) {
      if (!IsFile(JoinPath(layout.text, scene + "/" + variation + "/extrinsic.txt"))) continue;
      for (const std::string cam : {"0", "1"}) {
        if (camera == "both" || camera == cam) names.push_back(scene + "/" + variation + "/Camera_" + cam);
      }
    }
  }
  return std::make_unique<ListedDataset>(
      DatasetInfo{kName, "Virtual KITTI 2 (split " + options.split + ")", true, true, true, true}, options, names,
      [layout](const std::string& name) { return OpenVkittiSequence(layout, name); });
}

}  // namespace

void RegisterVirtualKitti2(DatasetRegistry& registry) {
  registry.Register(kName, "Virtual KITTI 2: cm depth PNGs (65535 sky), w2c extrinsic.txt", OpenVirtualKitti2);
}

}  // namespace rrr
