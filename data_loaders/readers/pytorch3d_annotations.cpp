// data_loaders/readers/pytorch3d_annotations: CO3D-style frame annotations.
#include "data_loaders/readers/pytorch3d_annotations.h"

#include <algorithm>
#include <map>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

const nlohmann::json& Object(const nlohmann::json& j, const char* key, const std::string& source) {
  if (!j.contains(key) || !j[key].is_object()) throw InputError(source, key, "missing or not an object", "an object");
  return j[key];
}

bool HasString(const nlohmann::json& j, const std::string& key) {
  return j.is_object() && j.contains(key) && j[key].is_string();
}

}  // namespace

std::vector<PyTorch3DFrameAnnotation> ReadPyTorch3DFrameAnnotations(const std::string& path) {
  const nlohmann::json root =
      (EndsWith(path, ".jgz") || EndsWith(path, ".gz")) ? ReadGzipJsonFile(path) : ReadJsonFile(path);
  if (!root.is_array()) throw InputError(path, "", "not a list of frame annotations", "a JSON array");
  std::vector<PyTorch3DFrameAnnotation> out;
  out.reserve(root.size());
  for (std::size_t i = 0; i < root.size(); ++i) {
    const nlohmann::json& f = root[i];
    const std::string where = path + " [record " + std::to_string(i) + "]";
    if (!f.is_object()) throw InputError(where, "", "record is not an object", "a frame annotation object");
    PyTorch3DFrameAnnotation a;
    a.sequence_name = JsonString(f, "sequence_name", where);
    if (HasString(f, "camera_name")) a.camera_name = f["camera_name"].get<std::string>();
    const double number = JsonNumber(f, "frame_number", where);
    a.frame_number = StoredInteger(number, where, "frame_number");
    if (f.contains("frame_timestamp") && f["frame_timestamp"].is_number()) {
      a.timestamp = JsonNumber(f, "frame_timestamp", where);
    } else {
      a.timestamp = number;
    }
    const nlohmann::json& image = Object(f, "image", where);
    a.image_path = JsonString(image, "path", where + " image");
    const std::vector<double> size = JsonNumbers(image, "size", where + " image", 2);
    if (!(size[0] >= 1 && size[1] >= 1 && size[0] <= 100000 && size[1] <= 100000)) {
      throw InputError(where, "image.size", "implausible image size", "[H, W] positive");
    }
    a.height = static_cast<int>(size[0]);
    a.width = static_cast<int>(size[1]);
    if (f.contains("depth") && f["depth"].is_object()) {
      const nlohmann::json& depth = f["depth"];
      if (HasString(depth, "path")) a.depth_path = depth["path"].get<std::string>();
      if (depth.contains("scale_adjustment") && !depth["scale_adjustment"].is_null()) {
        a.depth_scale = JsonNumber(depth, "scale_adjustment", where + " depth");
      }
      if (HasString(depth, "mask_path")) a.depth_mask_path = depth["mask_path"].get<std::string>();
    }
    if (f.contains("mask") && f["mask"].is_object() && HasString(f["mask"], "path")) {
      a.mask_path = f["mask"]["path"].get<std::string>();
    }
    const nlohmann::json& vp = Object(f, "viewpoint", where);
    const std::string vsrc = where + " viewpoint";
    const std::vector<double> r = JsonNumbers(vp, "R", vsrc, 9);
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) a.R(row, col) = r[3 * row + col];
    }
    const std::vector<double> t = JsonNumbers(vp, "T", vsrc, 3);
    a.T = Eigen::Vector3d(t[0], t[1], t[2]);
    const std::vector<double> fl = JsonNumbers(vp, "focal_length", vsrc, 2);
    a.focal_length = Eigen::Vector2d(fl[0], fl[1]);
    const std::vector<double> pp = JsonNumbers(vp, "principal_point", vsrc, 2);
    a.principal_point = Eigen::Vector2d(pp[0], pp[1]);
    if (HasString(vp, "intrinsics_format")) a.intrinsics_format = vp["intrinsics_format"].get<std::string>();
    out.push_back(std::move(a));
  }
  return out;
}

namespace {

// `depth_scale` is the record's depth.scale_adjustment (kept out of FrameRecord::files, which lists files).
Frame LoadPyTorch3DFrame(const FrameRecord& record, double depth_scale) {
  Frame frame;
  frame.image = ReadRgbImage(record.files.at("image"));
  const auto depth_it = record.files.find("depth");
  if (depth_it != record.files.end()) {
    cv::Mat depth = DepthFromFloat16Bits(ReadUint16Image(depth_it->second), depth_scale, depth_it->second);
    const auto mask_it = record.files.find("depth_mask");
    if (mask_it != record.files.end()) {
      const cv::Mat mask = ReadGrayImage(mask_it->second);
      if (mask.size() != depth.size()) {
        throw InputError(mask_it->second, "", "depth mask size differs from the depth map", "the depth map's size");
      }
      depth.setTo(0.0f, mask == 0);
    }
    frame.depth = DepthAtImageSize(depth, frame.image.size());
  }
  frame.intrinsics = record.intrinsics;
  return frame;
}

}  // namespace

SequencePtr MakePyTorch3DSequence(const std::string& dataset, const std::string& name, const std::string& base,
                                  std::vector<PyTorch3DFrameAnnotation> frames, bool metric, bool dynamic,
                                  const std::string& source) {
  std::sort(frames.begin(), frames.end(), [](const auto& a, const auto& b) { return a.frame_number < b.frame_number; });
  std::vector<FrameRecord> records;
  // Keyed by image path, which identifies the frame even in a re-indexed subset sequence.
  auto scales = std::make_shared<std::map<std::string, double>>();
  for (const PyTorch3DFrameAnnotation& a : frames) {
    (*scales)[JoinPath(base, a.image_path)] = a.depth_scale;
    FrameRecord rec;
    rec.index = static_cast<int64_t>(records.size());
    rec.name = FileStem(a.image_path);
    rec.timestamp = a.timestamp;
    const std::string where = source + " [" + a.sequence_name + " frame " + std::to_string(a.frame_number) + "]";
    rec.world_from_cam = WorldFromCamFromPyTorch3D(a.R, a.T);
    RequireFinitePose(rec.world_from_cam, where, "viewpoint");
    rec.has_pose = true;
    rec.intrinsics =
        IntrinsicsFromPyTorch3DNdc(a.focal_length, a.principal_point, a.width, a.height, a.intrinsics_format, source);
    rec.intrinsics.Check(where);
    rec.has_intrinsics = true;
    rec.width = a.width;
    rec.height = a.height;
    rec.files["image"] = JoinPath(base, a.image_path);
    if (!a.depth_path.empty()) {
      rec.files["depth"] = JoinPath(base, a.depth_path);
      if (!a.depth_mask_path.empty()) rec.files["depth_mask"] = JoinPath(base, a.depth_mask_path);
    }
    records.push_back(std::move(rec));
  }
  return std::make_shared<Sequence>(
      SequenceInfo{dataset, name, metric, dynamic, true, true}, std::move(records),
      [scales](const FrameRecord& r) { return LoadPyTorch3DFrame(r, scales->at(r.files.at("image"))); });
}

}  // namespace rrr
