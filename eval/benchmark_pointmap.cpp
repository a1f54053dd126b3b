// eval/benchmark_pointmap: point-map benchmark runner over per-frame outputs (see the header).
#include "eval/benchmark_pointmap.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "data_loaders/readers/reader_util.h"
#include "eval/benchmark_common.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/npy.h"
#include "rrr/io/npz.h"
#include "rrr/io/ply.h"

namespace rrr {
namespace fs = std::filesystem;

void PointmapBenchmarkOptions::Visit(OptionVisitor& v) {
  v.Field("dataset", dataset, "reader registry name of the ground truth (7scenes, nrgbd)");
  v.Field("dataset_params", dataset_params, "reader params other than the frame subset (e.g. depth=proj)");
  v.Field("sequences", sequences, "restrict to these sequences (empty = all the reader lists)");
  v.Field("kf_every", kf_every, "keyframe stride (R^3 paper: 7-Scenes 200, NRGBD 100; CUT3R's code: NRGBD 500)");
  v.Field("kf_cap_half_length", kf_cap_half_length, "stride = min(kf_every, N / 2) (CUT3R's NRGBD rule)");
  v.Field("max_frames", max_frames, "at most this many keyframes (0 = all)");
  v.Field("crop_size", crop_size, "centre crop of every view after alignment, pixels (CUT3R 224; 0 = none)");
  v.Section("metrics", metrics);
}

void PointmapBenchmarkOptions::Check() const {
  RequireOption(!dataset.empty(), "dataset", "is empty", "a reader registry name");
  RequireOption(kf_every >= 1, "kf_every", "is below 1", "a stride >= 1");
  RequireOption(max_frames >= 0, "max_frames", "is negative", "0 (all) or a count");
  RequireOption(crop_size >= 0 && crop_size % 2 == 0, "crop_size", "is negative or odd", "0 or an even size");
  metrics.Check();
}

std::vector<std::string> PointmapBenchmarkNames() { return {"nrgbd_pointmap", "sevenscenes_pointmap"}; }

PointmapBenchmarkOptions PointmapBenchmarkPreset(const std::string& benchmark) {
  PointmapBenchmarkOptions o;  // metrics: ICP 0.1, 30-NN normals (CUT3R / Spann3R)
  if (benchmark == "sevenscenes_pointmap") {
    o.dataset = "7scenes";  // TestSplit sequences, frame-*.depth.proj.png
    o.dataset_params = {"depth=proj"};
    o.kf_every = 200;
  } else if (benchmark == "nrgbd_pointmap") {
    o.dataset = "nrgbd";
    // The R^3 paper: "uniform keyframe sampling (strides 200 and 100)" for 7-Scenes and NRGBD.
    // CUT3R's launch.py uses 500 for NRGBD: configs/eval/cut3r/nrgbd_pointmap.yaml.
    o.kf_every = 100;
    o.kf_cap_half_length = true;
  } else {
    std::string names;
    for (const auto& n : PointmapBenchmarkNames()) names += (names.empty() ? "" : ", ") + n;
    throw InputError("option", "benchmark", "unknown point-map benchmark '" + benchmark + "'", names);
  }
  return o;
}

SequencePtr PointmapBenchmarkFrames(const SequencePtr& sequence, const PointmapBenchmarkOptions& options) {
  std::size_t stride = static_cast<std::size_t>(options.kf_every);
  if (options.kf_cap_half_length) stride = std::max<std::size_t>(1, std::min(stride, sequence->size() / 2));
  return SubsetSequence(sequence, 0, stride, static_cast<std::size_t>(options.max_frames));
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One view's per-pixel points (row-major H x W; NaN where invalid) in a camera-0 frame.
struct ViewPoints {
  int width = 0, height = 0;
  std::vector<Eigen::Vector3d> points;
  std::vector<uint8_t> valid;
};

// torch.nanmedian over a flat list: the lower middle value.
double LowerMedian(std::vector<double> values) {
  RRR_CHECK(!values.empty());
  const std::size_t k = (values.size() - 1) / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

// Unprojects depth (z-depth, pixel (u, v) = (column, row)) and maps it by cam0_from_cam.
void Unproject(const std::vector<float>& depth, const PinholeIntrinsics& k, const Rigid3& cam0_from_cam,
               const std::vector<uint8_t>& valid, ViewPoints& view) {
  view.points.assign(depth.size(), Eigen::Vector3d(kNaN, kNaN, kNaN));
  for (int r = 0; r < view.height; ++r) {
    for (int c = 0; c < view.width; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * view.width + c;
      if (!valid[i]) continue;
      const double d = depth[i];
      view.points[i] = cam0_from_cam * Eigen::Vector3d((c - k.cx) / k.fx * d, (r - k.cy) / k.fy * d, d);
    }
  }
}

struct PredictedView {
  std::vector<float> depth;
  int width = 0, height = 0;
  PinholeIntrinsics intrinsics;
  Rigid3 world_from_cam;
};

PredictedView ReadPredictedView(const std::string& dir, std::size_t index) {
  const std::string stem = ZeroPad(static_cast<long long>(index), 6);
  const std::string depth_path = dir + "/depth/" + stem + ".npy";
  const std::string cam_path = dir + "/camera/" + stem + ".npz";
  if (!fs::exists(depth_path)) throw InputError(depth_path, "", "missing", "one depth/NNNNNN.npy per keyframe");
  if (!fs::exists(cam_path)) throw InputError(cam_path, "", "missing", "one camera/NNNNNN.npz per keyframe");
  PredictedView v;
  const NpyArray d = ReadNpy(depth_path);
  std::vector<int64_t> dims;
  for (int64_t s : d.shape) {
    if (s != 1) dims.push_back(s);
  }
  if (dims.size() != 2 || d.fortran_order)
    throw InputError(depth_path, "shape", "not a C-order 2-D map", "(H, W) depth");
  v.height = static_cast<int>(dims[0]);
  v.width = static_cast<int>(dims[1]);
  v.depth = d.ToFloat32();
  const auto arrays = ReadNpz(cam_path);
  const auto pose = arrays.find("pose");
  const auto intr = arrays.find("intrinsics");
  if (pose == arrays.end()) throw InputError(cam_path, "pose", "missing array", "'pose' (4, 4) world_from_cam");
  if (intr == arrays.end()) throw InputError(cam_path, "intrinsics", "missing array", "'intrinsics' (3, 3) in pixels");
  const NpyArray& p = pose->second;
  if (p.shape.size() != 2 || (p.shape[0] != 4 && p.shape[0] != 3) || p.shape[1] != 4 || p.fortran_order) {
    throw InputError(cam_path, "pose", "wrong shape", "(4, 4) or (3, 4), C order");
  }
  const NpyArray& k = intr->second;
  if (k.shape != std::vector<int64_t>{3, 3} || k.fortran_order) {
    throw InputError(cam_path, "intrinsics", "wrong shape", "(3, 3), C order");
  }
  const std::vector<double> pv = p.ToFloat64(), kv = k.ToFloat64();
  Eigen::Matrix<double, 3, 4> m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = pv[r * 4 + c];
  }
  if (!m.allFinite()) throw InputError(cam_path, "pose", "non-finite entry", "finite numbers");
  v.world_from_cam = Rigid3::FromMatrix(m);
  v.intrinsics = {kv[0], kv[4], kv[2], kv[5]};
  v.intrinsics.Check(cam_path);
  return v;
}

}  // namespace

PointmapBenchmarkResult RunPointmapBenchmark(const std::string& benchmark, const PointmapBenchmarkOptions& options,
                                             const std::string& root, const std::string& predictions_dir) {
  options.Check();
  RequirePredictionsFolder(predictions_dir);
  const DatasetPtr dataset = OpenBenchmarkDataset(options.dataset, root, options.dataset_params, options.sequences);
  PointmapBenchmarkResult result;
  result.benchmark = benchmark;
  result.options = options;
  for (const std::string& name : dataset->ListSequences()) {
    const SequencePtr seq = PointmapBenchmarkFrames(dataset->OpenSequence(name), options);
    if (seq->empty()) throw InputError(root, name, "no frames", "a sequence with posed frames");
    const std::string pred_dir = predictions_dir + "/" + name;
    if (!fs::is_directory(pred_dir)) throw InputError(pred_dir, "", "missing", "the method's outputs of scene " + name);
    std::vector<ViewPoints> gt_views, pred_views;
    Rigid3 gt_world_from_cam0, pred_cam0_from_world;
    for (std::size_t i = 0; i < seq->size(); ++i) {
      const Frame f = seq->LoadFrame(i);
      const std::string where = name + "/" + f.name;
      if (!f.has_pose) throw InputError(root, where, "frame has no ground-truth pose", "posed frames");
      if (f.depth.empty()) throw InputError(root, where, "frame has no ground-truth depth", "depth");
      if (!f.has_intrinsics) throw InputError(root, where, "frame has no intrinsics", "calibrated frames");
      const PredictedView p = ReadPredictedView(pred_dir, i);
      if (i == 0) {
        gt_world_from_cam0 = f.world_from_cam;
        pred_cam0_from_world = p.world_from_cam.Inverse();
      }
      // GT at the prediction's size (nearest, dust3r), intrinsics scaled about pixel centres.
      const double sx = static_cast<double>(p.width) / f.depth.cols, sy = static_cast<double>(p.height) / f.depth.rows;
      if (std::abs(sx - sy) > 0.01 * std::max(sx, sy)) {
        throw InputError(pred_dir + "/depth/" + ZeroPad(static_cast<long long>(i), 6) + ".npy", "shape",
                         "aspect ratio " + std::to_string(p.width) + "x" + std::to_string(p.height) +
                             " differs from the ground truth's " + std::to_string(f.depth.cols) + "x" +
                             std::to_string(f.depth.rows),
                         "a prediction with the ground truth's aspect ratio");
      }
      cv::Mat depth = f.depth, mask = f.valid_mask;
      PinholeIntrinsics k = f.intrinsics;
      if (p.width != f.depth.cols || p.height != f.depth.rows) {
        cv::resize(f.depth, depth, cv::Size(p.width, p.height), 0, 0, cv::INTER_NEAREST);
        cv::resize(f.valid_mask, mask, cv::Size(p.width, p.height), 0, 0, cv::INTER_NEAREST);
        k = {f.intrinsics.fx * sx, f.intrinsics.fy * sy, (f.intrinsics.cx + 0.5) * sx - 0.5,
             (f.intrinsics.cy + 0.5) * sy - 0.5};
      }
      const std::size_t n = static_cast<std::size_t>(p.width) * p.height;
      std::vector<float> gt_depth(n);
      std::vector<uint8_t> valid(n);
      for (int r = 0; r < p.height; ++r) {
        for (int c = 0; c < p.width; ++c) {
          const std::size_t j = static_cast<std::size_t>(r) * p.width + c;
          gt_depth[j] = depth.at<float>(r, c);
          valid[j] = mask.at<uint8_t>(r, c) != 0 && gt_depth[j] > 0 && std::isfinite(p.depth[j]);
        }
      }
      ViewPoints g, q;
      g.width = q.width = p.width;
      g.height = q.height = p.height;
      g.valid = q.valid = valid;
      Unproject(gt_depth, k, gt_world_from_cam0.Inverse() * f.world_from_cam, valid, g);
      Unproject(p.depth, p.intrinsics, pred_cam0_from_world * p.world_from_cam, valid, q);
      gt_views.push_back(std::move(g));
      pred_views.push_back(std::move(q));
    }
    PointmapSceneResult scene;
    scene.name = name;
    scene.frames = seq->size();
    // Step 3: median-z shift, median-distance scale (torch lower medians), per cloud.
    auto shift_and_scale = [](std::vector<ViewPoints>& views, double& shift_z, double& scale) {
      std::vector<double> z;
      for (const ViewPoints& v : views) {
        for (std::size_t j = 0; j < v.points.size(); ++j) {
          if (v.valid[j]) z.push_back(v.points[j].z());
        }
      }
      if (z.empty()) return false;
      shift_z = LowerMedian(z);
      std::vector<double> axis[3];
      for (ViewPoints& v : views) {
        for (std::size_t j = 0; j < v.points.size(); ++j) {
          if (!v.valid[j]) continue;
          v.points[j].z() -= shift_z;
          for (int a = 0; a < 3; ++a) axis[a].push_back(v.points[j][a]);
        }
      }
      const Eigen::Vector3d centre(LowerMedian(axis[0]), LowerMedian(axis[1]), LowerMedian(axis[2]));
      std::vector<double> norms;
      for (const ViewPoints& v : views) {
        for (std::size_t j = 0; j < v.points.size(); ++j) {
          if (v.valid[j]) norms.push_back((v.points[j] - centre).norm());
        }
      }
      scale = LowerMedian(norms);
      return true;
    };
    if (!shift_and_scale(gt_views, scene.gt_shift_z, scene.gt_scale) ||
        !shift_and_scale(pred_views, scene.pred_shift_z, scene.pred_scale)) {
      throw InputError(root, name, "no valid ground-truth pixel in the keyframes", "depth > 0 somewhere");
    }
    const double factor = scene.gt_scale / std::clamp(scene.pred_scale, 1e-3, 1e3);
    // Step 4: centre crop, GT shift back, GT camera-0 pose.
    const Eigen::Vector3d back(0, 0, scene.gt_shift_z);
    for (std::size_t v = 0; v < gt_views.size(); ++v) {
      const ViewPoints& g = gt_views[v];
      const ViewPoints& q = pred_views[v];
      int top = 0, left = 0, bottom = g.height, right = g.width;
      if (options.crop_size > 0) {
        if (options.crop_size > g.width || options.crop_size > g.height) {
          throw InputError(pred_dir, "crop_size",
                           "crop of " + std::to_string(options.crop_size) + " pixels exceeds the " +
                               std::to_string(g.width) + "x" + std::to_string(g.height) + " view",
                           "predictions at least crop_size on each side");
        }
        top = g.height / 2 - options.crop_size / 2;
        left = g.width / 2 - options.crop_size / 2;
        bottom = top + options.crop_size;
        right = left + options.crop_size;
      }
      for (int r = top; r < bottom; ++r) {
        for (int c = left; c < right; ++c) {
          const std::size_t j = static_cast<std::size_t>(r) * g.width + c;
          if (!g.valid[j]) continue;
          scene.gt_points.push_back(gt_world_from_cam0 * (g.points[j] + back));
          scene.pred_points.push_back(gt_world_from_cam0 * (factor * q.points[j] + back));
        }
      }
    }
    scene.metrics = EvaluatePointmap(scene.pred_points, scene.gt_points, options.metrics, pred_dir, root + "/" + name);
    scene.stats = ReadSequenceRunStats(pred_dir);
    result.scenes.push_back(std::move(scene));
  }
  if (result.scenes.empty()) throw InputError(root, "", "no scenes", "the dataset's layout (docs/benchmarks.md)");
  PointmapMetrics& m = result.mean;
  for (const PointmapSceneResult& s : result.scenes) {
    const PointmapMetrics& x = s.metrics;
    m.acc += x.acc, m.acc_med += x.acc_med, m.comp += x.comp, m.comp_med += x.comp_med;
    m.nc += x.nc, m.nc_med += x.nc_med, m.nc1 += x.nc1, m.nc1_med += x.nc1_med, m.nc2 += x.nc2, m.nc2_med += x.nc2_med;
    if (s.stats.present) {
      ++result.num_with_stats;
      result.mean_fps += s.stats.frames_per_second;
      result.peak_memory_mb = std::max(result.peak_memory_mb, s.stats.peak_resident_mb);
    }
  }
  const double n = static_cast<double>(result.scenes.size());
  m.acc /= n, m.acc_med /= n, m.comp /= n, m.comp_med /= n, m.nc /= n, m.nc_med /= n;
  m.nc1 /= n, m.nc1_med /= n, m.nc2 /= n, m.nc2_med /= n;
  if (result.num_with_stats) result.mean_fps /= static_cast<double>(result.num_with_stats);
  return result;
}

std::string PointmapBenchmarkMarkdown(const PointmapBenchmarkResult& r) {
  std::ostringstream md;
  md << "## " << r.benchmark << " (" << r.options.dataset << ", keyframe stride " << r.options.kf_every
     << (r.options.kf_cap_half_length ? " capped at N/2" : "") << ")\n\n";
  md << "| scene | frames | Acc mean ↓ | Acc med ↓ | Comp mean ↓ | Comp med ↓ | NC mean ↑ | NC med ↑ | FPS | peak "
        "memory (MB) |\n";
  md << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  auto cells = [&](const PointmapMetrics& m) {
    md << FormatFixed(m.acc, 3) << " | " << FormatFixed(m.acc_med, 3) << " | " << FormatFixed(m.comp, 3) << " | "
       << FormatFixed(m.comp_med, 3) << " | " << FormatFixed(m.nc, 3) << " | " << FormatFixed(m.nc_med, 3) << " | ";
  };
  for (const PointmapSceneResult& s : r.scenes) {
    md << "| " << s.name << " | " << s.frames << " | ";
    cells(s.metrics);
    md << (s.stats.present ? FormatFixed(s.stats.frames_per_second, 2) : "n/a") << " | "
       << (s.stats.present ? FormatFixed(s.stats.peak_resident_mb, 0) : "n/a") << " |\n";
  }
  md << "| **mean (" << r.scenes.size() << " scenes)** | | ";
  cells(r.mean);
  md << (r.num_with_stats ? FormatFixed(r.mean_fps, 2) : "n/a") << " | "
     << (r.num_with_stats ? FormatFixed(r.peak_memory_mb, 0) + " (max)" : "n/a") << " |\n";
  return md.str();
}

void WritePointmapBenchmarkResult(const PointmapBenchmarkResult& r, const std::string& out_dir) {
  CreateDirectories(out_dir);
  auto metric_json = [](const PointmapMetrics& m) {
    nlohmann::json j;
    j["acc"] = m.acc, j["acc_med"] = m.acc_med, j["comp"] = m.comp, j["comp_med"] = m.comp_med;
    j["nc"] = m.nc, j["nc_med"] = m.nc_med, j["nc1"] = m.nc1, j["nc1_med"] = m.nc1_med;
    j["nc2"] = m.nc2, j["nc2_med"] = m.nc2_med;
    return j;
  };
  nlohmann::json all = metric_json(r.mean);
  all["benchmark"] = r.benchmark;
  all["dataset"] = r.options.dataset;
  all["dataset_params"] = r.options.dataset_params;
  all["kf_every"] = r.options.kf_every;
  all["kf_cap_half_length"] = r.options.kf_cap_half_length;
  all["max_frames"] = r.options.max_frames;
  all["crop_size"] = r.options.crop_size;
  all["num_scenes"] = r.scenes.size();
  if (r.num_with_stats) {
    all["mean_frames_per_second"] = r.mean_fps;
    all["peak_resident_mb"] = r.peak_memory_mb;
  }
  all["scenes"] = nlohmann::json::array();
  for (const PointmapSceneResult& s : r.scenes) {
    nlohmann::json j = nlohmann::json::parse(PointmapMetricsToJson(s.metrics, r.options.metrics));
    j["name"] = s.name;
    j["frames"] = s.frames;
    j["gt_shift_z"] = s.gt_shift_z;
    j["pred_shift_z"] = s.pred_shift_z;
    j["gt_scale"] = s.gt_scale;
    j["pred_scale"] = s.pred_scale;
    if (s.stats.present) {
      j["frames_per_second"] = s.stats.frames_per_second;
      j["peak_resident_mb"] = s.stats.peak_resident_mb;
    }
    const std::string dir = out_dir + "/" + s.name;
    CreateDirectories(dir);
    PlyWriteOptions ply;
    ply.double_precision = true;
    PointCloud pred, gt;
    pred.points = s.pred_points;
    gt.points = s.gt_points;
    WritePly(dir + "/pred.ply", pred, ply);
    WritePly(dir + "/gt.ply", gt, ply);
    WriteFileAtomic(dir + "/metrics.json", j.dump(2) + "\n");
    all["scenes"].push_back(j);
  }
  WriteFileAtomic(out_dir + "/results.json", all.dump(2) + "\n");
  WriteFileAtomic(out_dir + "/results.md", PointmapBenchmarkMarkdown(r));
}

}  // namespace rrr
