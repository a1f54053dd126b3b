// eval/benchmark_registry: the six benchmark families and the steps they share.
#include "eval/benchmark_registry.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "eval/benchmark_depth.h"
#include "eval/benchmark_long_sequence.h"
#include "eval/benchmark_pointmap.h"
#include "eval/benchmark_pose.h"
#include "eval/benchmark_reconstruct.h"
#include "eval/benchmark_robustness.h"
#include "eval/paper_tables.h"
#include "rrr/core/error.h"

namespace rrr {

BenchmarkContext::BenchmarkContext(const BenchmarkRunRequest& request, std::string predictions)
    : request_(request), predictions_(std::move(predictions)) {}

void BenchmarkContext::RequirePredictions() const {
  if (!request_.plan_only && predictions_.empty()) {
    throw InputError("argument", "--predictions", "missing", "a predictions folder or --checkpoint");
  }
}

bool BenchmarkContext::Prepare(const std::string& dataset, const std::vector<std::string>& params,
                               const std::vector<std::string>& sequences, const BenchmarkFrameSelection& select,
                               const std::string& plan_dir, const std::string& pred_dir) {
  if (request_.plan_only) {
    printed_ << "frames of " << request_.benchmark << " (lists in " << plan_dir << "):\n\n"
             << WriteFramePlan(PlanBenchmarkFrames(dataset, request_.root, params, sequences, select), plan_dir)
             << "\n";
    return false;
  }
  if (from_checkpoint()) {
    ReconstructBenchmarkSequences(dataset, request_.root, params, sequences, request_.reconstruct, pred_dir, select);
  }
  return true;
}

namespace {

// A summary builder over one results.json: add(header, path, decimals) looks a value up.
struct Summary {
  explicit Summary(const std::string& text) : text(text) {}
  void add(const std::string& header, const std::string& path, int decimals) {
    const PaperTableCell c = ResultsValue(text, path);
    values.push_back({header, c.present, c.value, decimals});
  }
  const std::string& text;
  std::vector<SummaryValue> values;
};

std::string RunPose(const std::string& benchmark, BenchmarkContext& context) {
  context.RequirePredictions();
  const BenchmarkRunRequest& request = context.request();
  PoseBenchmarkOptions options = PoseBenchmarkPreset(benchmark);
  context.LoadOptions(options);
  // A seeded subset (dl3dv_pose) is resolved once, so the plan, the runs and the scores agree.
  if (options.sample_sequences > 0) options.sequences = PoseBenchmarkSequenceList(options, request.root);
  if (!context.Prepare(options.dataset, options.dataset_params, options.sequences, {}, request.out + "/plan",
                       context.predictions())) {
    return context.printed().str();
  }
  const PoseBenchmarkResult result = RunPoseBenchmark(benchmark, options, request.root, context.predictions());
  WritePoseBenchmarkResult(result, request.out);
  return PoseBenchmarkMarkdown(result);
}

std::vector<SummaryValue> PoseSummary(const std::string& benchmark, const std::string& text) {
  Summary s(text);
  if (benchmark == "dl3dv_pose") {
    s.add("ATE-norm (%)", "ate_norm_pct", 2);
    s.add("ATE", "ate", 3);
    s.add("Rot RMSE (deg)", "rot_rmse_deg", 2);
  } else {
    s.add("ATE", "ate", 4);
    s.add("RPE-T", "rpe_trans", 4);
    s.add("RPE-R", "rpe_rot_deg", 3);
  }
  return s.values;
}

std::string RunDepth(const std::string& benchmark, BenchmarkContext& context) {
  context.RequirePredictions();
  const BenchmarkRunRequest& request = context.request();
  DepthBenchmarkOptions options = DepthBenchmarkPreset(benchmark);
  context.LoadOptions(options);
  if (!context.Prepare(options.dataset, options.dataset_params, options.sequences, {}, request.out + "/plan",
                       context.predictions())) {
    return context.printed().str();
  }
  const DepthBenchmarkResult result = RunDepthBenchmark(benchmark, options, request.root, context.predictions());
  WriteDepthBenchmarkResult(result, request.out);
  return DepthBenchmarkMarkdown(result);
}

std::vector<SummaryValue> DepthSummary(const std::string&, const std::string& text) {
  Summary s(text);
  s.add("Abs Rel", "abs_rel", 3);
  s.add("delta<1.25", "delta_1_25", 3);
  return s.values;
}

std::string RunPointmap(const std::string& benchmark, BenchmarkContext& context) {
  context.RequirePredictions();
  const BenchmarkRunRequest& request = context.request();
  PointmapBenchmarkOptions options = PointmapBenchmarkPreset(benchmark);
  context.LoadOptions(options);
  if (!context.Prepare(
          options.dataset, options.dataset_params, options.sequences,
          [options](const SequencePtr& s) { return PointmapBenchmarkFrames(s, options); }, request.out + "/plan",
          context.predictions())) {
    return context.printed().str();
  }
  const PointmapBenchmarkResult result = RunPointmapBenchmark(benchmark, options, request.root, context.predictions());
  WritePointmapBenchmarkResult(result, request.out);
  return PointmapBenchmarkMarkdown(result);
}

std::vector<SummaryValue> PointmapSummary(const std::string&, const std::string& text) {
  Summary s(text);
  s.add("Acc", "acc", 3);
  s.add("Comp", "comp", 3);
  s.add("NC", "nc", 3);
  return s.values;
}

// Long sequences: one stage per evaluated length; --plan-only prints each length's frame lists,
// --checkpoint reconstructs each length.
template <class Options, class Sweep>
std::string RunLong(const std::string& benchmark, BenchmarkContext& context, Options options, Sweep sweep) {
  context.RequirePredictions();
  const BenchmarkRunRequest& request = context.request();
  context.LoadOptions(options);
  auto hook = [&](const LongSequenceStage& stage) {
    if (request.plan_only) {
      context.printed() << "## " << stage.tag << "\n\n";
      if (!stage.too_short.empty()) {
        context.printed() << "left out (fewer than " << stage.length << " frames):";
        for (const auto& t : stage.too_short) context.printed() << " " << t;
        context.printed() << "\n\n";
      }
    }
    return context.Prepare(stage.dataset, stage.params, stage.sequences, stage.select,
                           request.out + "/plan/" + stage.tag, context.predictions() + "/" + stage.tag);
  };
  const LongSequenceResult result = sweep(benchmark, options, request.root, context.predictions(), request.out, hook);
  if (request.plan_only) return context.printed().str();
  WriteLongSequenceResult(result, request.out);
  return LongSequenceMarkdown(result);
}

// One column group per evaluated length: ATE, or Acc / Comp / NC.
std::vector<SummaryValue> LongSummary(const std::string& text, bool pose) {
  Summary s(text);
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.contains("lengths") || !doc["lengths"].is_array()) return s.values;
  for (std::size_t k = 0; k < doc["lengths"].size(); ++k) {
    const std::string n = std::to_string(doc["lengths"][k].value("length", int64_t{0}));
    const std::string at = "lengths/" + std::to_string(k) + "/";
    if (pose) {
      s.add("ATE " + n, at + "ate", 3);
    } else {
      s.add("Acc " + n, at + "acc", 3);
      s.add("Comp " + n, at + "comp", 3);
      s.add("NC " + n, at + "nc", 3);
    }
  }
  return s.values;
}

// Robustness: the seeded streams are planned (and written) first; the scores read each trial's
// decisions (--predictions, or the --checkpoint runs' keyframes.json).
std::string RunRobustness(const std::string& benchmark, BenchmarkContext& context) {
  const BenchmarkRunRequest& request = context.request();
  RobustnessBenchmarkOptions options = RobustnessBenchmarkPreset(benchmark);
  context.LoadOptions(options);
  const std::vector<PlannedStream> streams = PlanRobustnessStreams(options, request.root);
  WriteRobustnessStreams(streams, request.out);
  if (request.plan_only) return context.printed().str();
  if (context.from_checkpoint()) {
    ReconstructRobustnessStreams(streams, options.calibration_prefix, request.reconstruct, context.predictions());
  }
  if (context.predictions().empty()) {
    throw InputError("argument", "--predictions", "missing", "a decisions folder or --checkpoint");
  }
  const RobustnessBenchmarkResult result =
      RunRobustnessBenchmark(benchmark, options, request.root, context.predictions());
  WriteRobustnessBenchmarkResult(result, request.out);
  return RobustnessBenchmarkMarkdown(result);
}

std::vector<SummaryValue> RobustnessSummary(const std::string&, const std::string& text) {
  Summary s(text);
  s.add("SR", "settings/*/success_rate", 3);
  s.add("BFS", "settings/*/bfs", 3);
  s.add("ATE", "settings/*/ate", 3);
  return s.values;
}

}  // namespace

const std::vector<BenchmarkFamily>& BenchmarkFamilies() {
  static const std::vector<BenchmarkFamily> families = {
      {"pose", PoseBenchmarkNames, RunPose, PoseSummary},
      {"video depth", DepthBenchmarkNames, RunDepth, DepthSummary},
      {"point maps", PointmapBenchmarkNames, RunPointmap, PointmapSummary},
      {"long-sequence pose", LongPoseBenchmarkNames,
       [](const std::string& benchmark, BenchmarkContext& context) {
         return RunLong(benchmark, context, LongPoseBenchmarkPreset(benchmark), RunLongPoseSweep);
       },
       [](const std::string&, const std::string& text) { return LongSummary(text, /*pose=*/true); }},
      {"long-sequence point maps", LongPointmapBenchmarkNames,
       [](const std::string& benchmark, BenchmarkContext& context) {
         return RunLong(benchmark, context, LongPointmapBenchmarkPreset(benchmark), RunLongPointmapSweep);
       },
       [](const std::string&, const std::string& text) { return LongSummary(text, /*pose=*/false); }},
      {"robustness", RobustnessBenchmarkNames, RunRobustness, RobustnessSummary},
  };
  return families;
}

const BenchmarkFamily& BenchmarkFamilyOf(const std::string& benchmark) {
  for (const BenchmarkFamily& family : BenchmarkFamilies()) {
    const std::vector<std::string> names = family.benchmarks();
    if (std::find(names.begin(), names.end(), benchmark) != names.end()) return family;
  }
  std::string all;
  for (const std::string& n : BenchmarkNames()) all += (all.empty() ? "" : ", ") + n;
  throw InputError("argument", "--benchmark", "unknown benchmark '" + benchmark + "'", "one of: " + all);
}

}  // namespace rrr
