// data_loaders/readers/tartanair: TartanAir trajectories -> frames.
#include "data_loaders/readers/tartanair.h"

#include <memory>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"
#include "rrr/geometry/rotation.h"
#include "rrr/io/npy.h"

namespace rrr {
namespace {

constexpr char kName[] = "tartanair";
constexpr double kSkyDepth = 1000.0;
const PinholeIntrinsics kIntrinsics{320.0, 320.0, 320.0, 240.0};

Frame LoadTartanAirFrame(const FrameRecord& record) {
  Frame frame;
  frame.image = ReadRgbImage(record.files.at("image"));
  const std::string& depth_path = record.files.at("depth");
  const NpyArray array = ReadNpy(depth_path);
  if (array.shape.size() != 2 || array.fortran_order) {
    throw InputError(depth_path, "shape", "depth array is not a 2-D C-order array", "(H, W) float32");
  }
  const std::vector<float> values = array.ToFloat32();
  frame.depth = cv::Mat(static_cast<int>(array.shape[0]), static_cast<int>(array.shape[1]), CV_32FC1);
  std::copy(values.begin(), values.end(), frame.depth.ptr<float>());
  frame.sky_mask = cv::Mat::zeros(frame.depth.size(), CV_8UC1);
  for (int r = 0; r < frame.depth.rows; ++r) {
    for (int c = 0; c < frame.depth.cols; ++c) {
      float& d = frame.depth.at<float>(r, c);
      if (d >= kSkyDepth) {
        frame.sky_mask.at<uint8_t>(r, c) = 255;
        d = 0.0f;
      }
    }
  }
  frame.intrinsics = record.intrinsics;
  return frame;
}

SequencePtr OpenTartanAirSequence(const std::string& root, const std::string& name, const std::string& camera) {
  const std::string dir = JoinPath(root, name);
  const std::string pose_path = JoinPath(dir, "pose_" + camera + ".txt");
  RequireFile(pose_path, "TartanAir pose file");
  std::vector<long> lines;
  const auto rows = ReadNumberTable(pose_path, 0, &lines);
  const std::string image_dir = JoinPath(dir, "image_" + camera);
  const std::string depth_dir = JoinPath(dir, "depth_" + camera);
  const std::vector<std::string> images = ListFiles(image_dir, "_" + camera + ".png");
  if (images.size() != rows.size()) {
    throw InputError(
        pose_path, "",
        std::to_string(rows.size()) + " poses but " + std::to_string(images.size()) + " images in " + image_dir,
        "one pose line per image");
  }
  std::vector<FrameRecord> records;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& row = rows[i];
    if (row.size() != 7) {
      throw InputError(pose_path, LineLocation(lines[i]), "has " + std::to_string(row.size()) + " numbers",
                       "tx ty tz qx qy qz qw");
    }
    const std::string stem = ZeroPad(static_cast<long long>(i), 6) + "_" + camera;
    if (images[i] != stem + ".png") {
      throw InputError(JoinPath(image_dir, images[i]), "", "unexpected image name at position " + std::to_string(i),
                       stem + ".png (images numbered from 000000 without gaps)");
    }
    FrameRecord rec;
    rec.index = static_cast<int64_t>(i);
    rec.name = stem;
    rec.timestamp = static_cast<double>(i);
    const Rigid3 world_from_body(RotationFromStoredQuaternion(QuaternionFromXyzw(row[3], row[4], row[5], row[6]),
                                                              pose_path, LineLocation(lines[i])),
                                 Eigen::Vector3d(row[0], row[1], row[2]));
    rec.world_from_cam = OpenCvFromNedCamera(world_from_body);
    rec.has_pose = true;
    rec.has_intrinsics = true;
    rec.intrinsics = kIntrinsics;
    rec.width = 640;
    rec.height = 480;
    rec.files["image"] = JoinPath(image_dir, images[i]);
    rec.files["depth"] = JoinPath(depth_dir, stem + "_depth.npy");
    records.push_back(std::move(rec));
  }
  return std::make_shared<Sequence>(SequenceInfo{kName, name, true, false, true, true}, std::move(records),
                                    LoadTartanAirFrame);
}

DatasetPtr OpenTartanAir(const DatasetOptions& options) {
  options.RequireKnownParams({"camera"});
  const std::string camera = options.Param("camera", "left");
  if (camera != "left" && camera != "right") {
    throw InputError("option", "params camera", "unknown camera '" + camera + "'", "left or right");
  }
  RequireDirectory(options.root, "TartanAir root");
  std::vector<std::string> sequences;
  for (const std::string& env : ListSubdirectories(options.root)) {
    for (const std::string& level : ListSubdirectories(JoinPath(options.root, env))) {
      for (const std::string& traj : ListSubdirectories(JoinPath(options.root, env + "/" + level))) {
        if (IsFile(JoinPath(options.root, env + "/" + level + "/" + traj + "/pose_" + camera + ".txt"))) {
          sequences.push_back(env + "/" + level + "/" + traj);
        }
      }
    }
  }
  const std::string root = options.root;
  return std::make_unique<ListedDataset>(
      DatasetInfo{kName, "TartanAir v1 (" + camera + " camera)", true, false, true, true}, options, sequences,
      [root, camera](const std::string& name) { return OpenTartanAirSequence(root, name, camera); });
}

}  // namespace

void RegisterTartanAir(DatasetRegistry& registry) {
  registry.Register(kName, "TartanAir v1: npy depth (sky >= 1000 m), NED poses, fixed 320 px focal", OpenTartanAir);
}

}  // namespace rrr
