// data_loaders/readers/spring: Spring training sequences -> frames.
#include "data_loaders/readers/spring.h"

#include <memory>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"
#include "rrr/io/text_format.h"

namespace rrr {
namespace {

constexpr char kName[] = "spring";

Frame LoadSpringFrame(const FrameRecord& record, double baseline) {
  Frame frame;
  frame.image = ReadRgbImage(record.files.at("image"));
  const std::string& disp_path = record.files.at("disparity");
  const cv::Mat full = Hdf5ArrayToMat(ReadHdf5Dataset(disp_path, "disparity"), disp_path);
  if (full.cols != 2 * frame.image.cols || full.rows != 2 * frame.image.rows) {
    throw InputError(
        disp_path, "disparity", "disparity is " + std::to_string(full.cols) + "x" + std::to_string(full.rows),
        "twice the image size, " + std::to_string(2 * frame.image.cols) + "x" + std::to_string(2 * frame.image.rows));
  }
  cv::Mat disparity(frame.image.size(), CV_32FC1);
  for (int r = 0; r < disparity.rows; ++r) {
    for (int c = 0; c < disparity.cols; ++c) disparity.at<float>(r, c) = full.at<float>(2 * r, 2 * c);
  }
  frame.depth = DepthFromDisparity(disparity, record.intrinsics.fx * baseline);
  frame.intrinsics = record.intrinsics;
  return frame;
}

SequencePtr OpenSpringSequence(const std::string& split_dir, const std::string& name, double b) {
  const std::string dir = JoinPath(split_dir, name);
  const std::string k_path = JoinPath(dir, "cam_data/intrinsics.txt");
  const std::string e_path = JoinPath(dir, "cam_data/extrinsics.txt");
  std::vector<long> k_lines, e_lines;
  const auto k_rows = ReadNumberTable(k_path, 0, &k_lines);
  const auto e_rows = ReadNumberTable(e_path, 0, &e_lines);
  const std::vector<std::string> images = ListFiles(JoinPath(dir, "frame_left"), ".png");
  if (k_rows.size() != images.size() || e_rows.size() != images.size()) {
    throw InputError(dir, "cam_data",
                     std::to_string(images.size()) + " images, " + std::to_string(k_rows.size()) + " intrinsics and " +
                         std::to_string(e_rows.size()) + " extrinsics lines",
                     "one intrinsics and one extrinsics line per frame");
  }
  std::vector<FrameRecord> records;
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (k_rows[i].size() != 4) {
      throw InputError(k_path, LineLocation(k_lines[i]), "malformed line", "fx fy cx cy");
    }
    const std::string number = ZeroPad(static_cast<long long>(i + 1), 4);
    if (images[i] != "frame_left_" + number + ".png") {
      throw InputError(JoinPath(dir, "frame_left/" + images[i]), "", "unexpected image name",
                       "frame_left_" + number + ".png (1-based, no gaps)");
    }
    FrameRecord rec;
    rec.index = static_cast<int64_t>(i);
    rec.name = number;
    rec.timestamp = static_cast<double>(i + 1);
    rec.intrinsics = PinholeIntrinsics{k_rows[i][0], k_rows[i][1], k_rows[i][2], k_rows[i][3]};
    rec.intrinsics.Check(k_path + ":" + std::to_string(k_lines[i]));
    rec.has_intrinsics = true;
    if (e_rows[i].size() != 16) {
      throw InputError(e_path, LineLocation(e_lines[i]), "malformed line", "16 numbers of a row-major 4x4 w2c");
    }
    rec.world_from_cam = WorldFromCamFromExtrinsic(
        Rigid3::FromMatrix(Matrix4FromRowMajor(e_rows[i], 0, e_path, LineLocation(e_lines[i]))));
    RequireFinitePose(rec.world_from_cam, e_path, LineLocation(e_lines[i]));
    rec.has_pose = true;
    rec.files["image"] = JoinPath(dir, "frame_left/" + images[i]);
    rec.files["disparity"] = JoinPath(dir, "disp1_left/disp1_left_" + number + ".dsp5");
    records.push_back(std::move(rec));
  }
  return std::make_shared<Sequence>(SequenceInfo{kName, name, true, true, true, true}, std::move(records),
                                    [b](const FrameRecord& r) { return LoadSpringFrame(r, b); });
}

DatasetPtr OpenSpring(const DatasetOptions& options) {
  options.RequireKnownParams({"baseline"});
  const std::string baseline = options.Param("baseline", "0.065");
  const double b = ParseDouble(baseline, "option", "params baseline");
  if (!(b > 0.0)) {
    throw InputError("option", "params baseline", "not positive", "a stereo baseline in metres");
  }
  if (options.split != "train") {
    throw InputError("option", "split", "Spring has ground truth only for 'train', got '" + options.split + "'",
                     "train");
  }
  const std::string split_dir = JoinPath(options.root, "train");
  std::vector<std::string> names;
  for (const std::string& s : ListSubdirectories(split_dir)) {
    if (IsDirectory(JoinPath(split_dir, s + "/cam_data"))) names.push_back(s);
  }
  return std::make_unique<ListedDataset>(
      DatasetInfo{kName, "Spring train (left camera, baseline " + baseline + " m)", true, true, true, true}, options,
      names, [split_dir, b](const std::string& name) { return OpenSpringSequence(split_dir, name, b); });
}

}  // namespace

void RegisterSpring(DatasetRegistry& registry) {
  registry.Register(kName, "Spring: HDF5 .dsp5 disparity at 2x resolution -> depth, w2c extrinsics", OpenSpring);
}

}  // namespace rrr
