// data_loaders/eval_readers/nrgbd: Neural RGB-D synthetic scenes.
#include "data_loaders/eval_readers/nrgbd.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"

namespace rrr {
namespace {

// The 4x4 blocks of poses.txt; a block with any nan is returned as a NaN matrix.
std::vector<Eigen::Matrix4d> ReadPoseBlocks(const std::string& path) {
  std::istringstream lines(ReadFileToString(path));
  std::string line;
  long number = 0;
  std::vector<double> values;
  while (std::getline(lines, line)) {
    ++number;
    std::istringstream fields(line);
    std::string field;
    int count = 0;
    while (fields >> field) {
      char* end = nullptr;
      const double v = std::strtod(field.c_str(), &end);
      if (end != field.c_str() + field.size() || std::isinf(v)) {
        throw InputError(path, LineLocation(number), "'" + field + "' is not a number", "numbers or nan");
      }
      values.push_back(v);
      ++count;
    }
    if (count != 0 && count != 4)
      throw InputError(path, LineLocation(number), "row has " + std::to_string(count) + " numbers", "4");
  }
  if (values.size() % 16 != 0) throw InputError(path, "", "number count is not a multiple of 16", "4x4 blocks");
  std::vector<Eigen::Matrix4d> blocks(values.size() / 16);
  for (std::size_t b = 0; b < blocks.size(); ++b)
    for (int i = 0; i < 16; ++i) blocks[b](i / 4, i % 4) = values[b * 16 + i];
  return blocks;
}

SequencePtr OpenNrgbdSequence(const DatasetOptions& o, const std::string& name) {
  const std::string dir = JoinPath(o.root, name);
  std::vector<std::string> images = ListFiles(JoinPath(dir, "images"), ".png");
  std::sort(images.begin(), images.end(), [](const std::string& a, const std::string& b) {
    return TrailingNumber(FileStem(a)) < TrailingNumber(FileStem(b));
  });
  const std::string poses_path = JoinPath(dir, "poses.txt");
  const std::vector<Eigen::Matrix4d> poses = ReadPoseBlocks(poses_path);
  if (poses.size() != images.size()) {
    throw InputError(
        poses_path, "",
        "has " + std::to_string(poses.size()) + " poses but images/ has " + std::to_string(images.size()) + " images",
        "one 4x4 block per image");
  }
  const PinholeIntrinsics k{554.2562584220408, 554.2562584220408, 320, 240};
  std::vector<FrameRecord> records;
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (!poses[i].allFinite()) continue;  // no ground truth for this frame
    const long long n = TrailingNumber(FileStem(images[i]));
    FrameRecord rec;
    rec.name = FileStem(images[i]);
    rec.timestamp = static_cast<double>(n);
    rec.files["image"] = JoinPath(dir, "images/" + images[i]);
    rec.files["depth"] = JoinPath(dir, "depth/depth" + std::to_string(n) + ".png");
    rec.has_pose = true;
    rec.world_from_cam = OpenCvFromOpenGlCamera(poses[i]);
    rec.has_intrinsics = true;
    rec.intrinsics = k;
    records.push_back(std::move(rec));
  }
  if (records.empty()) throw InputError(dir, "", "no frames with valid poses", "images/img<i>.png and poses.txt");
  SequenceInfo info{"nrgbd", name, true, false, true, true};
  auto full = std::make_shared<Sequence>(info, std::move(records), [](const FrameRecord& rec) {
    Frame f;
    f.image = ReadRgbImage(rec.files.at("image"));
    f.depth = DepthFromUint16(ReadUint16Image(rec.files.at("depth")), kMillimetre, {}, rec.files.at("depth"));
    ZeroDepthOutsideRange(f.depth, 0.0, 10.0);
    return f;
  });
  return SubsetSequence(full, o.IntParam("first", 0, 0), o.IntParam("stride", 1, 1), o.IntParam("max_frames", 0, 0));
}

}  // namespace

void RegisterNrgbd(DatasetRegistry& registry) {
  registry.Register("nrgbd", "Neural RGB-D scenes (OpenGL c2w poses.txt, mm depth)",
                    [](const DatasetOptions& o) -> DatasetPtr {
                      o.RequireKnownParams({"first", "stride", "max_frames"});
                      RequireDirectory(o.root, "NRGBD root");
                      std::vector<std::string> names;
                      for (const std::string& scene : ListSubdirectories(o.root))
                        if (IsFile(JoinPath(o.root, scene + "/poses.txt"))) names.push_back(scene);
                      DatasetInfo info{"nrgbd", "Neural RGB-D", true, false, true, true};
                      return std::make_unique<ListedDataset>(
                          info, o, names, [o](const std::string& name) { return OpenNrgbdSequence(o, name); });
                    });
}

}  // namespace rrr
