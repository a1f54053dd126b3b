// eval/benchmark_pose: camera-pose benchmark runner over per-frame outputs (see the header).
#include "eval/benchmark_pose.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "data_loaders/registry.h"
#include "eval/benchmark_common.h"
#include "eval/robustness_metrics.h"
#include "rrr/core/enum_names.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/geometry/rotation.h"
#include "rrr/io/npz.h"
#include "rrr/io/trajectory_io.h"

namespace rrr {
namespace fs = std::filesystem;

void PoseBenchmarkOptions::Visit(OptionVisitor& v) {
  v.Field("dataset", dataset, "reader registry name of the ground truth (sintel, tum_rgbd, scannet_test)");
  v.Field("dataset_params", dataset_params, "reader params: the evaluation subset (first=, stride=, max_frames=)");
  v.Field("sequences", sequences, "restrict to these sequences (empty = all the reader lists)");
  v.EnumField("prediction_source", prediction_source, PosePredictionSourceNames(),
              "camera: <seq>/camera/*.npz poses; trajectory: <seq>/trajectory.tum; trajectory_refined: "
              "<seq>/trajectory_refined.tum "
              "(rrr reconstruct with stream.refine_at_end)");
  v.Field("gt_timestamps_when_lengths_match", gt_timestamps_when_lengths_match,
          "equal lengths: the prediction takes the ground-truth timestamps (CUT3R)");
  v.Field("sample_sequences", sample_sequences, "> 0: a seeded random subset of this many listed sequences");
  v.Field("sample_seed", sample_seed, "seed of the sequence subset");
  v.EnumField("table", table, {"relpose", "dl3dv"},
              "markdown columns: relpose (ATE, RPE) or dl3dv (ATE-norm, ATE, Rot RMSE)");
  v.Section("metrics", metrics);
}

void PoseBenchmarkOptions::Check() const {
  RequireOption(!dataset.empty(), "dataset", "is empty", "a reader registry name");
  RequireOption(sample_sequences >= 0, "sample_sequences", "is negative", "0 (all) or a count");
  metrics.Check();
}

std::vector<std::string> PoseBenchmarkNames() {
  return {"dl3dv_pose", "scannet_pose", "sintel_pose", "tum_dynamics_pose"};
}

PoseBenchmarkOptions PoseBenchmarkPreset(const std::string& benchmark) {
  PoseBenchmarkOptions o;  // metrics: sim3, association by timestamp within 0.01 s (evo / CUT3R)
  if (benchmark == "sintel_pose") {
    o.dataset = "sintel";  // the 14 evaluation sequences, all frames
    o.dataset_params = {"stride=1", "max_frames=0"};
  } else if (benchmark == "tum_dynamics_pose") {
    o.dataset = "tum_rgbd";  // groundtruth_90: stride 3, 90 frames
    o.dataset_params = {"stride=3", "max_frames=90"};
  } else if (benchmark == "scannet_pose") {
    o.dataset = "scannet_test";  // pose_90: frames [:270:3]
    o.dataset_params = {"stride=3", "max_frames=90"};
  } else if (benchmark == "dl3dv_pose") {
    o.dataset = "dl3dv_benchmark";  // every frame of 25 seeded random scenes
    o.sample_sequences = 25;
    o.table = PoseTableStyle::kDl3dv;
  } else {
    std::string names;
    for (const auto& n : PoseBenchmarkNames()) names += (names.empty() ? "" : ", ") + n;
    throw InputError("option", "benchmark", "unknown pose benchmark '" + benchmark + "'", names);
  }
  return o;
}

std::vector<std::string> PoseBenchmarkSequenceList(const PoseBenchmarkOptions& options, const std::string& root) {
  const DatasetPtr dataset = OpenBenchmarkDataset(options.dataset, root, options.dataset_params, options.sequences);
  std::vector<std::string> names = dataset->ListSequences();
  if (options.sample_sequences <= 0) return names;
  if (static_cast<int>(names.size()) < options.sample_sequences) {
    throw InputError(root, "", "lists " + std::to_string(names.size()) + " sequences",
                     "at least sample_sequences = " + std::to_string(options.sample_sequences));
  }
  DistractorSamplerOptions draw;
  draw.num_clean = options.sample_sequences;
  draw.num_distractors = 0;
  draw.calibration_prefix = 0;
  draw.seed = static_cast<uint64_t>(options.sample_seed);
  std::vector<std::string> sampled;
  for (const StreamFrame& f : SampleDistractorStream(static_cast<int>(names.size()), 0, draw)) {
    sampled.push_back(names[static_cast<std::size_t>(f.index)]);
  }
  return sampled;
}

SequenceRunStats ReadRunStats(const std::string& path) {
  SequenceRunStats stats;
  if (!fs::exists(path)) return stats;
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot be opened", "a readable run_stats.jsonl");
  std::string line, last;
  long number = 0, last_number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    last = line;
    last_number = number;
  }
  if (last.empty()) return stats;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(last);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, LineLocation(last_number), std::string("not JSON: ") + e.what(), "one JSON object per line");
  }
  for (const char* key : {"frames_per_second", "peak_resident_mb"}) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_number() || !std::isfinite(j[key].get<double>())) {
      throw InputError(path, LineLocation(last_number), std::string("no finite number '") + key + "'",
                       "the fields of docs/outputs.md");
    }
  }
  stats.present = true;
  stats.frames_per_second = j["frames_per_second"].get<double>();
  stats.peak_resident_mb = j["peak_resident_mb"].get<double>();
  return stats;
}

SequenceRunStats ReadSequenceRunStats(const std::string& dir) {
  const std::string path = dir + "/eval_run.json";
  if (!fs::exists(path)) return ReadRunStats(dir + "/run_stats.jsonl");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFileToString(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, "", std::string("not JSON: ") + e.what(), "the eval_run.json of a --checkpoint run");
  }
  SequenceRunStats stats;
  for (const char* key : {"frames_per_second", "peak_resident_mb"}) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_number() || !std::isfinite(j[key].get<double>())) {
      throw InputError(path, key, "missing or not a finite number", "the eval_run.json of a --checkpoint run");
    }
  }
  stats.present = true;
  stats.frames_per_second = j["frames_per_second"].get<double>();
  stats.peak_resident_mb = j["peak_resident_mb"].get<double>();
  return stats;
}

namespace {

// The pose as a TUM row carries it (normalised quaternion), so files and memory agree.
Rigid3 AsTumPose(const Rigid3& pose) {
  return Rigid3(QuaternionFromMatrix(pose.rotation()).normalized(), pose.translation());
}

}  // namespace

Rigid3 ReadPredictedCameraPose(const std::string& path) {
  const auto arrays = ReadNpz(path);
  const auto it = arrays.find("pose");
  if (it == arrays.end()) throw InputError(path, "pose", "missing array", "'pose' (4, 4) world_from_cam");
  const NpyArray& a = it->second;
  if (a.shape.size() != 2 || (a.shape[0] != 4 && a.shape[0] != 3) || a.shape[1] != 4) {
    throw InputError(path, "pose", "wrong shape", "(4, 4) or (3, 4)");
  }
  const std::vector<double> v = a.ToFloat64();
  Eigen::Matrix<double, 3, 4> m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      const double x = a.fortran_order ? v[c * a.shape[0] + r] : v[r * 4 + c];
      if (!std::isfinite(x)) throw InputError(path, "pose", "non-finite entry", "finite numbers");
      m(r, c) = x;
    }
  }
  const double det = m.leftCols<3>().determinant();
  if (!(det > 0.5 && det < 2.0)) throw InputError(path, "pose", "rotation block is not a rotation", "det(R) near 1");
  return AsTumPose(Rigid3::FromMatrix(m));
}

const std::vector<std::string>& PosePredictionSourceNames() {
  static const std::vector<std::string> names = {"camera", "trajectory", "trajectory_refined"};
  return names;
}

Trajectory ReadPredictedTrajectory(const std::string& dir, PosePredictionSource source) {
  Trajectory t;
  if (source != PosePredictionSource::kCamera) {
    const std::string path = dir + "/" + EnumName(source, PosePredictionSourceNames()) + ".tum";
    if (!fs::exists(path)) {
      throw InputError(path, "", "missing",
                       source == PosePredictionSource::kTrajectory
                           ? "a TUM trajectory of the run"
                           : "the refined trajectory of a run with stream.refine_at_end");
    }
    return ReadTumTrajectory(path);
  }
  const std::string cam_dir = dir + "/camera";
  if (!fs::is_directory(cam_dir)) throw InputError(cam_dir, "", "missing", "camera/NNNNNN.npz per frame");
  std::vector<long long> indices;
  for (const auto& e : fs::directory_iterator(cam_dir)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".npz") continue;
    const std::string stem = e.path().stem().string();
    if (stem.empty() || stem.find_first_not_of("0123456789") != std::string::npos) {
      throw InputError(e.path().string(), "", "file name is not an index", "NNNNNN.npz");
    }
    indices.push_back(std::atoll(stem.c_str()));
  }
  std::sort(indices.begin(), indices.end());
  if (indices.empty()) throw InputError(cam_dir, "", "no .npz files", "camera/NNNNNN.npz per frame");
  for (std::size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] != static_cast<long long>(i)) {
      throw InputError(cam_dir, "", "frame index " + std::to_string(i) + " is missing", "indices 0..N-1 without gaps");
    }
    char stem[32];
    std::snprintf(stem, sizeof(stem), "%06lld", indices[i]);
    t.Append(static_cast<double>(i), ReadPredictedCameraPose(cam_dir + "/" + stem + ".npz"));
  }
  return t;
}

double RoundTo6Decimals(double value) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", value);
  return std::strtod(buf, nullptr);
}

PoseBenchmarkResult RunPoseBenchmark(const std::string& benchmark, const PoseBenchmarkOptions& options,
                                     const std::string& root, const std::string& predictions_dir) {
  options.Check();
  RequirePredictionsFolder(predictions_dir);
  const DatasetPtr dataset = OpenBenchmarkDataset(options.dataset, root, options.dataset_params, options.sequences);

  PoseBenchmarkResult result;
  result.benchmark = benchmark;
  result.options = options;
  for (const std::string& name : PoseBenchmarkSequenceList(options, root)) {
    const SequencePtr seq = dataset->OpenSequence(name);
    PoseSequenceResult s;
    s.name = name;
    for (const FrameRecord& r : seq->records()) {
      if (!r.has_pose) throw InputError(root, name + "/" + r.name, "frame has no ground-truth pose", "posed frames");
      s.ground_truth.Append(r.timestamp, AsTumPose(r.world_from_cam));
    }
    const std::string pred_dir = predictions_dir + "/" + name;
    if (!fs::is_directory(pred_dir))
      throw InputError(pred_dir, "", "missing", "the method's outputs of sequence " + name);
    s.estimate = ReadPredictedTrajectory(pred_dir, options.prediction_source);
    s.gt_frames = s.ground_truth.size();
    s.predicted_frames = s.estimate.size();
    if (options.gt_timestamps_when_lengths_match && s.estimate.size() == s.ground_truth.size()) {
      s.estimate.timestamps = s.ground_truth.timestamps;
    } else if (options.prediction_source == PosePredictionSource::kCamera &&
               s.estimate.size() < s.ground_truth.size() && fs::exists(pred_dir + "/keyframes.json")) {
      // Frames the run rejected have no outputs: its keyframes.json says which stream frame (= GT
      // frame of the subset) each output is, so each pose takes that frame's GT timestamp.
      const std::string kf = pred_dir + "/keyframes.json";
      const std::vector<int64_t> frames = ReadOutputStreamFrames(kf);
      if (frames.size() != s.estimate.size()) {
        throw InputError(kf, "events", std::to_string(frames.size()) + " outputs",
                         std::to_string(s.estimate.size()) + ", one per camera/NNNNNN.npz");
      }
      for (std::size_t i = 0; i < frames.size(); ++i) {
        if (frames[i] < 0 || frames[i] >= static_cast<int64_t>(s.ground_truth.size())) {
          throw InputError(kf, "events",
                           "output " + std::to_string(i) + " is stream frame " + std::to_string(frames[i]),
                           "a frame of the " + std::to_string(s.ground_truth.size()) + "-frame subset");
        }
        s.estimate.timestamps[i] = s.ground_truth.timestamps[static_cast<std::size_t>(frames[i])];
      }
      s.outputs_mapped_by_keyframes = true;
    } else if (options.prediction_source == PosePredictionSource::kTrajectoryRefined &&
               s.estimate.size() < s.ground_truth.size()) {
      // trajectory_refined.tum is stamped with stream frame ids (= frames of the subset).
      for (double& t : s.estimate.timestamps) {
        const auto frame = static_cast<int64_t>(std::llround(t));
        if (frame < 0 || frame >= static_cast<int64_t>(s.ground_truth.size()) || std::abs(t - frame) > 1e-9) {
          throw InputError(pred_dir + "/trajectory_refined.tum", "",
                           "time stamp " + std::to_string(t) + " is not a frame id",
                           "frame ids of the " + std::to_string(s.ground_truth.size()) + "-frame subset");
        }
        t = s.ground_truth.timestamps[static_cast<std::size_t>(frame)];
      }
    }
    s.stats = ReadSequenceRunStats(pred_dir);
    try {
      s.metrics = EvaluateTrajectory(s.ground_truth, s.estimate, options.metrics, "ground truth of " + name, pred_dir);
      s.evaluated = true;
      s.ate = RoundTo6Decimals(s.metrics.ate.rmse);
      s.rpe_trans = RoundTo6Decimals(s.metrics.rpe_trans.rmse);
      s.rpe_rot_deg = RoundTo6Decimals(s.metrics.rpe_rot_deg.rmse);
    } catch (const InputError& e) {
      // CUT3R skips sequences whose evaluation raises (degenerate alignment); we report why.
      s.skip_reason = e.what();
    }
    result.sequences.push_back(std::move(s));
  }
  for (const PoseSequenceResult& s : result.sequences) {
    if (s.evaluated) {
      ++result.num_evaluated;
      result.ate += s.ate;
      result.rpe_trans += s.rpe_trans;
      result.rpe_rot_deg += s.rpe_rot_deg;
      result.ate_norm_pct += s.metrics.ate_norm_pct;
      result.rot_rmse_deg += s.metrics.rot_deg.rmse;
    }
    if (s.stats.present) {
      ++result.num_with_stats;
      result.mean_fps += s.stats.frames_per_second;
      result.peak_memory_mb = std::max(result.peak_memory_mb, s.stats.peak_resident_mb);
    }
  }
  if (result.num_evaluated > 0) {
    result.ate /= result.num_evaluated;
    result.rpe_trans /= result.num_evaluated;
    result.rpe_rot_deg /= result.num_evaluated;
    result.ate_norm_pct /= result.num_evaluated;
    result.rot_rmse_deg /= result.num_evaluated;
  }
  if (result.num_with_stats > 0) result.mean_fps /= result.num_with_stats;
  return result;
}

namespace {

std::string Dl3dvMarkdown(const PoseBenchmarkResult& r) {
  std::ostringstream md;
  md << "## " << r.benchmark << " (" << r.options.dataset << ")\n\n";
  md << "| scene | frames | ATE-norm (%) ↓ | ATE-RMSE ↓ | Rot RMSE (deg) ↓ | FPS | peak memory (MB) |\n";
  md << "|---|---:|---:|---:|---:|---:|---:|\n";
  for (const PoseSequenceResult& s : r.sequences) {
    md << "| " << s.name << " | " << s.gt_frames << " | ";
    if (s.evaluated) {
      md << FormatFixed(s.metrics.ate_norm_pct, 3) << " | " << FormatFixed(s.metrics.ate.rmse, 4) << " | "
         << FormatFixed(s.metrics.rot_deg.rmse, 3) << " | ";
    } else {
      md << "skipped | | | ";
    }
    md << (s.stats.present ? FormatFixed(s.stats.frames_per_second, 2) : "n/a") << " | "
       << (s.stats.present ? FormatFixed(s.stats.peak_resident_mb, 0) : "n/a") << " |\n";
  }
  md << "| **mean (" << r.num_evaluated << " scenes)** | | **" << FormatFixed(r.ate_norm_pct, 3) << "** | **"
     << FormatFixed(r.ate, 4) << "** | **" << FormatFixed(r.rot_rmse_deg, 3) << "** | "
     << (r.num_with_stats ? FormatFixed(r.mean_fps, 2) : "n/a") << " | "
     << (r.num_with_stats ? FormatFixed(r.peak_memory_mb, 0) + " (max)" : "n/a") << " |\n";
  return md.str();
}

}  // namespace

std::string PoseBenchmarkMarkdown(const PoseBenchmarkResult& r) {
  if (r.options.table == PoseTableStyle::kDl3dv) return Dl3dvMarkdown(r);
  std::ostringstream md;
  md << "## " << r.benchmark << " (" << r.options.dataset << ")\n\n";
  md << "| sequence | frames | ATE ↓ | RPE trans ↓ | RPE rot (deg) ↓ | FPS | peak memory (MB) |\n";
  md << "|---|---:|---:|---:|---:|---:|---:|\n";
  for (const PoseSequenceResult& s : r.sequences) {
    md << "| " << s.name << " | " << s.gt_frames << " | ";
    if (s.evaluated) {
      md << FormatFixed(s.ate, 5) << " | " << FormatFixed(s.rpe_trans, 5) << " | " << FormatFixed(s.rpe_rot_deg, 5)
         << " | ";
    } else {
      md << "skipped | | | ";
    }
    if (s.stats.present) {
      md << FormatFixed(s.stats.frames_per_second, 2) << " | " << FormatFixed(s.stats.peak_resident_mb, 0) << " |\n";
    } else {
      md << "n/a | n/a |\n";
    }
  }
  md << "| **mean (" << r.num_evaluated << " sequences)** | | **" << FormatFixed(r.ate, 5) << "** | **"
     << FormatFixed(r.rpe_trans, 5) << "** | **" << FormatFixed(r.rpe_rot_deg, 5) << "** | "
     << (r.num_with_stats ? FormatFixed(r.mean_fps, 2) : "n/a") << " | "
     << (r.num_with_stats ? FormatFixed(r.peak_memory_mb, 0) + " (max)" : "n/a") << " |\n";
  return md.str();
}

void WritePoseBenchmarkResult(const PoseBenchmarkResult& r, const std::string& out_dir) {
  CreateDirectories(out_dir);
  nlohmann::json all;
  all["benchmark"] = r.benchmark;
  all["dataset"] = r.options.dataset;
  all["dataset_params"] = r.options.dataset_params;
  all["align"] = AlignmentModeName(r.options.metrics.align);
  all["num_sequences"] = r.sequences.size();
  all["num_evaluated"] = r.num_evaluated;
  all["ate"] = r.ate;
  all["rpe_trans"] = r.rpe_trans;
  all["rpe_rot_deg"] = r.rpe_rot_deg;
  all["ate_norm_pct"] = r.ate_norm_pct;
  all["rot_rmse_deg"] = r.rot_rmse_deg;
  all["sample_sequences"] = r.options.sample_sequences;
  all["sample_seed"] = r.options.sample_seed;
  if (r.num_with_stats) {
    all["mean_frames_per_second"] = r.mean_fps;
    all["peak_resident_mb"] = r.peak_memory_mb;
  }
  all["sequences"] = nlohmann::json::array();
  for (const PoseSequenceResult& s : r.sequences) {
    nlohmann::json j;
    j["name"] = s.name;
    j["gt_frames"] = s.gt_frames;
    j["predicted_frames"] = s.predicted_frames;
    j["outputs_mapped_by_keyframes"] = s.outputs_mapped_by_keyframes;
    j["evaluated"] = s.evaluated;
    if (s.evaluated) {
      j["ate"] = s.ate;
      j["rpe_trans"] = s.rpe_trans;
      j["rpe_rot_deg"] = s.rpe_rot_deg;
      j["metrics"] = nlohmann::json::parse(TrajectoryMetricsToJson(s.metrics));
      const std::string dir = out_dir + "/" + s.name;
      CreateDirectories(dir);
      WriteTumTrajectory(dir + "/gt.tum", s.ground_truth);
      WriteTumTrajectory(dir + "/est.tum", s.estimate);
      WriteFileAtomic(dir + "/metrics.json", j.dump(2) + "\n");
    } else {
      j["skip_reason"] = s.skip_reason;
    }
    if (s.stats.present) {
      j["frames_per_second"] = s.stats.frames_per_second;
      j["peak_resident_mb"] = s.stats.peak_resident_mb;
    }
    all["sequences"].push_back(j);
  }
  WriteFileAtomic(out_dir + "/results.json", all.dump(2) + "\n");
  WriteFileAtomic(out_dir + "/results.md", PoseBenchmarkMarkdown(r));
}

}  // namespace rrr
