// data_loaders/readers/dl3dv: DL3DV-10K scenes (nerfstudio transforms.json) -> frames.
#include "data_loaders/readers/dl3dv.h"

#include <algorithm>
#include <memory>

#include <opencv2/imgcodecs.hpp>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

constexpr char kName[] = "dl3dv";

Frame LoadDl3dvFrame(const FrameRecord& record) {
  Frame frame;
  frame.image = ReadRgbImage(record.files.at("image"));
  if (frame.image.cols != record.width || frame.image.rows != record.height) {
    throw InputError(record.files.at("image"), "", "image size differs from the scene's other images",
                     std::to_string(record.width) + "x" + std::to_string(record.height));
  }
  frame.intrinsics = record.intrinsics;
  return frame;
}

SequencePtr OpenDl3dvSequence(const std::string& root, const std::string& name, const std::string& images) {
  const std::string dir = JoinPath(root, name);
  const std::string path = JoinPath(dir, "transforms.json");
  const nlohmann::json j = ReadJsonFile(path);
  const int w = StoredImageSize(JsonNumber(j, "w", path), path, "w");
  const int h = StoredImageSize(JsonNumber(j, "h", path), path, "h");
  PinholeIntrinsics k{JsonNumber(j, "fl_x", path), JsonNumber(j, "fl_y", path), JsonNumber(j, "cx", path),
                      JsonNumber(j, "cy", path)};
  k.Check(path);
  std::vector<NerfstudioFrame> items = ReadNerfstudioFrames(j, path);
  for (NerfstudioFrame& item : items) {
    std::string& file = item.file_path;
    if (!images.empty() && file.find('/') != std::string::npos) file = images + file.substr(file.find('/'));
  }
  int width = w, height = h;
  if (!items.empty()) {
    // The actual image size decides the intrinsics' scale (images_N folders are downsampled).
    const cv::Mat first = ReadRgbImage(JoinPath(dir, items.front().file_path));
    if (first.cols != width || first.rows != height) {
      k = k.Scaled(static_cast<double>(first.cols) / w, static_cast<double>(first.rows) / h);
      k.Check(path);  // a focal length near the largest double overflows when scaled up
      width = first.cols;
      height = first.rows;
    }
  }
  std::vector<FrameRecord> records;
  for (const NerfstudioFrame& item : items) {
    FrameRecord rec;
    rec.index = static_cast<int64_t>(records.size());
    rec.name = FileStem(item.file_path);
    rec.timestamp = static_cast<double>(rec.index);
    rec.world_from_cam = OpenCvFromOpenGlCamera(item.c2w_gl);
    rec.has_pose = true;
    rec.intrinsics = k;
    rec.has_intrinsics = true;
    rec.width = width;
    rec.height = height;
    rec.files["image"] = JoinPath(dir, item.file_path);
    records.push_back(std::move(rec));
  }
  return std::make_shared<Sequence>(SequenceInfo{kName, name, false, false, false, true}, std::move(records),
                                    LoadDl3dvFrame);
}

DatasetPtr OpenDl3dv(const DatasetOptions& options) {
  options.RequireKnownParams({"images"});
  const std::string images = options.Param("images");
  RequireDirectory(options.root, "DL3DV root");
  std::vector<std::string> names;
  for (const std::string& a : ListSubdirectories(options.root)) {
    if (IsFile(JoinPath(options.root, a + "/transforms.json"))) {
      names.push_back(a);
      continue;
    }
    for (const std::string& b : ListSubdirectories(JoinPath(options.root, a))) {
      if (IsFile(JoinPath(options.root, a + "/" + b + "/transforms.json"))) names.push_back(a + "/" + b);
    }
  }
  const std::string root = options.root;
  return std::make_unique<ListedDataset>(
      DatasetInfo{kName, "DL3DV-10K scenes (nerfstudio poses; no depth)", false, false, false, true}, options, names,
      [root, images](const std::string& name) { return OpenDl3dvSequence(root, name, images); });
}

}  // namespace

void RegisterDl3dv(DatasetRegistry& registry) {
  registry.Register(kName, "DL3DV-10K: nerfstudio transforms.json (OpenGL c2w); images only, no depth", OpenDl3dv);
}

}  // namespace rrr
