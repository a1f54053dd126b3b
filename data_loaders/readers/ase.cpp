// data_loaders/readers/ase: Aria Synthetic Environments scenes -> pinhole frames.
#include "data_loaders/readers/ase.h"

#include <algorithm>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "data_loaders/conversions.h"
#include "data_loaders/conversions_extra.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"
#include "rrr/geometry/rotation.h"
#include "rrr/io/text_format.h"

namespace rrr {
namespace {

constexpr char kName[] = "ase";
constexpr int kSize = 704;

// The resampling maps are the same for every frame of every scene: built once per focal length.
struct AseResampler {
  PinholeIntrinsics pinhole;
  cv::Mat map_x, map_y, ray_norm;
};

std::shared_ptr<const AseResampler> MakeResampler(double focal) {
  auto r = std::make_shared<AseResampler>();
  r->pinhole = PinholeIntrinsics{focal, focal, (kSize - 1) / 2.0, (kSize - 1) / 2.0};
  const FisheyeToPinholeMaps maps =
      MakeFisheyeToPinholeMaps(AseRgbCalibration(kSize), AseRgbValidRadius(kSize), r->pinhole, kSize, kSize);
  r->map_x = cv::Mat(kSize, kSize, CV_32FC1, const_cast<float*>(maps.map_x.data())).clone();
  r->map_y = cv::Mat(kSize, kSize, CV_32FC1, const_cast<float*>(maps.map_y.data())).clone();
  r->ray_norm = cv::Mat(kSize, kSize, CV_32FC1, const_cast<float*>(maps.ray_norm.data())).clone();
  return r;
}

Frame LoadAseFrame(const FrameRecord& record, const AseResampler& r) {
  Frame frame;
  const std::string& image_path = record.files.at("image");
  const std::string& depth_path = record.files.at("depth");
  const cv::Mat fisheye = ReadRgbImage(image_path);
  const cv::Mat raw = ReadUint16Image(depth_path);
  for (const auto& [m, path] : {std::make_pair(fisheye, image_path), std::make_pair(raw, depth_path)}) {
    if (m.cols != kSize || m.rows != kSize) {
      throw InputError(path, "", "image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows),
                       "704x704 (the ASE RGB camera)");
    }
  }
  cv::remap(fisheye, frame.image, r.map_x, r.map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
  const cv::Mat distance = DepthFromUint16(raw, kMillimetre, {}, depth_path);  // ray distance, metres
  cv::Mat sampled;
  cv::remap(distance, sampled, r.map_x, r.map_y, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
  frame.depth = sampled / r.ray_norm;  // z = d / |K^-1 (u, v, 1)|
  for (int v = 0; v < kSize; ++v) {
    for (int u = 0; u < kSize; ++u) {
      if (r.map_x.at<float>(v, u) < 0.0f) frame.depth.at<float>(v, u) = 0.0f;
    }
  }
  frame.intrinsics = r.pinhole;
  return frame;
}

SequencePtr OpenAseSequence(const std::string& root, const std::string& name,
                            std::shared_ptr<const AseResampler> resampler) {
  const std::string dir = JoinPath(root, name);
  const std::string csv_path = JoinPath(dir, "trajectory.csv");
  const CsvTable table = ReadCsvFile(csv_path);
  const auto has = [&](const std::string& c) {
    return std::find(table.header.begin(), table.header.end(), c) != table.header.end();
  };
  const bool named = has("tx_world_device") && has("qw_world_device");
  const std::vector<std::string> cols = {"tracking_timestamp_us", "tx_world_device", "ty_world_device",
                                         "tz_world_device",       "qx_world_device", "qy_world_device",
                                         "qz_world_device",       "qw_world_device"};
  const std::size_t positions[8] = {1, 3, 4, 5, 6, 7, 8, 9};
  if (!named && table.header.size() < 10) {
    throw InputError(csv_path, "header", "neither named pose columns nor 10 columns",
                     "tracking_timestamp_us, tx/ty/tz_world_device, qx/qy/qz/qw_world_device");
  }
  const Rigid3 device_from_camera = AseDeviceFromRgbCamera();
  std::vector<FrameRecord> records;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    double v[8];
    for (int c = 0; c < 8; ++c) {
      const std::size_t col = named ? table.Column(cols[c]) : positions[c];
      v[c] = ParseDouble(table.rows[i][col], csv_path,
                         LineLocation(table.line_numbers[i]) + ", column " + std::to_string(col + 1));
    }
    const Rigid3 world_from_device(RotationFromStoredQuaternion(QuaternionFromXyzw(v[4], v[5], v[6], v[7]), csv_path,
                                                                LineLocation(table.line_numbers[i])),
                                   Eigen::Vector3d(v[1], v[2], v[3]));
    FrameRecord rec;
    rec.index = static_cast<int64_t>(i);
    rec.name = ZeroPad(static_cast<long long>(i), 7);
    rec.timestamp = v[0] * 1e-6;
    rec.world_from_cam = world_from_device * device_from_camera;
    rec.has_pose = true;
    rec.intrinsics = resampler->pinhole;
    rec.has_intrinsics = true;
    rec.width = kSize;
    rec.height = kSize;
    rec.files["image"] = JoinPath(dir, "rgb/vignette" + rec.name + ".jpg");
    rec.files["depth"] = JoinPath(dir, "depth/depth" + rec.name + ".png");
    records.push_back(std::move(rec));
  }
  return std::make_shared<Sequence>(SequenceInfo{kName, name, true, false, true, true}, std::move(records),
                                    [resampler](const FrameRecord& rec) { return LoadAseFrame(rec, *resampler); });
}

DatasetPtr OpenAse(const DatasetOptions& options) {
  options.RequireKnownParams({"focal"});
  const double focal = ParseDouble(options.Param("focal", "297.6375381033778"), "option", "params focal");
  if (!(focal > 0.0)) throw InputError("option", "params focal", "not positive", "a pinhole focal length in px");
  RequireDirectory(options.root, "ASE root");
  std::vector<std::string> names;
  for (const std::string& s : ListSubdirectories(options.root)) {
    if (IsFile(JoinPath(options.root, s + "/trajectory.csv"))) names.push_back(s);
  }
  std::stable_sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) {
    return a.size() != b.size() ? a.size() < b.size() : a < b;  // numeric order for numeric ids
  });
  const std::string root = options.root;
  const std::shared_ptr<const AseResampler> resampler = MakeResampler(focal);
  return std::make_unique<ListedDataset>(
      DatasetInfo{kName, "Aria Synthetic Environments (fisheye resampled to pinhole)", true, false, true, true},
      options, names, [root, resampler](const std::string& name) { return OpenAseSequence(root, name, resampler); });
}

}  // namespace

void RegisterAse(DatasetRegistry& registry) {
  registry.Register(kName, "Aria Synthetic Environments: Fisheye624 RGB resampled to pinhole, mm ray-distance depth",
                    OpenAse);
}

}  // namespace rrr
