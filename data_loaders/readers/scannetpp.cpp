// data_loaders/readers/scannetpp: ScanNet++ iPhone scenes -> frames at the depth resolution.
#include "data_loaders/readers/scannetpp.h"

#include <memory>

#include <opencv2/imgproc.hpp>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

constexpr char kName[] = "scannetpp";

Frame LoadScanNetPPFrame(const FrameRecord& record) {
  Frame frame;
  const std::string& depth_path = record.files.at("depth");
  frame.depth = DepthFromUint16(ReadUint16Image(depth_path), kMillimetre, {}, depth_path);
  if (frame.depth.cols != record.width || frame.depth.rows != record.height) {
    throw InputError(depth_path, "", "depth size differs from the scene's first frame",
                     std::to_string(record.width) + "x" + std::to_string(record.height));
  }
  const cv::Mat rgb = ReadRgbImage(record.files.at("image"));
  cv::resize(rgb, frame.image, frame.depth.size(), 0, 0, cv::INTER_LINEAR);
  frame.intrinsics = record.intrinsics;
  return frame;
}

SequencePtr OpenScanNetPPSequence(const std::string& data_dir, const std::string& name) {
  const std::string dir = JoinPath(data_dir, name + "/iphone");
  const std::string json_path = JoinPath(dir, "pose_intrinsic_imu.json");
  const nlohmann::json j = ReadJsonFile(json_path);
  if (!j.is_object()) throw InputError(json_path, "", "not an object", "{\"frame_NNNNNN\": {...}, ...}");
  std::vector<FrameRecord> records;
  double scale = 0.0;
  int width = 0, height = 0;
  for (auto it = j.begin(); it != j.end(); ++it) {  // nlohmann::json objects iterate in key order
    const std::string key = it.key();
    const std::string image = JoinPath(dir, "rgb/" + key + ".jpg"), depth = JoinPath(dir, "depth/" + key + ".png");
    if (!IsFile(image) || !IsFile(depth)) continue;
    const std::string where = json_path + " [" + key + "]";
    if (scale == 0.0) {
      // The RGB / depth resolution ratio, from the first frame (the toolkit's scale_factor).
      const cv::Mat d = ReadUint16Image(depth), c = ReadRgbImage(image);
      scale = static_cast<double>(d.cols) / c.cols;
      width = d.cols;
      height = d.rows;
    }
    const std::vector<double> kv = JsonNumbers(it.value(), "intrinsic", where, 9);
    const std::vector<double> pose = JsonNumbers(it.value(), "aligned_pose", where, 16);
    FrameRecord rec;
    rec.index = static_cast<int64_t>(records.size());
    rec.name = key;
    rec.timestamp = it.value().contains("timestamp") && it.value()["timestamp"].is_number()
                        ? it.value()["timestamp"].get<double>()
                        : static_cast<double>(TrailingNumber(key));
    rec.intrinsics = PinholeIntrinsics{kv[0] * scale, kv[4] * scale, kv[2] * scale, kv[5] * scale};
    rec.intrinsics.Check(where);
    rec.has_intrinsics = true;
    rec.width = width;
    rec.height = height;
    rec.world_from_cam = Rigid3::FromMatrix(Matrix4FromRowMajor(pose, 0, where, "aligned_pose"));
    rec.has_pose = true;
    rec.files["image"] = image;
    rec.files["depth"] = depth;
    records.push_back(std::move(rec));
  }
  return std::make_shared<Sequence>(SequenceInfo{kName, name, true, false, true, true}, std::move(records),
                                    LoadScanNetPPFrame);
}

DatasetPtr OpenScanNetPP(const DatasetOptions& options) {
  options.RequireKnownParams({});
  const std::string data_dir = JoinPath(options.root, "data");
  std::vector<std::string> names;
  for (const std::string& s : ListSubdirectories(data_dir)) {
    if (IsFile(JoinPath(data_dir, s + "/iphone/pose_intrinsic_imu.json"))) names.push_back(s);
  }
  return std::make_unique<ListedDataset>(
      DatasetInfo{kName, "ScanNet++ iPhone stream", true, false, true, true}, options, names,
      [data_dir](const std::string& name) { return OpenScanNetPPSequence(data_dir, name); });
}

}  // namespace

void RegisterScanNetPP(DatasetRegistry& registry) {
  registry.Register(kName, "ScanNet++ iPhone: mm depth, aligned_pose c2w (OpenCV), RGB resized to depth",
                    OpenScanNetPP);
}

}  // namespace rrr
