// data_loaders/readers/mapfree: Map-free scenes and their two sequences -> frames.
#include "data_loaders/readers/mapfree.h"

#include <map>
#include <memory>
#include <sstream>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/geometry/rotation.h"
#include "rrr/io/text_format.h"

namespace rrr {
namespace {

constexpr char kName[] = "mapfree";

Frame LoadMapFreeFrame(const FrameRecord& record) {
  Frame frame;
  frame.image = ReadRgbImage(record.files.at("image"));
  frame.intrinsics = record.intrinsics;
  return frame;
}

// "name v1 v2 ..." lines (comment lines with '#' skipped) -> name -> numbers; exactly `count` numbers.
std::map<std::string, std::vector<double>> ReadNamedRows(const std::string& path, std::size_t count,
                                                         const std::string& expected) {
  std::istringstream in(ReadFileToString(path));
  std::map<std::string, std::vector<double>> rows;
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find('#') != std::string::npos || line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream fields(line);
    std::string name;
    fields >> name;
    std::string rest;
    std::getline(fields, rest);
    std::vector<double> values = ParseNumberLine(rest, path, number);
    if (values.size() != count) {
      throw InputError(path, LineLocation(number), "has " + std::to_string(values.size()) + " numbers", expected);
    }
    rows[name] = std::move(values);
  }
  return rows;
}

SequencePtr OpenMapFreeSequence(const std::string& split_dir, const std::string& name) {
  const std::string scene = name.substr(0, name.find('/')), seq = name.substr(name.find('/') + 1);
  const std::string dir = JoinPath(split_dir, scene);
  const std::string pose_path = JoinPath(dir, "poses.txt"), k_path = JoinPath(dir, "intrinsics.txt");
  const auto poses = ReadNamedRows(pose_path, 7, "image qw qx qy qz tx ty tz");
  const auto intr = ReadNamedRows(k_path, 6, "image fx fy cx cy W H");
  std::vector<FrameRecord> records;
  for (const std::string& file : ListFiles(JoinPath(dir, seq), ".jpg")) {
    const std::string key = seq + "/" + file;
    const auto p = poses.find(key);
    if (p == poses.end()) continue;  // test queries have no public pose
    const auto k = intr.find(key);
    if (k == intr.end()) {
      throw InputError(k_path, key, "no intrinsics for an image with a pose", "one intrinsics line per image");
    }
    const std::vector<double>& q = p->second;
    FrameRecord rec;
    rec.index = static_cast<int64_t>(records.size());
    rec.name = FileStem(file);
    rec.timestamp = static_cast<double>(TrailingNumber(file));
    rec.world_from_cam = WorldFromCamFromExtrinsic(
        Rigid3(RotationFromStoredQuaternion(QuaternionFromWxyz(q[0], q[1], q[2], q[3]), pose_path, key),
               Eigen::Vector3d(q[4], q[5], q[6])));
    RequireFinitePose(rec.world_from_cam, pose_path, key);
    rec.has_pose = true;
    rec.intrinsics = PinholeIntrinsics{k->second[0], k->second[1], k->second[2], k->second[3]};
    rec.intrinsics.Check(k_path + " (" + key + ")");
    rec.has_intrinsics = true;
    rec.width = StoredImageSize(k->second[4], k_path, key + " W");
    rec.height = StoredImageSize(k->second[5], k_path, key + " H");
    rec.files["image"] = JoinPath(dir, key);
    records.push_back(std::move(rec));
  }
  return std::make_shared<Sequence>(SequenceInfo{kName, name, true, false, false, true}, std::move(records),
                                    LoadMapFreeFrame);
}

DatasetPtr OpenMapFree(const DatasetOptions& options) {
  options.RequireKnownParams({});
  if (options.split != "train" && options.split != "val" && options.split != "test") {
    throw InputError("option", "split", "unknown MapFree split '" + options.split + "'", "train, val or test");
  }
  const std::string split_dir = JoinPath(options.root, options.split);
  std::vector<std::string> names;
  for (const std::string& scene : ListSubdirectories(split_dir)) {
    if (!IsFile(JoinPath(split_dir, scene + "/poses.txt"))) continue;
    for (const std::string& seq : ListSubdirectories(JoinPath(split_dir, scene))) {
      if (seq.rfind("seq", 0) == 0) names.push_back(scene + "/" + seq);
    }
  }
  return std::make_unique<ListedDataset>(
      DatasetInfo{kName, "Map-free Relocalization (split " + options.split + "; no depth)", true, false, false, true},
      options, names, [split_dir](const std::string& name) { return OpenMapFreeSequence(split_dir, name); });
}

}  // namespace

void RegisterMapFree(DatasetRegistry& registry) {
  registry.Register(kName, "Map-free Relocalization: w2c poses.txt (qw qx qy qz t), intrinsics.txt; no GT depth",
                    OpenMapFree);
}

}  // namespace rrr
