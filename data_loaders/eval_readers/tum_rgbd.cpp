// data_loaders/eval_readers/tum_rgbd: TUM-format RGB-D sequences (TUM RGB-D, Bonn).
#include "data_loaders/eval_readers/tum_rgbd.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/text_format.h"
#include "rrr/io/trajectory_io.h"

namespace rrr {
namespace {

struct StampedFile {
  double timestamp;
  std::string path;  // relative to the sequence folder
};

// rgb.txt / depth.txt: "timestamp path" per line, '#' comments.
std::vector<StampedFile> ReadFileList(const std::string& path) {
  const std::string text = ReadFileToString(path);
  std::istringstream lines(text);
  std::string line;
  long number = 0;
  std::vector<StampedFile> files;
  while (std::getline(lines, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    std::string stamp, file, extra;
    fields >> stamp >> file;
    if (file.empty() || (fields >> extra)) {
      throw InputError(path, LineLocation(number), "malformed line", "'timestamp path'");
    }
    files.push_back({ParseDouble(stamp, path, LineLocation(number)), file});
  }
  return files;
}

// Index of the timestamp nearest to t in sorted `stamps`, or -1 if none within max_dt.
long Nearest(const std::vector<double>& stamps, double t, double max_dt) {
  const auto it = std::lower_bound(stamps.begin(), stamps.end(), t);
  long best = -1;
  double best_dt = max_dt;
  for (auto c : {it, it == stamps.begin() ? it : it - 1}) {
    if (c == stamps.end()) continue;
    const double dt = std::abs(*c - t);
    if (dt <= best_dt) {
      best_dt = dt;
      best = static_cast<long>(c - stamps.begin());
    }
  }
  return best;
}

struct TumFormatConfig {
  std::string dataset;
  std::string description;
  int64_t default_first, default_stride, default_max_frames;
  std::function<PinholeIntrinsics(const std::string& sequence, const DatasetOptions& o)> intrinsics;
};

SequencePtr OpenTumSequence(const TumFormatConfig& config, const DatasetOptions& o, const std::string& name) {
  const std::string dir = JoinPath(o.root, name);
  const double max_dt = o.DoubleParam("max_dt", 0.02);
  std::vector<StampedFile> rgb = ReadFileList(JoinPath(dir, "rgb.txt"));
  std::vector<StampedFile> depth = ReadFileList(JoinPath(dir, "depth.txt"));
  const Trajectory gt = ReadTumTrajectory(JoinPath(dir, "groundtruth.txt"));
  auto by_time = [](const StampedFile& a, const StampedFile& b) { return a.timestamp < b.timestamp; };
  std::stable_sort(rgb.begin(), rgb.end(), by_time);
  std::stable_sort(depth.begin(), depth.end(), by_time);
  std::vector<double> depth_stamps, gt_stamps = gt.timestamps;
  for (const auto& d : depth) depth_stamps.push_back(d.timestamp);
  std::vector<std::size_t> gt_order(gt.size());
  for (std::size_t i = 0; i < gt_order.size(); ++i) gt_order[i] = i;
  std::stable_sort(gt_order.begin(), gt_order.end(),
                   [&](std::size_t a, std::size_t b) { return gt.timestamps[a] < gt.timestamps[b]; });
  std::vector<double> gt_sorted;
  for (std::size_t i : gt_order) gt_sorted.push_back(gt.timestamps[i]);

  const PinholeIntrinsics k = config.intrinsics(name, o);
  std::vector<FrameRecord> records;
  for (const StampedFile& frame : rgb) {
    const long d = Nearest(depth_stamps, frame.timestamp, max_dt);
    const long g = Nearest(gt_sorted, frame.timestamp, max_dt);
    if (d < 0 || g < 0) continue;
    FrameRecord rec;
    rec.name = FileStem(frame.path);
    rec.timestamp = frame.timestamp;
    rec.has_pose = true;
    rec.world_from_cam = gt.world_from_cam[gt_order[static_cast<std::size_t>(g)]];
    rec.has_intrinsics = true;
    rec.intrinsics = k;
    rec.files["image"] = JoinPath(dir, frame.path);
    rec.files["depth"] = JoinPath(dir, depth[static_cast<std::size_t>(d)].path);
    records.push_back(std::move(rec));
  }
  if (records.empty()) {
    throw InputError(dir, "rgb.txt", "no rgb frame has depth and ground truth within " + FormatDouble(max_dt) + " s",
                     "associated rgb, depth and groundtruth timestamps");
  }
  SequenceInfo info{config.dataset, name, true, true, true, true};
  auto full = std::make_shared<Sequence>(info, std::move(records), [](const FrameRecord& rec) {
    Frame f;
    f.image = ReadRgbImage(rec.files.at("image"));
    f.depth = DepthFromUint16(ReadUint16Image(rec.files.at("depth")), kTumDepthUnit, {}, rec.files.at("depth"));
    return f;
  });
  return SubsetSequence(full, static_cast<std::size_t>(o.IntParam("first", config.default_first, 0)),
                        static_cast<std::size_t>(o.IntParam("stride", config.default_stride, 1)),
                        static_cast<std::size_t>(o.IntParam("max_frames", config.default_max_frames, 0)));
}

void RegisterTumFormat(DatasetRegistry& registry, const TumFormatConfig& config) {
  registry.Register(config.dataset, config.description, [config](const DatasetOptions& o) -> DatasetPtr {
    o.RequireKnownParams({"first", "stride", "max_frames", "max_dt", "intrinsics"});
    RequireDirectory(o.root, config.dataset + " root");
    std::vector<std::string> names;
    for (const std::string& sub : ListSubdirectories(o.root)) {
      if (IsFile(JoinPath(o.root, sub + "/rgb.txt"))) names.push_back(sub);
    }
    DatasetInfo info{config.dataset, config.description, true, true, true, true};
    return std::make_unique<ListedDataset>(
        info, o, names, [config, o](const std::string& name) { return OpenTumSequence(config, o, name); });
  });
}

PinholeIntrinsics TumIntrinsics(const std::string& sequence, const DatasetOptions& o) {
  std::string sensor = o.Param("intrinsics");
  if (sensor.empty()) {
    for (const char* fr : {"freiburg1", "freiburg2", "freiburg3"}) {
      if (sequence.find(fr) != std::string::npos) sensor = std::string("fr") + fr[8];
    }
  }
  if (sensor == "fr1") return {517.3, 516.5, 318.6, 255.3};
  if (sensor == "fr2") return {520.9, 521.0, 325.1, 249.7};
  if (sensor == "fr3") return {535.4, 539.2, 320.1, 247.6};
  throw InputError(o.root, sequence,
                   sensor.empty() ? "cannot tell the sensor from the sequence name" : "unknown sensor '" + sensor + "'",
                   "'freiburg1/2/3' in the name, or params intrinsics=fr1|fr2|fr3");
}

}  // namespace

void RegisterTumRgbd(DatasetRegistry& registry) {
  RegisterTumFormat(
      registry, {"tum_rgbd", "TUM RGB-D (eval subset: every 3rd associated frame, first 90)", 0, 3, 90, TumIntrinsics});
}

void RegisterBonn(DatasetRegistry& registry) {
  RegisterTumFormat(registry, {"bonn", "Bonn RGB-D Dynamic (eval subset: frames 30..139)", 30, 1, 110,
                               [](const std::string&, const DatasetOptions&) {
                                 return PinholeIntrinsics{542.822841, 542.576870, 315.593520, 237.756098};
                               }});
}

}  // namespace rrr
