// data_loaders/readers/hypersim: HyperSim scenes and camera trajectories -> frames.
#include "data_loaders/readers/hypersim.h"

#include <cmath>
#include <map>
#include <memory>

#include "data_loaders/conversions.h"
#include "data_loaders/conversions_extra.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/error.h"
#include "rrr/core/log.h"
#include "rrr/io/text_format.h"

namespace rrr {
namespace {

constexpr char kName[] = "hypersim";

// frame.IIII.<suffix> -> IIII, or -1 when the name does not match.
long FrameIdOf(const std::string& file, const std::string& suffix) {
  const std::string prefix = "frame.";
  if (file.size() <= prefix.size() + suffix.size() || file.compare(0, prefix.size(), prefix) != 0 ||
      file.compare(file.size() - suffix.size(), suffix.size(), suffix) != 0) {
    return -1;
  }
  const std::string digits = file.substr(prefix.size(), file.size() - prefix.size() - suffix.size());
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stol(digits);
}

// meters_per_asset_unit from _detail/metadata_scene.csv (rows "parameter_name,parameter_value").
bool ReadMetersPerAssetUnit(const std::string& path, double* value) {
  if (!IsFile(path)) return false;
  const CsvTable table = ReadCsvFile(path);
  const std::size_t name_col = table.Column("parameter_name"), value_col = table.Column("parameter_value");
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    if (table.rows[r][name_col] == "meters_per_asset_unit") {
      *value = ParseDouble(table.rows[r][value_col], path, LineLocation(table.line_numbers[r]));
      return true;
    }
  }
  throw InputError(path, "meters_per_asset_unit", "row missing", "a row meters_per_asset_unit,<value>");
}

Frame LoadHyperSimFrame(const FrameRecord& record) {
  Frame frame;
  const std::string& depth_path = record.files.at("depth");
  cv::Mat distance = Hdf5ArrayToMat(ReadHdf5Dataset(depth_path, "dataset"), depth_path);
  if (distance.cols != record.width || distance.rows != record.height) {
    throw InputError(depth_path, "dataset",
                     "depth is " + std::to_string(distance.cols) + "x" + std::to_string(distance.rows),
                     std::to_string(record.width) + "x" + std::to_string(record.height) + " as in the camera CSV");
  }
  frame.depth = ZDepthFromRayDistanceMap(distance, record.intrinsics, 0.0);
  cv::Mat valid;
  const auto entity = record.files.find("render_entity_id");
  if (entity != record.files.end()) {
    const cv::Mat ids = Hdf5ArrayToMat(ReadHdf5Dataset(entity->second, "dataset"), entity->second);
    if (ids.size() != frame.depth.size()) {
      throw InputError(entity->second, "dataset", "size differs from the depth map", "the depth map's size");
    }
    valid = cv::Mat(ids.size(), CV_8UC1);
    for (int r = 0; r < ids.rows; ++r) {
      for (int c = 0; c < ids.cols; ++c) {
        const bool ok = ids.at<float>(r, c) != -1.0f;
        valid.at<uint8_t>(r, c) = ok ? 255 : 0;
        if (!ok) frame.depth.at<float>(r, c) = 0.0f;
      }
    }
  }
  const auto preview = record.files.find("image");
  const auto hdr = record.files.find("color_hdf5");
  if (preview != record.files.end()) {
    frame.image = ReadRgbImage(preview->second);
  } else if (hdr != record.files.end()) {
    const Hdf5Array color = ReadHdf5Dataset(hdr->second, "dataset");
    if (color.shape.size() != 3 || color.shape[2] != 3 || color.shape[0] != record.height ||
        color.shape[1] != record.width) {
      throw InputError(hdr->second, "dataset", "colour array has the wrong shape", "(H, W, 3) of the depth map's size");
    }
    cv::Mat linear(record.height, record.width, CV_32FC3);
    for (int64_t i = 0; i < color.size(); ++i) linear.ptr<float>()[i] = static_cast<float>(color.values[i]);
    frame.image = TonemapHyperSimColor(linear, valid);
  }
  if (!frame.image.empty() && frame.image.size() != frame.depth.size()) {
    throw InputError(preview != record.files.end() ? preview->second : hdr->second, "",
                     "image size differs from the depth map", "the depth map's size");
  }
  frame.intrinsics = record.intrinsics;
  return frame;
}

class HyperSimDataset : public Dataset {
 public:
  explicit HyperSimDataset(DatasetOptions options) : options_(std::move(options)) {
    options_.RequireKnownParams({});
    RequireDirectory(options_.root, "HyperSim root");
    csv_path_ = JoinPath(options_.root, "metadata_camera_parameters.csv");
    RequireFile(csv_path_, "HyperSim camera metadata (metadata_camera_parameters.csv)");
    std::vector<std::string> scenes;
    for (const std::string& scene : ListSubdirectories(options_.root)) {
      if (IsDirectory(JoinPath(options_.root, scene + "/_detail"))) scenes.push_back(scene);
    }
    if (options_.split != "all") scenes = ScenesOfSplit(scenes);
    for (const std::string& scene : scenes) {
      for (const std::string& cam : ListSubdirectories(JoinPath(options_.root, scene + "/_detail"))) {
        if (cam.rfind("cam_", 0) == 0) sequences_.push_back(scene + "/" + cam);
      }
    }
    sequences_ = FilterSequences(sequences_, options_);
  }

  DatasetInfo Info() const override {
    return {kName, "HyperSim photorealistic indoor scenes (split " + options_.split + ")", true, false, true, true};
  }

  std::vector<std::string> ListSequences() const override { return sequences_; }

  SequencePtr OpenSequence(const std::string& name) const override {
    if (std::find(sequences_.begin(), sequences_.end(), name) == sequences_.end()) {
      throw InputError(options_.root, "sequence", "unknown HyperSim sequence '" + name + "'", "<scene>/cam_XX");
    }
    const std::string scene = name.substr(0, name.find('/'));
    const std::string cam = name.substr(name.find('/') + 1);
    const std::string scene_dir = JoinPath(options_.root, scene);
    const HyperSimSceneCamera camera = ReadHyperSimSceneCamera(csv_path_, scene);
    double meters_per_unit = camera.meters_per_asset_unit;
    ReadMetersPerAssetUnit(JoinPath(scene_dir, "_detail/metadata_scene.csv"), &meters_per_unit);
    if (!(meters_per_unit > 0.0)) {
      throw InputError(csv_path_, scene, "meters per asset unit is not positive", "a positive scale");
    }
    double skew = 0.0;
    const PinholeIntrinsics k = HyperSimIntrinsicsFromProjection(camera.m_proj, camera.width, camera.height, &skew);
    k.Check(csv_path_ + " (" + scene + ")");
    if (skew != 0.0) {
      RRR_LOG(kDebug) << "HyperSim " << scene << ": skew " << skew << " px ignored";
    }

    const std::string detail = JoinPath(scene_dir, "_detail/" + cam);
    const std::string orient_path = JoinPath(detail, "camera_keyframe_orientations.hdf5");
    const std::string pos_path = JoinPath(detail, "camera_keyframe_positions.hdf5");
    const Hdf5Array orientations = ReadHdf5Dataset(orient_path, "dataset");
    const Hdf5Array positions = ReadHdf5Dataset(pos_path, "dataset");
    if (orientations.shape.size() != 3 || orientations.shape[1] != 3 || orientations.shape[2] != 3) {
      throw InputError(orient_path, "dataset", "wrong shape", "(N, 3, 3) rotations");
    }
    if (positions.shape.size() != 2 || positions.shape[1] != 3 || positions.shape[0] != orientations.shape[0]) {
      throw InputError(pos_path, "dataset", "wrong shape", "(N, 3) positions, N as in the orientations file");
    }
    const int64_t num_poses = positions.shape[0];

    const std::string geometry = JoinPath(scene_dir, "images/scene_" + cam + "_geometry_hdf5");
    const std::string preview = JoinPath(scene_dir, "images/scene_" + cam + "_final_preview");
    const std::string final_hdf5 = JoinPath(scene_dir, "images/scene_" + cam + "_final_hdf5");
    std::map<long, std::string> depth_files;
    for (const std::string& file : ListFiles(geometry, ".depth_meters.hdf5")) {
      const long id = FrameIdOf(file, ".depth_meters.hdf5");
      if (id >= 0) depth_files[id] = file;
    }
    std::vector<FrameRecord> records;
    for (const auto& [id, file] : depth_files) {
      if (id >= num_poses) {
        throw InputError(JoinPath(geometry, file), "frame id", "frame " + std::to_string(id) + " has no camera pose",
                         "a frame id below " + std::to_string(num_poses));
      }
      FrameRecord rec;
      rec.index = static_cast<int64_t>(records.size());
      const std::string stem = "frame." + ZeroPad(id, 4);
      rec.name = stem;
      rec.timestamp = static_cast<double>(id);
      Eigen::Matrix3d r_gl;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) r_gl(i, j) = orientations.values[id * 9 + i * 3 + j];
      }
      const Eigen::Vector3d centre(positions.values[id * 3], positions.values[id * 3 + 1],
                                   positions.values[id * 3 + 2]);
      rec.world_from_cam = OpenCvFromOpenGlCamera(Rigid3(r_gl, centre * meters_per_unit));
      rec.has_pose = rec.world_from_cam.AllFinite();
      rec.has_intrinsics = true;
      rec.intrinsics = k;
      rec.width = camera.width;
      rec.height = camera.height;
      rec.files["depth"] = JoinPath(geometry, file);
      const std::string entity = JoinPath(geometry, stem + ".render_entity_id.hdf5");
      if (IsFile(entity)) rec.files["render_entity_id"] = entity;
      const std::string jpg = JoinPath(preview, stem + ".tonemap.jpg");
      const std::string color = JoinPath(final_hdf5, stem + ".color.hdf5");
      if (IsFile(jpg)) {
        rec.files["image"] = jpg;
      } else if (IsFile(color)) {
        rec.files["color_hdf5"] = color;
      }
      records.push_back(std::move(rec));
    }
    SequenceInfo info{kName, name, true, false, true, true};
    return std::make_shared<Sequence>(info, std::move(records), LoadHyperSimFrame);
  }

 private:
  std::vector<std::string> ScenesOfSplit(const std::vector<std::string>& scenes) const {
    const std::string path = JoinPath(options_.root, "metadata_images_split_scene_v1.csv");
    if (options_.split != "train" && options_.split != "val" && options_.split != "test") {
      throw InputError("option", "split", "unknown HyperSim split '" + options_.split + "'", "all, train, val or test");
    }
    RequireFile(path, "HyperSim split file (needed for split " + options_.split + ")");
    const CsvTable table = ReadCsvFile(path);
    const std::size_t scene_col = table.Column("scene_name"), split_col = table.Column("split_partition_name");
    std::vector<std::string> kept;
    for (const std::string& scene : scenes) {
      for (const auto& row : table.rows) {
        if (row[scene_col] == scene && row[split_col] == options_.split) {
          kept.push_back(scene);
          break;
        }
      }
    }
    return kept;
  }

  DatasetOptions options_;
  std::string csv_path_;
  std::vector<std::string> sequences_;
};

}  // namespace

HyperSimSceneCamera ReadHyperSimSceneCamera(const std::string& csv_path, const std::string& scene) {
  const CsvTable table = ReadCsvFile(csv_path);
  const std::size_t scene_col = table.Column("scene_name");
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    if (table.rows[r][scene_col] != scene) continue;
    HyperSimSceneCamera camera;
    const double w = table.Number(r, "settings_output_img_width");
    const double h = table.Number(r, "settings_output_img_height");
    if (!(w >= 1 && h >= 1 && w <= 100000 && h <= 100000 && w == std::floor(w) && h == std::floor(h))) {
      throw InputError(csv_path, LineLocation(table.line_numbers[r]), "implausible image size",
                       "positive integer settings_output_img_width / height");
    }
    camera.width = static_cast<int>(w);
    camera.height = static_cast<int>(h);
    camera.meters_per_asset_unit = table.Number(r, "settings_units_info_meters_scale");
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        camera.m_proj(i, j) = table.Number(r, "M_proj_" + std::to_string(i) + std::to_string(j));
      }
    }
    return camera;
  }
  throw InputError(csv_path, "scene_name", "no row for scene " + scene, "one row per scene");
}

void RegisterHyperSim(DatasetRegistry& registry) {
  registry.Register(kName, "HyperSim (apple/ml-hypersim): HDF5 ray-distance depth, OpenGL c2w, M_proj intrinsics",
                    [](const DatasetOptions& options) { return std::make_unique<HyperSimDataset>(options); });
}

}  // namespace rrr
