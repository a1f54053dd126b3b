// data_loaders/readers/arkitscenes: ARKitScenes low-res videos -> frames.
#include "data_loaders/readers/arkitscenes.h"

#include <algorithm>
#include <cmath>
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

constexpr char kName[] = "arkitscenes";

Frame LoadArkitFrame(const FrameRecord& record) {
  Frame frame;
  frame.image = ReadRgbImage(record.files.at("image"));
  const std::string& depth_path = record.files.at("depth");
  frame.depth =
      DepthAtImageSize(DepthFromUint16(ReadUint16Image(depth_path), kMillimetre, {}, depth_path), frame.image.size());
  frame.intrinsics = record.intrinsics;
  return frame;
}

// "<video>_<ts>.png" -> ts as written (e.g. "6845.123"), or empty.
std::string TimestampText(const std::string& file, const std::string& video) {
  const std::string prefix = video + "_";
  const std::string stem = FileStem(file);
  if (stem.compare(0, prefix.size(), prefix) != 0) return "";
  return stem.substr(prefix.size());
}

SequencePtr OpenArkitSequence(const std::string& split_dir, const std::string& video) {
  const std::string dir = JoinPath(split_dir, video);
  const std::string traj_path = JoinPath(dir, "lowres_wide.traj");
  std::vector<long> lines;
  const auto rows = ReadNumberTable(traj_path, 0, &lines);
  std::vector<double> times;
  std::vector<Rigid3> poses;  // c2w
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].size() != 7) {
      throw InputError(traj_path, LineLocation(lines[i]), "has " + std::to_string(rows[i].size()) + " numbers",
                       "ts rx ry rz tx ty tz");
    }
    if (!times.empty() && rows[i][0] <= times.back()) {
      throw InputError(traj_path, LineLocation(lines[i]), "timestamp not increasing", "increasing timestamps");
    }
    times.push_back(rows[i][0]);
    const Rigid3 w2c(MatrixFromAxisAngle(Eigen::Vector3d(rows[i][1], rows[i][2], rows[i][3])),
                     Eigen::Vector3d(rows[i][4], rows[i][5], rows[i][6]));
    poses.push_back(WorldFromCamFromExtrinsic(w2c));
    RequireFinitePose(poses.back(), traj_path, LineLocation(lines[i]));
  }
  const std::string image_dir = JoinPath(dir, "lowres_wide");
  const std::string k_dir = JoinPath(dir, "lowres_wide_intrinsics");
  struct Item {
    double t;
    std::string text, file;
  };
  std::vector<Item> items;
  for (const std::string& file : ListFiles(image_dir, ".png")) {
    const std::string ts = TimestampText(file, video);
    if (ts.empty()) continue;
    items.push_back({ParseDouble(ts, JoinPath(image_dir, file), "timestamp in the file name"), ts, file});
  }
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.t < b.t; });
  std::vector<FrameRecord> records;
  for (const Item& item : items) {
    if (times.size() < 2 || item.t < times.front() || item.t > times.back()) continue;
    const std::size_t hi = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::lower_bound(times.begin(), times.end(), item.t) - times.begin()));
    FrameRecord rec;
    rec.index = static_cast<int64_t>(records.size());
    rec.name = FileStem(item.file);
    rec.timestamp = item.t;
    rec.world_from_cam = InterpolatePose(times[hi - 1], poses[hi - 1], times[hi], poses[hi], item.t);
    RequireFinitePose(rec.world_from_cam, traj_path, "pose at the time of " + item.file);
    rec.has_pose = true;
    // The .pincam at the same timestamp, or one millisecond off.
    std::string k_path;
    for (double dt : {0.0, -0.001, 0.001}) {
      char ts[64];
      std::snprintf(ts, sizeof(ts), "%.3f", item.t + dt);
      const std::string candidate = JoinPath(k_dir, video + "_" + ts + ".pincam");
      if (IsFile(candidate)) {
        k_path = candidate;
        break;
      }
    }
    if (k_path.empty()) {
      throw InputError(JoinPath(image_dir, item.file), "", "no .pincam intrinsics for this image",
                       "lowres_wide_intrinsics/" + video + "_<ts +- 0.001>.pincam");
    }
    const auto k_rows = ReadNumberTable(k_path);
    if (k_rows.size() != 1 || k_rows[0].size() != 6) {
      throw InputError(k_path, "", "malformed .pincam", "one line: w h fx fy cx cy");
    }
    rec.intrinsics = PinholeIntrinsics{k_rows[0][2], k_rows[0][3], k_rows[0][4], k_rows[0][5]};
    rec.intrinsics.Check(k_path);
    rec.has_intrinsics = true;
    rec.width = StoredImageSize(k_rows[0][0], k_path, "w");
    rec.height = StoredImageSize(k_rows[0][1], k_path, "h");
    rec.files["image"] = JoinPath(image_dir, item.file);
    rec.files["depth"] = JoinPath(dir, "lowres_depth/" + item.file);
    rec.files["intrinsics"] = k_path;
    records.push_back(std::move(rec));
  }
  return std::make_shared<Sequence>(SequenceInfo{kName, video, true, false, true, true}, std::move(records),
                                    LoadArkitFrame);
}

DatasetPtr OpenArkitScenes(const DatasetOptions& options) {
  options.RequireKnownParams({});
  RequireDirectory(options.root, "ARKitScenes root");
  const std::string base = IsDirectory(JoinPath(options.root, "raw")) ? JoinPath(options.root, "raw") : options.root;
  std::string folder;
  if (options.split == "train") {
    folder = "Training";
  } else if (options.split == "test" || options.split == "val") {
    folder = "Validation";
  } else {
    throw InputError("option", "split", "unknown ARKitScenes split '" + options.split + "'", "train, val or test");
  }
  const std::string split_dir = JoinPath(base, folder);
  std::vector<std::string> videos;
  for (const std::string& v : ListSubdirectories(split_dir)) {
    if (IsFile(JoinPath(split_dir, v + "/lowres_wide.traj"))) videos.push_back(v);
  }
  return std::make_unique<ListedDataset>(
      DatasetInfo{kName, "ARKitScenes raw low-res (" + folder + ")", true, false, true, true}, options, videos,
      [split_dir](const std::string& name) { return OpenArkitSequence(split_dir, name); });
}

}  // namespace

void RegisterArkitScenes(DatasetRegistry& registry) {
  registry.Register(kName, "ARKitScenes raw low-res: mm depth, .pincam intrinsics, w2c axis-angle .traj",
                    OpenArkitScenes);
}

}  // namespace rrr
