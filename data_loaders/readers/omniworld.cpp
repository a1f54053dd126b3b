// data_loaders/readers/omniworld: OmniWorld-Game scenes and splits -> frames.
#include "data_loaders/readers/omniworld.h"

#include <memory>

#include "data_loaders/conversions.h"
#include "data_loaders/conversions_extra.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"
#include "rrr/geometry/rotation.h"

namespace rrr {
namespace {

constexpr char kName[] = "omniworld_game";

Frame LoadOmniWorldFrame(const FrameRecord& record) {
  Frame frame;
  frame.image = ReadRgbImage(record.files.at("image"));
  const std::string& depth_path = record.files.at("depth");
  frame.depth = OmniWorldDepthFromPng(ReadUint16Image(depth_path), depth_path);
  frame.intrinsics = record.intrinsics;
  return frame;
}

// j[key][i] when j[key] is an array, else j[key] itself (a value shared by all frames).
double PerFrame(const nlohmann::json& j, const std::string& key, std::size_t i, std::size_t n,
                const std::string& source) {
  if (!j.contains(key)) throw InputError(source, key, "missing", "a number or one number per frame");
  if (j[key].is_number()) return JsonNumber(j, key, source);
  const std::vector<double> v = JsonNumbers(j, key, source, n);
  return v[i];
}

SequencePtr OpenOmniWorldSequence(const std::string& root, const std::string& name) {
  const std::string scene = name.substr(0, name.find('/'));
  const long long k = TrailingNumber(name);
  const std::string dir = JoinPath(root, scene);
  const std::string split_path = JoinPath(dir, "split_info.json");
  const nlohmann::json split = ReadJsonFile(split_path);
  if (!split.contains("split") || !split["split"].is_array() || k < 0 ||
      static_cast<std::size_t>(k) >= split["split"].size() || !split["split"][k].is_array()) {
    throw InputError(split_path, "split", "no split " + std::to_string(k), "split lists of frame indices");
  }
  std::vector<long long> frames;
  for (const auto& e : split["split"][k]) {
    if (!e.is_number_integer() || e.get<long long>() < 0) {
      throw InputError(split_path, "split[" + std::to_string(k) + "]", "entry is not a frame index",
                       "non-negative integers");
    }
    frames.push_back(e.get<long long>());
  }
  const std::string cam_path = JoinPath(dir, "camera/split_" + std::to_string(k) + ".json");
  const nlohmann::json cam = ReadJsonFile(cam_path);
  const std::size_t n = frames.size();
  const std::vector<double> focals = JsonNumbers(cam, "focals", cam_path, n);
  const std::vector<double> quats = JsonNumbers(cam, "quats", cam_path, 4 * n);
  const std::vector<double> trans = JsonNumbers(cam, "trans", cam_path, 3 * n);
  std::vector<FrameRecord> records;
  for (std::size_t i = 0; i < n; ++i) {
    FrameRecord rec;
    rec.index = static_cast<int64_t>(i);
    rec.name = ZeroPad(frames[i], 6);
    rec.timestamp = static_cast<double>(frames[i]);
    rec.intrinsics = PinholeIntrinsics{focals[i], focals[i], PerFrame(cam, "cx", i, n, cam_path) - 0.5,
                                       PerFrame(cam, "cy", i, n, cam_path) - 0.5};
    rec.intrinsics.Check(cam_path);
    rec.has_intrinsics = true;
    const std::string frame = "[" + std::to_string(i) + "]";
    const Rigid3 w2c(RotationFromStoredQuaternion(
                         QuaternionFromWxyz(quats[4 * i], quats[4 * i + 1], quats[4 * i + 2], quats[4 * i + 3]),
                         cam_path, "quats" + frame),
                     Eigen::Vector3d(trans[3 * i], trans[3 * i + 1], trans[3 * i + 2]));
    rec.world_from_cam = WorldFromCamFromExtrinsic(w2c);
    RequireFinitePose(rec.world_from_cam, cam_path, "quats" + frame + ", trans" + frame);
    rec.has_pose = true;
    rec.files["image"] = JoinPath(dir, "color/" + rec.name + ".png");
    rec.files["depth"] = JoinPath(dir, "depth/" + rec.name + ".png");
    records.push_back(std::move(rec));
  }
  return std::make_shared<Sequence>(SequenceInfo{kName, name, true, true, true, true}, std::move(records),
                                    LoadOmniWorldFrame);
}

DatasetPtr OpenOmniWorldGame(const DatasetOptions& options) {
  options.RequireKnownParams({});
  RequireDirectory(options.root, "OmniWorld-Game root");
  std::vector<std::string> names;
  for (const std::string& scene : ListSubdirectories(options.root)) {
    const std::string split_path = JoinPath(options.root, scene + "/split_info.json");
    if (!IsFile(split_path)) continue;
    const nlohmann::json split = ReadJsonFile(split_path);
    if (!split.contains("split") || !split["split"].is_array()) {
      throw InputError(split_path, "split", "missing or not a list", "{\"split\": [[indices], ...]}");
    }
    for (std::size_t k = 0; k < split["split"].size(); ++k) names.push_back(scene + "/split_" + std::to_string(k));
  }
  const std::string root = options.root;
  return std::make_unique<ListedDataset>(DatasetInfo{kName, "OmniWorld-Game scenes and splits", true, true, true, true},
                                         options, names,
                                         [root](const std::string& name) { return OpenOmniWorldSequence(root, name); });
}

}  // namespace

void RegisterOmniWorldGame(DatasetRegistry& registry) {
  registry.Register(kName, "OmniWorld-Game: nonlinear uint16 depth, per-split w2c quats (wxyz) + trans",
                    OpenOmniWorldGame);
}

}  // namespace rrr
