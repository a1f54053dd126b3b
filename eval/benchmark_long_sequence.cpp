// eval/benchmark_long_sequence: long-sequence sweeps over the pose and point-map runners (see the header).
#include "eval/benchmark_long_sequence.h"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "eval/svg_plot.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"

namespace rrr {

void LongSequenceSelection::Visit(OptionVisitor& v) {
  v.Field("lengths", lengths, "frames per stream, one evaluation per length (e.g. [100, 200, 500, 1000])");
  v.Field("stride", stride, "take every stride-th frame from the start of each sequence");
  v.Field("skip_shorter", skip_shorter, "leave out sequences with fewer frames than a length at that length");
}

void LongSequenceSelection::Check() const {
  RequireOption(!lengths.empty(), "lengths", "is empty", "at least one length");
  for (int n : lengths) RequireOption(n >= 1, "lengths", "holds a length below 1", "positive frame counts");
  RequireOption(stride >= 1, "stride", "is below 1", "a stride >= 1");
}

void LongPoseBenchmarkOptions::Visit(OptionVisitor& v) {
  pose.Visit(v);
  selection.Visit(v);
}
void LongPoseBenchmarkOptions::Check() const {
  pose.Check();
  selection.Check();
}
void LongPointmapBenchmarkOptions::Visit(OptionVisitor& v) {
  pointmap.Visit(v);
  selection.Visit(v);
}
void LongPointmapBenchmarkOptions::Check() const {
  pointmap.Check();
  selection.Check();
}

std::vector<std::string> LongPoseBenchmarkNames() { return {"scannet_pose_long", "tum_dynamics_pose_long"}; }
std::vector<std::string> LongPointmapBenchmarkNames() { return {"sevenscenes_pointmap_long"}; }

namespace {

// dataset_params without the subset keys the selection sets.
std::vector<std::string> WithoutSubsetParams(const std::vector<std::string>& params) {
  std::vector<std::string> kept;
  for (const std::string& p : params) {
    const std::string key = p.substr(0, p.find('='));
    if (key != "first" && key != "stride" && key != "max_frames") kept.push_back(p);
  }
  return kept;
}

std::string Names(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

LongPoseBenchmarkOptions LongPoseBenchmarkPreset(const std::string& benchmark) {
  LongPoseBenchmarkOptions o;
  if (benchmark == "scannet_pose_long") {
    o.pose = PoseBenchmarkPreset("scannet_pose");
  } else if (benchmark == "tum_dynamics_pose_long") {
    o.pose = PoseBenchmarkPreset("tum_dynamics_pose");
  } else {
    throw InputError("option", "benchmark", "unknown long-sequence pose benchmark '" + benchmark + "'",
                     Names(LongPoseBenchmarkNames()));
  }
  o.pose.dataset_params = {};
  o.selection.lengths = {100, 200, 300, 400, 500, 600, 700, 800, 900, 1000};
  return o;
}

LongPointmapBenchmarkOptions LongPointmapBenchmarkPreset(const std::string& benchmark) {
  LongPointmapBenchmarkOptions o;
  if (benchmark != "sevenscenes_pointmap_long") {
    throw InputError("option", "benchmark", "unknown long-sequence point-map benchmark '" + benchmark + "'",
                     Names(LongPointmapBenchmarkNames()));
  }
  o.pointmap = PointmapBenchmarkPreset("sevenscenes_pointmap");
  o.pointmap.kf_every = 1;  // replaced by the selection's stride
  o.selection.lengths = {200, 500, 1000};
  return o;
}

PoseBenchmarkOptions PoseOptionsAtLength(const LongPoseBenchmarkOptions& options, const std::string& root,
                                         int64_t length, std::vector<std::string>* too_short) {
  options.Check();
  PoseBenchmarkOptions o = options.pose;
  const std::vector<std::string> base = WithoutSubsetParams(o.dataset_params);
  std::vector<std::string> all = base;
  all.insert(all.end(), {"first=0", "stride=" + std::to_string(options.selection.stride), "max_frames=0"});
  const DatasetPtr data = OpenBenchmarkDataset(o.dataset, root, all, o.sequences);
  std::vector<std::string> included;
  for (const std::string& name : data->ListSequences()) {
    const bool enough = static_cast<int64_t>(data->OpenSequence(name)->size()) >= length;
    if (enough || !options.selection.skip_shorter) {
      included.push_back(name);
    } else if (too_short) {
      too_short->push_back(name);
    }
  }
  o.sequences = included;
  o.dataset_params = base;
  o.dataset_params.insert(o.dataset_params.end(), {"first=0", "stride=" + std::to_string(options.selection.stride),
                                                   "max_frames=" + std::to_string(length)});
  return o;
}

PointmapBenchmarkOptions PointmapOptionsAtLength(const LongPointmapBenchmarkOptions& options, const std::string& root,
                                                 int64_t length, std::vector<std::string>* too_short) {
  options.Check();
  PointmapBenchmarkOptions o = options.pointmap;
  o.kf_every = static_cast<int>(options.selection.stride);
  o.kf_cap_half_length = false;
  o.max_frames = 0;
  const DatasetPtr data = OpenBenchmarkDataset(o.dataset, root, o.dataset_params, o.sequences);
  std::vector<std::string> included;
  for (const std::string& name : data->ListSequences()) {
    const bool enough = static_cast<int64_t>(PointmapBenchmarkFrames(data->OpenSequence(name), o)->size()) >= length;
    if (enough || !options.selection.skip_shorter) {
      included.push_back(name);
    } else if (too_short) {
      too_short->push_back(name);
    }
  }
  o.sequences = included;
  o.max_frames = length;
  return o;
}

LongSequenceRow LongRowFromPose(int64_t length, const PoseBenchmarkResult& r, std::vector<std::string> too_short) {
  LongSequenceRow row;
  row.length = length;
  row.too_short = std::move(too_short);
  row.num_sequences = r.num_evaluated;
  row.evaluated = r.num_evaluated > 0;
  row.ate = r.ate;
  row.rpe_trans = r.rpe_trans;
  row.rpe_rot_deg = r.rpe_rot_deg;
  row.has_stats = r.num_with_stats > 0;
  row.mean_fps = r.mean_fps;
  row.peak_memory_mb = r.peak_memory_mb;
  return row;
}

LongSequenceRow LongRowFromPointmap(int64_t length, const PointmapBenchmarkResult& r,
                                    std::vector<std::string> too_short) {
  LongSequenceRow row;
  row.length = length;
  row.too_short = std::move(too_short);
  row.num_sequences = r.scenes.size();
  row.evaluated = !r.scenes.empty();
  row.pointmap = r.mean;
  row.has_stats = r.num_with_stats > 0;
  row.mean_fps = r.mean_fps;
  row.peak_memory_mb = r.peak_memory_mb;
  return row;
}

LongSequenceResult RunLongPoseSweep(const std::string& benchmark, const LongPoseBenchmarkOptions& options,
                                    const std::string& root, const std::string& predictions_dir,
                                    const std::string& out_dir, const LongSequenceHook& hook) {
  LongSequenceResult sweep;
  sweep.benchmark = benchmark;
  sweep.kind = LongSequenceResult::Kind::kPose;
  for (int n : options.selection.lengths) {
    LongSequenceStage stage;
    stage.length = n;
    stage.tag = "n" + std::to_string(n);
    PoseBenchmarkOptions o = PoseOptionsAtLength(options, root, n, &stage.too_short);
    LongSequenceRow row;
    row.length = n;
    row.too_short = stage.too_short;
    if (!o.sequences.empty()) {
      o.sequences = PoseBenchmarkSequenceList(o, root);  // a seeded subset, resolved once
      stage.dataset = o.dataset;
      stage.params = o.dataset_params;
      stage.sequences = o.sequences;
      if (hook && !hook(stage)) {
        sweep.rows.push_back(row);
        continue;
      }
      const PoseBenchmarkResult r = RunPoseBenchmark(benchmark, o, root, predictions_dir + "/" + stage.tag);
      WritePoseBenchmarkResult(r, out_dir + "/" + stage.tag);
      row = LongRowFromPose(n, r, stage.too_short);
    }
    sweep.rows.push_back(row);
  }
  return sweep;
}

LongSequenceResult RunLongPointmapSweep(const std::string& benchmark, const LongPointmapBenchmarkOptions& options,
                                        const std::string& root, const std::string& predictions_dir,
                                        const std::string& out_dir, const LongSequenceHook& hook) {
  LongSequenceResult sweep;
  sweep.benchmark = benchmark;
  sweep.kind = LongSequenceResult::Kind::kPointmap;
  for (int n : options.selection.lengths) {
    LongSequenceStage stage;
    stage.length = n;
    stage.tag = "n" + std::to_string(n);
    const PointmapBenchmarkOptions o = PointmapOptionsAtLength(options, root, n, &stage.too_short);
    LongSequenceRow row;
    row.length = n;
    row.too_short = stage.too_short;
    if (!o.sequences.empty()) {
      stage.dataset = o.dataset;
      stage.params = o.dataset_params;
      stage.sequences = o.sequences;
      stage.select = [o](const SequencePtr& seq) { return PointmapBenchmarkFrames(seq, o); };
      if (hook && !hook(stage)) {
        sweep.rows.push_back(row);
        continue;
      }
      const PointmapBenchmarkResult r = RunPointmapBenchmark(benchmark, o, root, predictions_dir + "/" + stage.tag);
      WritePointmapBenchmarkResult(r, out_dir + "/" + stage.tag);
      row = LongRowFromPointmap(n, r, stage.too_short);
    }
    sweep.rows.push_back(row);
  }
  return sweep;
}

std::string LongSequenceMarkdown(const LongSequenceResult& r) {
  std::ostringstream md;
  const bool pose = r.kind == LongSequenceResult::Kind::kPose;
  md << "## " << r.benchmark << " (one pass per length)\n\n";
  if (pose) {
    md << "| frames | sequences | ATE ↓ | RPE trans ↓ | RPE rot (deg) ↓ | FPS | peak memory (MB) | too short |\n";
    md << "|---:|---:|---:|---:|---:|---:|---:|---|\n";
  } else {
    md << "| frames | scenes | Acc mean ↓ | Acc med ↓ | Comp mean ↓ | Comp med ↓ | NC mean ↑ | NC med ↑ | FPS | peak "
          "memory (MB) | too short |\n";
    md << "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  }
  for (const LongSequenceRow& row : r.rows) {
    md << "| " << row.length << " | " << row.num_sequences << " | ";
    if (!row.evaluated) {
      md << (pose ? "n/a | n/a | n/a | " : "n/a | n/a | n/a | n/a | n/a | n/a | ");
    } else if (pose) {
      md << FormatFixed(row.ate, 5) << " | " << FormatFixed(row.rpe_trans, 5) << " | "
         << FormatFixed(row.rpe_rot_deg, 5) << " | ";
    } else {
      const PointmapMetrics& m = row.pointmap;
      md << FormatFixed(m.acc, 3) << " | " << FormatFixed(m.acc_med, 3) << " | " << FormatFixed(m.comp, 3) << " | "
         << FormatFixed(m.comp_med, 3) << " | " << FormatFixed(m.nc, 3) << " | " << FormatFixed(m.nc_med, 3) << " | ";
    }
    md << (row.has_stats ? FormatFixed(row.mean_fps, 2) : "n/a") << " | "
       << (row.has_stats ? FormatFixed(row.peak_memory_mb, 0) : "n/a") << " | " << Names(row.too_short) << " |\n";
  }
  return md.str();
}

void WriteLongSequenceResult(const LongSequenceResult& r, const std::string& out_dir) {
  CreateDirectories(out_dir);
  nlohmann::json j;
  j["benchmark"] = r.benchmark;
  j["kind"] = r.kind == LongSequenceResult::Kind::kPose ? "pose" : "pointmap";
  j["lengths"] = nlohmann::json::array();
  for (const LongSequenceRow& row : r.rows) {
    nlohmann::json x;
    x["length"] = row.length;
    x["num_sequences"] = row.num_sequences;
    x["evaluated"] = row.evaluated;
    x["too_short"] = row.too_short;
    x["results"] = "n" + std::to_string(row.length) + "/results.json";
    if (row.evaluated && r.kind == LongSequenceResult::Kind::kPose) {
      x["ate"] = row.ate;
      x["rpe_trans"] = row.rpe_trans;
      x["rpe_rot_deg"] = row.rpe_rot_deg;
    } else if (row.evaluated) {
      const PointmapMetrics& m = row.pointmap;
      x["acc"] = m.acc, x["acc_med"] = m.acc_med, x["comp"] = m.comp, x["comp_med"] = m.comp_med;
      x["nc"] = m.nc, x["nc_med"] = m.nc_med;
    }
    if (row.has_stats) {
      x["mean_frames_per_second"] = row.mean_fps;
      x["peak_resident_mb"] = row.peak_memory_mb;
    }
    j["lengths"].push_back(x);
  }
  WriteFileAtomic(out_dir + "/results.json", j.dump(2) + "\n");
  WriteFileAtomic(out_dir + "/results.md", LongSequenceMarkdown(r));
  WriteFileAtomic(out_dir + "/compute_cost.csv", ComputeCostCsv(r));
  WriteFileAtomic(out_dir + "/compute_cost.svg", ComputeCostSvg(r));
}

std::string ComputeCostCsv(const LongSequenceResult& r) {
  std::string csv = "length,num_sequences,mean_frames_per_second,peak_resident_mb\n";
  char line[160];
  for (const LongSequenceRow& row : r.rows) {
    if (row.has_stats) {
      std::snprintf(line, sizeof(line), "%lld,%zu,%.6g,%.6g\n", static_cast<long long>(row.length), row.num_sequences,
                    row.mean_fps, row.peak_memory_mb);
    } else {
      std::snprintf(line, sizeof(line), "%lld,%zu,,\n", static_cast<long long>(row.length), row.num_sequences);
    }
    csv += line;
  }
  return csv;
}

std::string ComputeCostSvg(const LongSequenceResult& r) {
  SvgSeries fps{"", "#1f77b4", {}, {}}, memory{"", "#d62728", {}, {}};
  for (const LongSequenceRow& row : r.rows) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    fps.x.push_back(static_cast<double>(row.length));
    fps.y.push_back(row.has_stats ? row.mean_fps : nan);
    memory.x.push_back(static_cast<double>(row.length));
    memory.y.push_back(row.has_stats ? row.peak_memory_mb : nan);
  }
  SvgPanel a{r.benchmark + ": frames per second", "input frames", "frames / s", {}, {fps}};
  SvgPanel b{r.benchmark + ": peak resident memory", "input frames", "MiB", {}, {memory}};
  return SvgLinePlot({a, b});
}

}  // namespace rrr
