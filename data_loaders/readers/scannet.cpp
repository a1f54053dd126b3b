// data_loaders/readers/scannet: ScanNet SensReader exports -> frames.
#include "data_loaders/readers/scannet.h"

#include <algorithm>
#include <map>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"

namespace rrr {
namespace {

constexpr char kName[] = "scannet";

Frame LoadScanNetFrame(const FrameRecord& record) {
  Frame frame;
  const std::string& depth_path = record.files.at("depth");
  frame.depth = DepthFromUint16(ReadUint16Image(depth_path), kMillimetre, {}, depth_path);
  const cv::Mat color = ReadRgbImage(record.files.at("image"));
  if (color.size() != frame.depth.size()) {
    cv::resize(color, frame.image, frame.depth.size(), 0, 0, cv::INTER_AREA);
  } else {
    frame.image = color;
  }
  frame.intrinsics = record.intrinsics;
  return frame;
}

// True when the text of a pose file marks a failed frame (ScanNet writes -inf or nan entries).
bool MarksInvalidPose(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text.find("inf") != std::string::npos || text.find("nan") != std::string::npos;
}

SequencePtr OpenScanNetSequence(const std::string& scans_dir, const std::string& name) {
  const std::string dir = JoinPath(scans_dir, name);
  const std::string k_path = JoinPath(dir, "intrinsic/intrinsic_depth.txt");
  const Eigen::Matrix4d k4 = ReadMatrix4Text(k_path);
  const PinholeIntrinsics k = PinholeIntrinsics::FromMatrix(k4.topLeftCorner<3, 3>());
  k.Check(k_path);
  std::map<long long, std::string> poses;
  for (const std::string& file : ListFiles(JoinPath(dir, "pose"), ".txt")) {
    const long long id = LeadingNumber(file);
    if (id >= 0 && FileStem(file) == std::to_string(id)) poses[id] = file;
  }
  std::vector<FrameRecord> records;
  for (const auto& [id, file] : poses) {
    const std::string pose_path = JoinPath(dir, "pose/" + file);
    if (MarksInvalidPose(ReadFileToString(pose_path))) continue;
    FrameRecord rec;
    rec.index = static_cast<int64_t>(records.size());
    rec.name = std::to_string(id);
    rec.timestamp = static_cast<double>(id);
    rec.world_from_cam = Rigid3::FromMatrix(ReadMatrix4Text(pose_path));
    rec.has_pose = true;
    rec.has_intrinsics = true;
    rec.intrinsics = k;
    rec.files["image"] = JoinPath(dir, "color/" + rec.name + ".jpg");
    rec.files["depth"] = JoinPath(dir, "depth/" + rec.name + ".png");
    rec.files["pose"] = pose_path;
    records.push_back(std::move(rec));
  }
  return std::make_shared<Sequence>(SequenceInfo{kName, name, true, false, true, true}, std::move(records),
                                    LoadScanNetFrame);
}

DatasetPtr OpenScanNet(const DatasetOptions& options) {
  options.RequireKnownParams({});
  RequireDirectory(options.root, "ScanNet root");
  std::string scans;
  if (options.split == "train") {
    scans = IsDirectory(JoinPath(options.root, "scans_train")) ? "scans_train" : "scans";
  } else if (options.split == "test") {
    scans = "scans_test";
  } else {
    throw InputError("option", "split", "unknown ScanNet split '" + options.split + "'", "train or test");
  }
  const std::string scans_dir = JoinPath(options.root, scans);
  RequireDirectory(scans_dir, "ScanNet " + scans + " folder");
  std::vector<std::string> scenes;
  for (const std::string& scene : ListSubdirectories(scans_dir)) {
    if (IsDirectory(JoinPath(scans_dir, scene + "/pose"))) scenes.push_back(scene);
  }
  return std::make_unique<ListedDataset>(
      DatasetInfo{kName, "ScanNet v2 SensReader exports (" + scans + ")", true, false, true, true}, options, scenes,
      [scans_dir](const std::string& name) { return OpenScanNetSequence(scans_dir, name); });
}

}  // namespace

void RegisterScanNet(DatasetRegistry& registry) {
  registry.Register(kName, "ScanNet v2 scans (SensReader export): mm depth, c2w pose files", OpenScanNet);
}

}  // namespace rrr
