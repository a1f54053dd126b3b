// rrr/export/output_folder: see output_folder.h.
#include "rrr/export/output_folder.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include <nlohmann/json.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/image_io.h"
#include "rrr/io/npy.h"
#include "rrr/io/npz.h"

namespace rrr {
namespace fs = std::filesystem;

namespace {

std::string Stem(int64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06lld", static_cast<long long>(index));
  return buf;
}

// A float array of exactly `shape` from an npz entry or npy file; InputError naming source / field.
std::vector<double> ExactArray(const NpyArray& a, const std::vector<int64_t>& shape, const std::string& source,
                               const std::string& field) {
  if (a.shape != shape || a.fortran_order) {
    std::string want = "(";
    for (size_t k = 0; k < shape.size(); ++k) want += (k ? ", " : "") + std::to_string(shape[k]);
    throw InputError(source, field, "has another shape or order", "a C-order array of shape " + want + ")");
  }
  std::vector<double> v = a.ToFloat64();
  for (double x : v) {
    if (!std::isfinite(x)) throw InputError(source, field, "holds a value that is not finite", "finite numbers");
  }
  return v;
}

}  // namespace

OutputFolder::OutputFolder(const std::string& dir, int64_t frames) : dir_(dir) {
  const fs::path cameras = fs::path(dir) / "camera";
  if (!fs::is_directory(cameras)) {
    throw InputError(dir, "camera/", "no such folder", "an output folder of rrr reconstruct (camera/NNNNNN.npz)");
  }
  const std::regex name(R"(\d{6}\.npz)");
  std::vector<int64_t> found;
  for (const auto& entry : fs::directory_iterator(cameras)) {
    const std::string file = entry.path().filename().string();
    if (std::regex_match(file, name)) found.push_back(std::stoll(file.substr(0, 6)));
  }
  if (found.empty())
    throw InputError(cameras.string(), "", "holds no NNNNNN.npz file", "the cameras of a reconstruction");
  std::sort(found.begin(), found.end());
  const int64_t expected = frames >= 0 ? frames : static_cast<int64_t>(found.size());
  RRR_CHECK(expected >= 1) << "an output folder of no frames";
  for (int64_t k = 0; k < expected; ++k) {
    if (k >= static_cast<int64_t>(found.size()) || found[static_cast<size_t>(k)] != k) {
      throw InputError(CameraPath(k), "", "missing",
                       "camera files numbered 0 .. " + std::to_string(expected - 1) + " without a gap");
    }
  }
  found.resize(static_cast<size_t>(expected));
  count_ = static_cast<int64_t>(found.size());
  const fs::path tum = fs::path(dir) / "trajectory.tum";
  if (fs::exists(tum)) {
    Trajectory trajectory = ReadTumTrajectory(tum.string());
    if (static_cast<int64_t>(trajectory.size()) >= count_) {
      trajectory.world_from_cam.resize(static_cast<size_t>(count_));
      tum_poses_ = std::move(trajectory.world_from_cam);
    }
  }
}

std::string OutputFolder::CameraPath(int64_t i) const {
  return (fs::path(dir_) / "camera" / (Stem(i) + ".npz")).string();
}
std::string OutputFolder::DepthPath(int64_t i) const {
  return (fs::path(dir_) / "depth" / (Stem(i) + ".npy")).string();
}
std::string OutputFolder::ConfidencePath(int64_t i) const {
  return (fs::path(dir_) / "conf" / (Stem(i) + ".npy")).string();
}
std::string OutputFolder::ColorPath(int64_t i) const {
  return (fs::path(dir_) / "color" / (Stem(i) + ".png")).string();
}

bool OutputFolder::has_depth() const { return fs::exists(DepthPath(0)) && fs::exists(ConfidencePath(0)); }
bool OutputFolder::has_color() const { return fs::exists(ColorPath(0)); }

void WriteCameraFile(const std::string& path, const Rigid3& world_from_cam, const PinholeIntrinsics& intrinsics) {
  const Eigen::Matrix4d pose = world_from_cam.Matrix();
  const Eigen::Matrix3d k = intrinsics.Matrix();
  float pose_f[16], k_f[9];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) pose_f[r * 4 + c] = static_cast<float>(pose(r, c));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) k_f[r * 3 + c] = static_cast<float>(k(r, c));
  WriteNpz(path, {{"pose", MakeNpyFloat32({4, 4}, pose_f)}, {"intrinsics", MakeNpyFloat32({3, 3}, k_f)}});
}

RunEvents ReadRunEvents(const std::string& dir) {
  RunEvents events;
  const fs::path path = fs::path(dir) / "keyframes.json";
  if (!fs::exists(path)) return events;
  try {
    const nlohmann::json k = nlohmann::json::parse(ReadFileToString(path.string()));
    // An admission or rejection follows the "frame" event of the frame it is about (stream frame ids).
    std::map<int64_t, int64_t> output_of;
    int64_t last_output = -1;
    for (const auto& e : k.at("events")) {
      const std::string type = e.at("type").get<std::string>();
      if (type == "frame") {
        last_output = e.at("output").get<int64_t>();
        output_of[e.at("frame").get<int64_t>()] = last_output;
      } else if (type == "admission") {
        const auto found = output_of.find(e.at("frame").get<int64_t>());
        if (found != output_of.end()) events.keyframes.insert(found->second);
      } else if (type == "rejection") {
        events.rejected_after.push_back(last_output);
      }
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string(), "events", e.what(), "the keyframes.json rrr reconstruct writes");
  }
  return events;
}

std::pair<int, int> OutputFolder::ImageSize(int64_t index) const {
  const std::string color = ColorPath(index);
  if (fs::exists(color)) {
    // PNG: 8-byte signature, then the IHDR chunk: length, "IHDR", width and height (big-endian).
    std::ifstream in(color, std::ios::binary);
    unsigned char header[24] = {};
    in.read(reinterpret_cast<char*>(header), sizeof(header));
    static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (!in || std::memcmp(header, kSignature, 8) != 0 || std::memcmp(header + 12, "IHDR", 4) != 0) {
      throw InputError(color, "header", "not a PNG file", "the color/NNNNNN.png rrr reconstruct writes");
    }
    auto be32 = [&](int at) {
      return (uint32_t{header[at]} << 24) | (uint32_t{header[at + 1]} << 16) | (uint32_t{header[at + 2]} << 8) |
             header[at + 3];
    };
    const uint32_t width = be32(16), height = be32(20);
    if (width < 1 || height < 1 || width > (1u << 16) || height > (1u << 16)) {
      throw InputError(color, "IHDR", "implausible size " + std::to_string(width) + " x " + std::to_string(height),
                       "an image of 1 .. 65536 pixels a side");
    }
    return {static_cast<int>(width), static_cast<int>(height)};
  }
  if (has_depth()) {
    const OutputFrame f = Read(index, true, false);
    return {f.width, f.height};
  }
  return {0, 0};
}

OutputFrame OutputFolder::Read(int64_t index, bool depth, bool color) const {
  RRR_CHECK(index >= 0 && index < count_) << "output frame " << index << " of " << count_;
  OutputFrame f;
  f.index = index;
  f.stem = Stem(index);
  const std::string camera = CameraPath(index);
  const std::map<std::string, NpyArray> npz = ReadNpz(camera);
  for (const char* key : {"pose", "intrinsics"}) {
    if (npz.count(key) == 0) throw InputError(camera, key, "missing", "arrays pose (4, 4) and intrinsics (3, 3)");
  }
  const std::vector<double> pose = ExactArray(npz.at("pose"), {4, 4}, camera, "pose");
  const std::vector<double> k = ExactArray(npz.at("intrinsics"), {3, 3}, camera, "intrinsics");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = pose[r * 4 + c];
  const Eigen::Matrix3d rotation = m.topLeftCorner<3, 3>();
  // float32 storage: a rotation to ~1e-6; 1e-4 catches a matrix that is not one.
  if ((rotation * rotation.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-4 ||
      rotation.determinant() < 0.0 || (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6) {
    throw InputError(camera, "pose", "is not a rigid transform", "[[R, t], [0, 0, 0, 1]] with R a rotation");
  }
  f.world_from_cam = Rigid3::FromMatrix(m);
  f.world_from_cam.rotation() = Eigen::Quaterniond(rotation).normalized().toRotationMatrix();
  if (!tum_poses_.empty()) {
    // The same pose at float32 precision, or the folder mixes two runs.
    const Rigid3& exact = tum_poses_[static_cast<size_t>(index)];
    const double scale = 1.0 + exact.translation().norm();
    if ((exact.rotation() - f.world_from_cam.rotation()).cwiseAbs().maxCoeff() > 1e-4 ||
        (exact.translation() - f.world_from_cam.translation()).norm() > 1e-4 * scale) {
      throw InputError(camera, "pose",
                       "differs from line " + std::to_string(index + 1) + " of the poses in " +
                           (fs::path(dir_) / "trajectory.tum").string(),
                       "the camera files and trajectory.tum of one run");
    }
    f.world_from_cam = exact;
  }
  f.intrinsics = PinholeIntrinsics{k[0], k[4], k[2], k[5]};
  if (k[1] != 0.0 || k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0) {
    throw InputError(camera, "intrinsics", "is not a pinhole matrix", "[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]");
  }
  f.intrinsics.Check(camera);

  if (depth && has_depth()) {
    const std::string depth_path = DepthPath(index), conf_path = ConfidencePath(index);
    const NpyArray d = ReadNpy(depth_path);
    if (d.shape.size() != 2 || d.shape[0] < 1 || d.shape[1] < 1 || d.fortran_order) {
      throw InputError(depth_path, "shape", "is not a C-order 2-D array", "(H, W) float32 depth");
    }
    f.height = static_cast<int>(d.shape[0]);
    f.width = static_cast<int>(d.shape[1]);
    f.depth = d.ToFloat32();
    const NpyArray c = ReadNpy(conf_path);
    if (c.shape != d.shape || c.fortran_order) {
      throw InputError(conf_path, "shape", "differs from " + depth_path + "'s", "the depth map's (H, W)");
    }
    f.confidence = c.ToFloat32();
  }
  if (color && has_color()) {
    const std::string color_path = ColorPath(index);
    f.color = ReadImageRgb8(color_path);
    if (f.width == 0) {
      f.width = f.color.width;
      f.height = f.color.height;
    } else if (f.color.width != f.width || f.color.height != f.height) {
      throw InputError(
          color_path, "size",
          std::to_string(f.color.width) + " x " + std::to_string(f.color.height) + " differs from the depth map",
          std::to_string(f.width) + " x " + std::to_string(f.height));
    }
  }
  return f;
}

}  // namespace rrr
