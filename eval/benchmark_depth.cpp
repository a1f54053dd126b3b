// eval/benchmark_depth: video-depth benchmark runner over per-frame outputs (see the header).
#include "eval/benchmark_depth.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "data_loaders/readers/reader_util.h"
#include "data_loaders/registry.h"
#include "eval/benchmark_common.h"
#include "rrr/core/enum_names.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/npy.h"

namespace rrr {
namespace fs = std::filesystem;

void DepthBenchmarkOptions::Visit(OptionVisitor& v) {
  v.Field("dataset", dataset, "reader registry name of the ground truth (sintel, bonn, kitti_depth)");
  v.Field("dataset_params", dataset_params, "reader params: the evaluation subset (first=, stride=, max_frames=)");
  v.Field("sequences", sequences, "restrict to these sequences (empty = all the reader lists)");
  v.Section("depth", depth);
}

void DepthBenchmarkOptions::Check() const {
  RequireOption(!dataset.empty(), "dataset", "is empty", "a reader registry name");
  depth.Check();
}

std::vector<std::string> DepthBenchmarkNames() { return {"bonn_depth", "kitti_depth", "sintel_depth"}; }

DepthBenchmarkOptions DepthBenchmarkPreset(const std::string& benchmark) {
  DepthBenchmarkOptions o;
  // The R^3 paper reports video depth "under per-sequence median scale alignment" (appendix, video
  // depth against DA3-Large). CUT3R's run.sh uses --align scale (IRLS L1 scale):
  // configs/eval/cut3r/<benchmark>.yaml, or --set depth.align=scale.
  o.depth.align = DepthAlignment::kMedian;
  if (benchmark == "sintel_depth") {
    o.dataset = "sintel";
    o.dataset_params = {"stride=1", "max_frames=0"};
    o.depth.max_depth = 70.0;
    o.depth.clip_pred = 70.0;
  } else if (benchmark == "bonn_depth") {
    o.dataset = "bonn";
    o.dataset_params = {"first=30", "stride=1", "max_frames=110"};
    o.depth.max_depth = 70.0;
  } else if (benchmark == "kitti_depth") {
    o.dataset = "kitti_depth";
    o.dataset_params = {"stride=1", "max_frames=110"};
  } else {
    std::string names;
    for (const auto& n : DepthBenchmarkNames()) names += (names.empty() ? "" : ", ") + n;
    throw InputError("option", "benchmark", "unknown video-depth benchmark '" + benchmark + "'", names);
  }
  return o;
}

namespace {

// A predicted depth map resized (float32 bicubic, as cv2 in CUT3R) to height x width.
DepthMap ReadPredictedDepth(const std::string& path, int height, int width) {
  const NpyArray a = ReadNpy(path);
  std::vector<int64_t> dims;
  for (int64_t d : a.shape) {
    if (d != 1) dims.push_back(d);
  }
  if (dims.size() != 2 || a.fortran_order) throw InputError(path, "shape", "not a C-order 2-D map", "(H, W) depth");
  const int h = static_cast<int>(dims[0]), w = static_cast<int>(dims[1]);
  DepthMap m;
  m.height = height;
  m.width = width;
  if (h == height && w == width) {
    m.values = a.ToFloat64();
    return m;
  }
  const std::vector<float> f = a.ToFloat32();
  cv::Mat src(h, w, CV_32FC1, const_cast<float*>(f.data())), dst;
  cv::resize(src, dst, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
  m.values.assign(dst.begin<float>(), dst.end<float>());
  return m;
}

}  // namespace

DepthBenchmarkResult RunDepthBenchmark(const std::string& benchmark, const DepthBenchmarkOptions& options,
                                       const std::string& root, const std::string& predictions_dir) {
  options.Check();
  RequirePredictionsFolder(predictions_dir);
  const DatasetPtr dataset = OpenBenchmarkDataset(options.dataset, root, options.dataset_params, options.sequences);
  DepthBenchmarkResult result;
  result.benchmark = benchmark;
  result.options = options;
  result.evaluation.options = options.depth;
  for (const std::string& name : dataset->ListSequences()) {
    const SequencePtr seq = dataset->OpenSequence(name);
    const std::string pred_dir = predictions_dir + "/" + name;
    std::vector<DepthMap> gt, pred;
    for (std::size_t i = 0; i < seq->size(); ++i) {
      const Frame f = seq->LoadFrame(i);
      if (f.depth.empty()) throw InputError(root, name + "/" + f.name, "frame has no ground-truth depth", "depth");
      DepthMap g;
      g.height = f.depth.rows;
      g.width = f.depth.cols;
      g.values.reserve(static_cast<std::size_t>(g.height) * g.width);
      for (int r = 0; r < g.height; ++r) {
        for (int c = 0; c < g.width; ++c)
          g.values.push_back(f.valid_mask.at<uint8_t>(r, c) ? f.depth.at<float>(r, c) : 0.0);
      }
      const std::string path = pred_dir + "/depth/" + ZeroPad(static_cast<long long>(i), 6) + ".npy";
      if (!fs::exists(path)) throw InputError(path, "", "missing", "one depth/NNNNNN.npy per ground-truth frame");
      pred.push_back(ReadPredictedDepth(path, g.height, g.width));
      gt.push_back(std::move(g));
    }
    DepthMetrics m = EvaluateDepthSequence(pred, gt, options.depth, pred_dir);
    m.name = name;
    result.evaluation.sequences.push_back(m);
    result.stats.push_back(ReadSequenceRunStats(pred_dir));
  }
  if (result.evaluation.sequences.empty()) throw InputError(root, "", "no sequences", "the dataset's layout");
  result.evaluation.average = AverageDepthMetrics(result.evaluation.sequences);
  for (const SequenceRunStats& s : result.stats) {
    if (!s.present) continue;
    ++result.num_with_stats;
    result.mean_fps += s.frames_per_second;
    result.peak_memory_mb = std::max(result.peak_memory_mb, s.peak_resident_mb);
  }
  if (result.num_with_stats) result.mean_fps /= result.num_with_stats;
  return result;
}

std::string DepthBenchmarkMarkdown(const DepthBenchmarkResult& r) {
  std::ostringstream md;
  md << "## " << r.benchmark << " (" << r.options.dataset << ", align "
     << EnumName(r.options.depth.align, DepthAlignmentNames()) << ")\n\n";
  md << "| sequence | frames | Abs Rel ↓ | δ<1.25 ↑ | FPS | peak memory (MB) |\n|---|---:|---:|---:|---:|---:|\n";
  for (std::size_t i = 0; i < r.evaluation.sequences.size(); ++i) {
    const DepthMetrics& m = r.evaluation.sequences[i];
    md << "| " << m.name << " | " << m.num_frames << " | " << FormatFixed(m.abs_rel, 3) << " | "
       << FormatFixed(100 * m.delta_1_25, 1) << " | "
       << (r.stats[i].present ? FormatFixed(r.stats[i].frames_per_second, 2) : "n/a") << " | "
       << (r.stats[i].present ? FormatFixed(r.stats[i].peak_resident_mb, 0) : "n/a") << " |\n";
  }
  const DepthMetrics& a = r.evaluation.average;
  md << "| **weighted mean** | | **" << FormatFixed(a.abs_rel, 3) << "** | **" << FormatFixed(100 * a.delta_1_25, 1)
     << "** | " << (r.num_with_stats ? FormatFixed(r.mean_fps, 2) : "n/a") << " | "
     << (r.num_with_stats ? FormatFixed(r.peak_memory_mb, 0) + " (max)" : "n/a") << " |\n";
  return md.str();
}

void WriteDepthBenchmarkResult(const DepthBenchmarkResult& r, const std::string& out_dir) {
  CreateDirectories(out_dir);
  nlohmann::json j = nlohmann::json::parse(DepthEvaluationToJson(r.evaluation));
  j["benchmark"] = r.benchmark;
  j["dataset"] = r.options.dataset;
  j["dataset_params"] = r.options.dataset_params;
  for (std::size_t i = 0; i < r.stats.size() && i < j["sequences"].size(); ++i) {
    if (!r.stats[i].present) continue;
    j["sequences"][i]["frames_per_second"] = r.stats[i].frames_per_second;
    j["sequences"][i]["peak_resident_mb"] = r.stats[i].peak_resident_mb;
  }
  if (r.num_with_stats) {
    j["mean_frames_per_second"] = r.mean_fps;
    j["peak_resident_mb"] = r.peak_memory_mb;
  }
  WriteFileAtomic(out_dir + "/results.json", j.dump(2) + "\n");
  WriteFileAtomic(out_dir + "/results.md", DepthBenchmarkMarkdown(r));
}

}  // namespace rrr
