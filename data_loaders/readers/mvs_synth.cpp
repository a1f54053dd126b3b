// data_loaders/readers/mvs_synth: MVS-Synth sequences -> frames.
#include "data_loaders/readers/mvs_synth.h"

#include <cmath>
#include <memory>

#include <Eigen/LU>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

constexpr char kName[] = "mvs_synth";

Frame LoadMvsSynthFrame(const FrameRecord& record) {
  Frame frame;
  frame.image = ReadRgbImage(record.files.at("image"));
  frame.depth = ReadFloatExr(record.files.at("depth"));
  frame.sky_mask = cv::Mat::zeros(frame.depth.size(), CV_8UC1);
  for (int r = 0; r < frame.depth.rows; ++r) {
    for (int c = 0; c < frame.depth.cols; ++c) {
      float& d = frame.depth.at<float>(r, c);
      if (std::isinf(d)) frame.sky_mask.at<uint8_t>(r, c) = 255;
      if (!std::isfinite(d)) d = 0.0f;
    }
  }
  frame.intrinsics = record.intrinsics;
  return frame;
}

SequencePtr OpenMvsSynthSequence(const std::string& base, const std::string& name) {
  const std::string dir = JoinPath(base, name);
  Eigen::Matrix4d swap = Eigen::Matrix4d::Identity();
  swap.topLeftCorner<2, 2>() << 0, 1, 1, 0;
  std::vector<FrameRecord> records;
  for (const std::string& file : ListFiles(JoinPath(dir, "poses"), ".json")) {
    const std::string path = JoinPath(dir, "poses/" + file);
    const nlohmann::json j = ReadJsonFile(path);
    FrameRecord rec;
    rec.index = static_cast<int64_t>(records.size());
    rec.name = FileStem(file);
    rec.timestamp = static_cast<double>(TrailingNumber(file));
    rec.intrinsics = PinholeIntrinsics{JsonNumber(j, "f_x", path), JsonNumber(j, "f_y", path),
                                       JsonNumber(j, "c_x", path), JsonNumber(j, "c_y", path)};
    rec.intrinsics.Check(path);
    rec.has_intrinsics = true;
    const Eigen::Matrix4d extrinsic = Matrix4FromRowMajor(JsonNumbers(j, "extrinsic", path, 16), 0, path, "extrinsic");
    const Rigid3 c2w_left = WorldFromCamFromExtrinsic(Rigid3::FromMatrix(extrinsic));
    RequireFinitePose(c2w_left, path, "extrinsic");
    const Rigid3 c2w = Rigid3::FromMatrix(Eigen::Matrix4d(swap * c2w_left.Matrix()));
    if (!(c2w.rotation().determinant() > 0.5)) {
      throw InputError(path, "extrinsic", "rotation is proper before the x/y world swap",
                       "MVS-Synth's left-handed extrinsics (rotation determinant -1)");
    }
    rec.world_from_cam = c2w;
    rec.has_pose = true;
    rec.files["image"] = JoinPath(dir, "images/" + rec.name + ".png");
    rec.files["depth"] = JoinPath(dir, "depths/" + rec.name + ".exr");
    records.push_back(std::move(rec));
  }
  return std::make_shared<Sequence>(SequenceInfo{kName, name, true, true, true, true}, std::move(records),
                                    LoadMvsSynthFrame);
}

DatasetPtr OpenMvsSynth(const DatasetOptions& options) {
  options.RequireKnownParams({"resolution"});
  const std::string res = options.Param("resolution", "720");
  if (res != "720" && res != "540" && res != "1080") {
    throw InputError("option", "params resolution", "unknown resolution '" + res + "'", "720, 540 or 1080");
  }
  const std::string base = JoinPath(options.root, "GTAV_" + res);
  std::vector<std::string> names;
  for (const std::string& s : ListSubdirectories(base)) {
    if (IsDirectory(JoinPath(base, s + "/poses"))) names.push_back(s);
  }
  return std::make_unique<ListedDataset>(DatasetInfo{kName, "MVS-Synth GTAV_" + res, true, true, true, true}, options,
                                         names,
                                         [base](const std::string& name) { return OpenMvsSynthSequence(base, name); });
}

}  // namespace

void RegisterMvsSynth(DatasetRegistry& registry) {
  registry.Register(kName, "MVS-Synth: EXR depth (inf = sky), JSON w2c extrinsics of a left-handed world",
                    OpenMvsSynth);
}

}  // namespace rrr
