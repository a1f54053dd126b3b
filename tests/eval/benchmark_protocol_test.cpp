// The benchmark runners' defaults are the R^3 paper's stated protocol wherever its text states one
// (docs/benchmarks.md cites each sentence), read back from the options the runners resolve; the
// peers' code protocols stay available as configs (configs/eval/cut3r/).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "eval/benchmark_depth.h"
#include "eval/benchmark_pointmap.h"
#include "eval/benchmark_pose.h"
#include "eval/benchmark_reconstruct.h"
#include "eval/benchmark_robustness.h"
#include "eval/benchmark_run.h"
#include "eval/paper_tables.h"
#include "rrr/core/options.h"
#include "rrr/stream/outlier_gate.h"

namespace rrr {
namespace {

const std::string kConfigs = std::string(RRR_TEST_DATA_DIR) + "/../../configs/eval/";

bool IsSinglePass(const std::string& name) {
  return name == "dl3dv_pose" || (name.size() > 5 && name.compare(name.size() - 5, 5, "_long") == 0);
}

TEST(PaperProtocol, CheckpointRunsStreamAsThePaperDoes) {
  ASSERT_EQ(BenchmarkNames().size(), 14u);
  for (const std::string& name : BenchmarkNames()) {
    BenchmarkReconstructOptions o;
    o.benchmark = name;
    o.checkpoint = "r3.safetensors";
    const ReconstructRunOptions run = ResolveBenchmarkReconstruction(o, "sequence", "out");
    const StreamOptions& s = run.stream;
    // "When computation permits, we fuse all references" (method): top_k 0 = every reference.
    EXPECT_EQ(s.aggregation.top_k, 0) << name;
    EXPECT_EQ(s.aggregation.weights, FusionWeights::kSoftmaxConfidence) << name;
    EXPECT_EQ(s.keyframes.novelty_threshold, 0.98) << name;
    EXPECT_EQ(s.keyframes.max_keyframes, 100) << name;
    if (IsSinglePass(name)) {
      // Long sequences and DL3DV: "a single pass without reset".
      EXPECT_EQ(run.preset, "paper-single-pass") << name;
      EXPECT_FALSE(s.gate.enabled) << name;
      EXPECT_FALSE(s.segment.reset_on_loss_of_track) << name;
      EXPECT_EQ(s.segment.max_segment_frames, 0) << name;
    } else {
      // "We use N_cal = 3, tau_out = 0.15, and N_rej = 3 in our experiments."
      EXPECT_EQ(run.preset, "paper") << name;
      EXPECT_TRUE(s.gate.enabled) << name;
      EXPECT_EQ(s.gate.calibration_frames, 3) << name;
      EXPECT_EQ(s.gate.threshold_ratio, 0.15) << name;
      EXPECT_EQ(s.gate.max_consecutive_rejections, 3) << name;
    }
    // An explicit preset and overrides still win.
    o.preset = "official-local";
    o.overrides = {"stream.aggregation.top_k=10"};
    const ReconstructRunOptions asked = ResolveBenchmarkReconstruction(o, "sequence", "out");
    EXPECT_EQ(asked.preset, "official-local");
    EXPECT_EQ(asked.stream.aggregation.top_k, 10);
  }
}

TEST(PaperProtocol, BenchmarkDefaults) {
  // Video depth: "under per-sequence median scale alignment".
  for (const std::string& name : DepthBenchmarkNames())
    EXPECT_EQ(DepthBenchmarkPreset(name).depth.align, DepthAlignment::kMedian) << name;
  // Point maps: "uniform keyframe sampling (strides 200 and 100)" for 7-Scenes and NRGBD.
  EXPECT_EQ(PointmapBenchmarkPreset("sevenscenes_pointmap").kf_every, 200);
  EXPECT_EQ(PointmapBenchmarkPreset("nrgbd_pointmap").kf_every, 100);
  // DL3DV: "a random subset of 25 scenes", Sim(3) ATE.
  const PoseBenchmarkOptions dl3dv = PoseBenchmarkPreset("dl3dv_pose");
  EXPECT_EQ(dl3dv.sample_sequences, 25);
  EXPECT_EQ(dl3dv.metrics.align, AlignmentMode::kSim3);
  // Robustness: N_c / N_n / 10 trials as stated, and a clean prefix that covers the gate's calibration.
  const RobustnessBenchmarkOptions eth3d = RobustnessBenchmarkPreset("eth3d_robustness");
  EXPECT_EQ(eth3d.num_clean, 14);
  EXPECT_EQ(eth3d.num_distractors, (std::vector<int>{5, 14, 30}));
  EXPECT_EQ(eth3d.trials, 10);
  const RobustnessBenchmarkOptions robustnerf = RobustnessBenchmarkPreset("robustnerf_robustness");
  EXPECT_EQ(robustnerf.num_clean, 30);
  EXPECT_EQ(robustnerf.num_distractors, (std::vector<int>{10, 30, 50}));
  EXPECT_EQ(robustnerf.trials, 10);
  const int calibrated = GateCalibrationStreamFrames(StreamPreset("paper").gate);
  EXPECT_EQ(calibrated, 4);
  EXPECT_EQ(eth3d.calibration_prefix, calibrated);
  EXPECT_EQ(robustnerf.calibration_prefix, calibrated);
}

TEST(PaperProtocol, Cut3rConfigsChangeOnlyTheirProtocolField) {
  for (const std::string& name : DepthBenchmarkNames()) {
    DepthBenchmarkOptions cut3r = DepthBenchmarkPreset(name);
    LoadOptionsFile(cut3r, kConfigs + "cut3r/" + name + ".yaml");
    EXPECT_EQ(cut3r.depth.align, DepthAlignment::kScale) << name;  // CUT3R run.sh: --align scale
    cut3r.depth.align = DepthAlignment::kMedian;
    DepthBenchmarkOptions paper = DepthBenchmarkPreset(name);
    EXPECT_EQ(ToYaml(cut3r), ToYaml(paper)) << name;
  }
  PointmapBenchmarkOptions nrgbd = PointmapBenchmarkPreset("nrgbd_pointmap");
  LoadOptionsFile(nrgbd, kConfigs + "cut3r/nrgbd_pointmap.yaml");
  EXPECT_EQ(nrgbd.kf_every, 500);  // CUT3R launch.py: NRGBD(kf_every=500)
  nrgbd.kf_every = 100;
  PointmapBenchmarkOptions paper = PointmapBenchmarkPreset("nrgbd_pointmap");
  EXPECT_EQ(ToYaml(nrgbd), ToYaml(paper));
}

TEST(PaperTables, ResultsPathsAndLayouts) {
  const std::string json = R"({"ate": 0.5, "lengths": [{"acc": 1.0}, {"acc": 3.0, "evaluated": false}],
                                "settings": [{"ate": 0.2, "sr": 1}, {"ate": 0.4, "sr": 0}], "missing": null})";
  EXPECT_DOUBLE_EQ(ResultsValue(json, "ate").value, 0.5);
  EXPECT_DOUBLE_EQ(ResultsValue(json, "lengths/1/acc").value, 3.0);
  EXPECT_DOUBLE_EQ(ResultsValue(json, "settings/*/ate").value, 0.3);
  EXPECT_DOUBLE_EQ(ResultsValue(json, "settings/*/sr").value, 0.5);
  EXPECT_FALSE(ResultsValue(json, "lengths/2/acc").present);
  EXPECT_FALSE(ResultsValue(json, "lengths/*/evaluated").present);  // not numbers
  EXPECT_FALSE(ResultsValue(json, "missing").present);
  EXPECT_FALSE(ResultsValue("not json", "ate").present);
  // Every table has one published value per column and row, and names only real benchmarks.
  for (const std::string& name : PaperTableNames()) {
    const PaperTable t = PaperTableByName(name);
    ASSERT_FALSE(t.rows.empty()) << name;
    for (const PaperTableRow& row : t.rows) {
      EXPECT_EQ(row.paper.size(), t.columns.size()) << name << " " << row.name;
      if (!row.paper_full.empty()) {
        EXPECT_EQ(row.paper_full.size(), t.columns.size()) << name;
      }
    }
    for (const PaperTableColumn& c : t.columns) {
      if (!c.benchmark.empty()) {
        EXPECT_FALSE(PaperTableDatasetFolder(c.benchmark).empty()) << name;
      }
    }
  }
  const PaperTable aggregation = PaperTableByName("aggregation-ablation");
  EXPECT_EQ(aggregation.rows.size(), 5u);
  // Only the + PGO row scores the refined trajectory, on each of its three benchmarks.
  for (std::size_t r = 0; r + 1 < aggregation.rows.size(); ++r) EXPECT_TRUE(aggregation.rows[r].benchmark_sets.empty());
  EXPECT_EQ(aggregation.rows.back().benchmark_sets,
            (std::vector<std::string>{"tum_dynamics_pose:prediction_source=trajectory_refined",
                                      "sintel_pose:prediction_source=trajectory_refined",
                                      "scannet_pose:prediction_source=trajectory_refined"}));
  EXPECT_EQ(PaperTableByName("threshold-ablation").rows.size(), 4u);
}

}  // namespace
}  // namespace rrr
