// data_loaders/frame_folder: reading and writing the color/ depth/ camera/ per-frame layout.
#include "data_loaders/frame_folder.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/npy.h"
#include "rrr/io/npz.h"
#include "rrr/io/trajectory_io.h"

namespace rrr {
namespace {

NpyArray MatrixToNpy(const Eigen::MatrixXd& m) {
  std::vector<float> values(static_cast<std::size_t>(m.size()));
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) values[static_cast<std::size_t>(r) * m.cols() + c] = static_cast<float>(m(r, c));
  return MakeNpyFloat32({m.rows(), m.cols()}, values.data());
}

Eigen::MatrixXd NpyToMatrix(const NpyArray& a, int rows, int cols, const std::string& source, const std::string& key) {
  if (a.shape != std::vector<int64_t>{rows, cols}) {
    std::string shape;
    for (int64_t d : a.shape) shape += (shape.empty() ? "" : "x") + std::to_string(d);
    throw InputError(source, key, "array has shape " + shape, std::to_string(rows) + "x" + std::to_string(cols));
  }
  const std::vector<double> v = a.ToFloat64();
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const double x =
          a.fortran_order ? v[static_cast<std::size_t>(c) * rows + r] : v[static_cast<std::size_t>(r) * cols + c];
      if (!std::isfinite(x)) throw InputError(source, key, "value is not finite", "finite numbers");
      m(r, c) = x;
    }
  return m;
}

bool IsFrameFolder(const std::string& dir) { return IsDirectory(JoinPath(dir, "color")); }

}  // namespace

std::string FrameFileStem(int64_t index) {
  RRR_CHECK(index >= 0) << "negative frame index";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%06lld", static_cast<long long>(index));
  return buffer;
}

void WriteFrameToFolder(const std::string& dir, int64_t index, const Frame& frame) {
  const std::string stem = FrameFileStem(index);
  CreateDirectories(JoinPath(dir, "color"));
  CreateDirectories(JoinPath(dir, "camera"));
  if (!frame.image.empty()) WriteRgbImage(JoinPath(dir, "color/" + stem + ".png"), frame.image);
  if (!frame.depth.empty()) {
    CreateDirectories(JoinPath(dir, "depth"));
    RRR_CHECK(frame.depth.type() == CV_32FC1 && frame.depth.isContinuous()) << "depth must be continuous float32";
    WriteNpy(JoinPath(dir, "depth/" + stem + ".npy"),
             MakeNpyFloat32({frame.depth.rows, frame.depth.cols}, frame.depth.ptr<float>()));
  }
  std::map<std::string, NpyArray> camera;
  camera["pose"] = MatrixToNpy(frame.world_from_cam.Matrix());
  camera["intrinsics"] = MatrixToNpy(frame.intrinsics.Matrix());
  WriteNpz(JoinPath(dir, "camera/" + stem + ".npz"), camera);
}

void WriteFolderTrajectory(const std::string& dir, const std::vector<double>& timestamps,
                           const std::vector<Rigid3>& world_from_cam) {
  RRR_CHECK(timestamps.size() == world_from_cam.size()) << "timestamps and poses differ in count";
  Trajectory t;
  for (std::size_t i = 0; i < timestamps.size(); ++i) t.Append(timestamps[i], world_from_cam[i]);
  WriteTumTrajectory(JoinPath(dir, "trajectory.tum"), t);
}

SequencePtr OpenFrameFolder(const std::string& dir, const std::string& name) {
  RequireDirectory(JoinPath(dir, "color"), "frame folder colour directory");
  std::vector<std::string> stems;
  for (const std::string& file : ListFiles(JoinPath(dir, "color"), ".png")) stems.push_back(FileStem(file));
  const std::string trajectory_path = JoinPath(dir, "trajectory.tum");
  Trajectory trajectory;
  const bool has_trajectory = IsFile(trajectory_path);
  if (has_trajectory) {
    trajectory = ReadTumTrajectory(trajectory_path);
    if (trajectory.size() != stems.size()) {
      throw InputError(trajectory_path, "",
                       "has " + std::to_string(trajectory.size()) + " poses but color/ has " +
                           std::to_string(stems.size()) + " images",
                       "one pose per frame");
    }
  }
  std::vector<FrameRecord> records;
  for (std::size_t i = 0; i < stems.size(); ++i) {
    FrameRecord rec;
    rec.name = stems[i];
    rec.files["image"] = JoinPath(dir, "color/" + stems[i] + ".png");
    rec.files["camera"] = JoinPath(dir, "camera/" + stems[i] + ".npz");
    const std::string depth = JoinPath(dir, "depth/" + stems[i] + ".npy");
    if (IsFile(depth)) rec.files["depth"] = depth;
    RequireFile(rec.files["camera"], "camera file of frame " + stems[i]);
    const auto arrays = ReadNpz(rec.files["camera"]);
    for (const char* key : {"pose", "intrinsics"}) {
      if (arrays.count(key) == 0) throw InputError(rec.files["camera"], key, "array missing", "pose and intrinsics");
    }
    const Eigen::Matrix4d pose = NpyToMatrix(arrays.at("pose"), 4, 4, rec.files["camera"], "pose");
    rec.world_from_cam = Rigid3::FromMatrix(pose);
    rec.has_pose = true;
    rec.intrinsics =
        PinholeIntrinsics::FromMatrix(NpyToMatrix(arrays.at("intrinsics"), 3, 3, rec.files["camera"], "intrinsics"));
    rec.intrinsics.Check(rec.files["camera"]);
    rec.has_intrinsics = true;
    rec.timestamp = has_trajectory ? trajectory.timestamps[i] : static_cast<double>(i);
    records.push_back(std::move(rec));
  }
  SequenceInfo info;
  info.dataset = "frame_folder";
  info.name = name.empty() ? std::filesystem::path(dir).filename().string() : name;
  info.metric = false;  // unknown: the layout carries no unit
  info.has_depth = IsDirectory(JoinPath(dir, "depth"));
  return std::make_shared<Sequence>(info, std::move(records), [](const FrameRecord& rec) {
    Frame f;
    f.image = ReadRgbImage(rec.files.at("image"));
    const auto depth = rec.files.find("depth");
    if (depth != rec.files.end()) {
      const NpyArray a = ReadNpy(depth->second);
      if (a.shape.size() != 2 || a.shape[0] != f.image.rows || a.shape[1] != f.image.cols || a.fortran_order) {
        throw InputError(depth->second, "shape", "depth shape does not match the image",
                         std::to_string(f.image.rows) + "x" + std::to_string(f.image.cols) + " C-order");
      }
      const std::vector<float> v = a.ToFloat32();
      f.depth = cv::Mat(f.image.rows, f.image.cols, CV_32FC1);
      std::copy(v.begin(), v.end(), f.depth.ptr<float>());
    }
    return f;
  });
}

void RegisterFrameFolderDataset(DatasetRegistry& registry) {
  registry.Register("frame_folder",
                    "color/ depth/ camera/ per-frame folders (rrr synth, rrr reconstruct, CUT3R, R^3 demo)",
                    [](const DatasetOptions& o) -> DatasetPtr {
                      o.RequireKnownParams({});
                      RequireDirectory(o.root, "frame folder root");
                      std::vector<std::string> names;
                      const bool single = IsFrameFolder(o.root);
                      if (single) {
                        names.push_back(std::filesystem::path(o.root).filename().string());
                      } else {
                        for (const std::string& sub : ListSubdirectories(o.root))
                          if (IsFrameFolder(JoinPath(o.root, sub))) names.push_back(sub);
                      }
                      DatasetInfo info{"frame_folder", "per-frame folders", false, false, true, true};
                      const std::string root = o.root;
                      return std::make_unique<ListedDataset>(info, o, names, [root, single](const std::string& name) {
                        return OpenFrameFolder(single ? root : JoinPath(root, name), name);
                      });
                    });
}

}  // namespace rrr
