// tests/cli/train_cli_test: `rrr train`, `rrr export`, `rrr eval-pairs` and `rrr demo` through the
// real program -- a config error named before training, a short synthetic run leaving its export,
// the evaluation reading the input size from that export, and the bundled checkpoint beating the
// identity and chaining baselines on the README's demo.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "rrr/core/file_util.h"
#include "rrr/io/safetensors.h"
#include "rrr/model/tensor_io.h"
#include "run_command.h"
#include "tiny_train_config.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;
using testing::RunRrr;
using testing::TempDir;

// A 3-step run of the tiny model on two small synthetic scenes.
std::string WriteTinyConfig(const fs::path& dir, const std::string& extra = "") {
  return testing::WriteTinyTrainConfig(dir, 3, 2, extra);
}

TEST(CliTrain, AnUnknownKeyFailsBeforeTrainingNamingIt) {
  TempDir dir("rrr_cli_train_bad");
  const std::string config = WriteTinyConfig(dir.path(), "optimizer_typo: 1\n");
  const auto r = RunRrr("train --config '" + config + "' --out '" + (dir.path() / "run").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("optimizer_typo"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "run" / "metrics.jsonl"));
}

TEST(CliTrain, ShortRunExportsAndEvalPairsReadsItsInputSize) {
  TempDir dir("rrr_cli_train");
  const std::string config = WriteTinyConfig(dir.path());
  const fs::path run = dir.path() / "run";
  const auto r = RunRrr("train --config '" + config + "' --out '" + run.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("trained steps 0..3 of 3"), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(run / "final.safetensors"));
  EXPECT_TRUE(fs::exists(run / "checkpoints" / "ckpt_00000003.pt"));

  const auto exported = RunRrr("export --checkpoint '" + (run / "checkpoints" / "ckpt_00000002.pt").string() +
                               "' --out '" + (dir.path() / "step2.safetensors").string() + "' --dtype f16");
  ASSERT_EQ(exported.exit_code, 0) << exported.err;

  const auto pairs = RunRrr("eval-pairs --checkpoint '" + (run / "final.safetensors").string() +
                            "' --synthetic-seed 1000 --sequences 1 --clips 1 --views 3 --stride 2 --json");
  ASSERT_EQ(pairs.exit_code, 0) << pairs.err;
  const nlohmann::json j = nlohmann::json::parse(pairs.out);
  EXPECT_EQ(j.at("num_pairs").get<int>(), 3);
  EXPECT_EQ(j.at("image_size").get<std::string>(), "56x42");  // from the export's rrr_input_size
  for (const char* key : {"median_rot_err_deg", "median_trans_dir_err_deg", "auc30", "spearman_rot_conf_err",
                          "median_identity_rot_err_deg"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  const auto no_data = RunRrr("eval-pairs --checkpoint '" + (run / "final.safetensors").string() + "'");
  EXPECT_EQ(no_data.exit_code, 1);
  EXPECT_NE(no_data.err.find("--synthetic-seed"), std::string::npos) << no_data.err;
}

// The paper's two stages as docs/training.md gives them, at fixture scale: an R^3 model with the
// backbone and head of the DA3 fixture da3_tiny_a starts stage 1 from that fixture's DA3 weights
// (init_report.json lists exactly the R^3-only tensors as initialised and DA3's camera encoder as
// unused; every frozen tensor of the export equals the fixture bit for bit); stage 2 starts from
// stage 1's export (nothing initialised), and its export reconstructs a synthetic sequence.
TEST(CliTrain, StageOneFromDa3WeightsThenStageTwoThenReconstruct) {
  TempDir dir("rrr_cli_stages");
  const std::string fixture = std::string(RRR_TEST_DATA_DIR) + "/parity/da3_tiny_a";
  // The fixture's architecture as an R^3 model: relative camera decoder, no camera encoder.
  nlohmann::json model = nlohmann::json::parse(testing::ReadWholeFile(fixture + "/model.json"));
  model["family"] = "r3";
  model["camera"] = {{"decoder", "relative"}};
  model["weights_prefix"] = "da3.";
  const fs::path model_path = dir.path() / "r3_from_da3_tiny_a.json";
  std::ofstream(model_path) << model.dump(2);
  auto config = [&](int stage, const std::string& init, const std::string& trainable) {
    const fs::path path = dir.path() / ("stage" + std::to_string(stage) + ".yaml");
    std::ofstream(path) << "stage: " << stage << "\nsteps: 2\nseed: 4\n"
                        << "model:\n  config: " << model_path.string() << "\n  init_checkpoint: " << init << "\n"
                        << "  trainable: " << trainable << "\n"
                        << "data:\n  dataset:\n    name: synthetic\n    params: [\"scenes=2\", \"frames=8\", "
                           "\"width=56\", \"height=42\"]\n"
                        << "  clips_per_batch: 1\n  views_min: 3\n  views_max: 3\n  views_max_late: 3\n"
                        << "  image_width: 56\n  image_height: 42\n  cache_views: true\n"
                        << "optimizer:\n  weight_decay: 0.05\n  schedule:\n    kind: constant\n    base_lr: 1.0e-3\n"
                        << "    total_steps: 2\n"
                        << "log:\n  every: 1\n  progress: false\n";
    return path.string();
  };
  // Stage 1 trains the global blocks (5, 7, 9 of this 10-block model) and the absolute camera branch.
  const std::string stage1 = config(1, fixture + "/weights.safetensors",
                                    "['^backbone\\.pretrained\\.blocks\\.(5|7|9)\\.', "
                                    "'^cam_dec\\.(backbone|fc_t|fc_qvec|fc_fov)\\.']");
  const fs::path run1 = dir.path() / "stage1";
  const auto r1 = RunRrr("train --config '" + stage1 + "' --out '" + run1.string() + "'");
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  EXPECT_NE(r1.err.find("14 initialised"), std::string::npos) << r1.err;

  const nlohmann::json init = nlohmann::json::parse(testing::ReadWholeFile(run1 / "init_report.json"));
  std::vector<std::string> initialised = init.at("initialized").get<std::vector<std::string>>();
  std::sort(initialised.begin(), initialised.end());
  std::vector<std::string> r3_only;
  for (const char* module : {"fc_abs_fov.0", "fc_rel_conf", "fc_rel_conf_t", "fc_rel_qvec", "fc_rel_t",
                             "rel_backbone.0", "rel_backbone.2"}) {
    for (const char* what : {"bias", "weight"}) r3_only.push_back(std::string("cam_dec.") + module + "." + what);
  }
  std::sort(r3_only.begin(), r3_only.end());
  EXPECT_EQ(initialised, r3_only);
  const auto unused = init.at("unused").get<std::vector<std::string>>();
  ASSERT_FALSE(unused.empty());
  for (const std::string& key : unused) EXPECT_EQ(key.rfind("model.cam_enc.", 0), 0u) << key;

  // Frozen tensors of the export are the fixture's, bit for bit; the trained ones moved.
  const SafetensorsReader exported((run1 / "final.safetensors").string());
  const SafetensorsReader weights(fixture + "/weights.safetensors");
  const std::regex trained(
      R"(^da3\.(backbone\.pretrained\.blocks\.(5|7|9)\.|cam_dec\.(backbone|fc_t|fc_qvec|fc_fov)\.))");
  int frozen = 0, moved = 0;
  for (const auto& info : exported.tensors()) {
    const SafetensorsTensorInfo* original = weights.Find("model." + info.name.substr(4));
    if (original == nullptr) continue;  // R^3-only
    const torch::Tensor a = LoadTensorF32(exported, info.name), b = LoadTensorF32(weights, original->name);
    if (std::regex_search(info.name, trained)) {
      moved += torch::equal(a, b) ? 0 : 1;
    } else {
      EXPECT_TRUE(torch::equal(a, b)) << info.name << " changed but is frozen";
      ++frozen;
    }
  }
  EXPECT_GT(frozen, 100);
  EXPECT_GT(moved, 10);

  // Stage 2 from stage 1's export: every tensor is in the file.
  const std::string stage2 = config(2, (run1 / "final.safetensors").string(),
                                    "['^backbone\\.pretrained\\.blocks\\.(5|7|9)\\.', "
                                    "'^cam_dec\\.(rel_backbone|fc_rel_|fc_fov\\.)']");
  const fs::path run2 = dir.path() / "stage2";
  const auto r2 = RunRrr("train --config '" + stage2 + "' --out '" + run2.string() + "'");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const nlohmann::json init2 = nlohmann::json::parse(testing::ReadWholeFile(run2 / "init_report.json"));
  EXPECT_TRUE(init2.at("initialized").empty());
  EXPECT_TRUE(init2.at("unused").empty());

  const fs::path frames = dir.path() / "frames";
  ASSERT_EQ(RunRrr("synth --out '" + frames.string() + "' --frames 6 --width 56 --height 42").exit_code, 0);
  const fs::path rec = dir.path() / "rec";
  const auto r3 = RunRrr("reconstruct --input '" + (frames / "color").string() + "' --checkpoint '" +
                         (run2 / "final.safetensors").string() + "' --out '" + rec.string() + "'");
  ASSERT_EQ(r3.exit_code, 0) << r3.err;
  // Without --size the run takes the checkpoint's training size (56x42: long edge 56), not 504.
  EXPECT_NE(testing::ReadWholeFile(rec / "options.yaml").find("\n  size: 56  #"), std::string::npos)
      << testing::ReadWholeFile(rec / "options.yaml");
  EXPECT_NE(r3.err.find("input size: long edge 56 (the checkpoint's training size 56x42)"), std::string::npos)
      << r3.err;
  std::ifstream trajectory(rec / "trajectory.tum");
  int poses = 0;
  for (std::string line; std::getline(trajectory, line);) poses += !line.empty() && line[0] != '#';
  EXPECT_EQ(poses, 6);
}

// `rrr train --dry-run` estimates the peak memory of a tiny CPU run within 25% of what the run then
// measures (the peak resident size in its metrics log).
TEST(CliTrain, DryRunEstimatesThePeakMemoryOfTheRun) {
  TempDir dir("rrr_cli_dry_run");
  const std::string config = WriteTinyConfig(dir.path(), "");
  const std::vector<std::string> sets = {
      "--set data.views_min=4",
      "--set data.views_max=8",
      "--set data.views_max_late=8",
      "--set data.views_per_batch=24",
      "--set data.cache_views=false",
      "--set 'data.dataset.params=[\"scenes=4\", \"frames=16\", \"width=112\", \"height=84\"]'",
      "--set data.image_width=112",
      "--set data.image_height=84"};
  std::string args;
  for (const std::string& s : sets) args += " " + s;
  const auto dry = RunRrr("train --config '" + config + "' --dry-run" + args);
  ASSERT_EQ(dry.exit_code, 0) << dry.err;
  EXPECT_FALSE(fs::exists(dir.path() / "run"));
  const std::size_t at = dry.out.find("  total ");
  ASSERT_NE(at, std::string::npos) << dry.out;
  const double estimated_mb = std::stod(dry.out.substr(at + 8));
  EXPECT_NE(dry.out.find("trainable parameters: "), std::string::npos) << dry.out;
  // The largest micro-batch fills the 24-view budget at the run's shape (3 x 8 or 6 x 4 views: which
  // one is largest depends on the attention kernel).
  const std::regex batch(R"((\d+) clip\(s\) x (\d+) views at 112x84)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dry.out, m, batch)) << dry.out;
  EXPECT_EQ(std::stoi(m[1]) * std::stoi(m[2]), 24) << dry.out;

  const fs::path run = dir.path() / "run";
  const auto r = RunRrr("train --config '" + config + "' --out '" + run.string() + "'" + args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  double peak_mb = 0;
  std::ifstream log(run / "metrics.jsonl");
  for (std::string line; std::getline(log, line);) {
    peak_mb = std::max(peak_mb, nlohmann::json::parse(line).at("rss_mb").get<double>());
  }
  RecordProperty("estimated_mb", std::to_string(estimated_mb));
  RecordProperty("measured_mb", std::to_string(peak_mb));
  EXPECT_NEAR(estimated_mb, peak_mb, 0.25 * peak_mb) << dry.out;
}

// The README's main job: the bundled checkpoint on the default demo sequence (its short-context
// stream preset) must beat both baselines it prints, forwards and played backwards (measured 0.223 m
// against chaining's 0.259 m and identity's 0.803 m; backwards 0.369 m against 0.437 m and 0.803 m;
// docs/streaming.md, "Presets"), and its pair-head lines must be eval-pairs' numbers on the sequence,
// below half the identity predictor's rotation error both ways (measured 0.32 and 0.30).
TEST(CliDemo, BundledCheckpointBeatsBothBaselines) {
  TempDir dir("rrr_cli_demo");
  const auto r = RunRrr("demo --out '" + dir.path().string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const double ate = j.at("ate_rmse").get<double>();
  EXPECT_LT(ate, j.at("identity_ate_rmse").get<double>()) << r.out;
  EXPECT_LT(ate, j.at("chaining_ate_rmse").get<double>()) << r.out;
  EXPECT_GT(j.at("accepted").get<int>(), 50) << r.out;  // of 60 frames
  EXPECT_TRUE(fs::exists(dir.path() / "reconstruction" / "trajectory.tum"));
  EXPECT_TRUE(fs::exists(dir.path() / "sequence" / "trajectory.tum"));

  // The pair-head lines: 4 clips of 8 frames at stride 2 over the 60 frames, the same frames both
  // ways (one identity baseline), and forwards the numbers `rrr eval-pairs` gives on those clips.
  const nlohmann::json& forward = j.at("pairs_forward");
  const nlohmann::json& backward = j.at("pairs_backward");
  EXPECT_EQ(forward.at("num_pairs").get<int>(), 4 * 28) << r.out;
  EXPECT_EQ(backward.at("num_pairs").get<int>(), 4 * 28) << r.out;
  EXPECT_DOUBLE_EQ(forward.at("median_identity_rot_err_deg").get<double>(),
                   backward.at("median_identity_rot_err_deg").get<double>());
  EXPECT_NE(forward.at("median_rot_err_deg").get<double>(), backward.at("median_rot_err_deg").get<double>());
  for (const nlohmann::json* way : {&forward, &backward}) {
    EXPECT_LT(way->at("median_rot_err_deg").get<double>(), 0.5 * way->at("median_identity_rot_err_deg").get<double>())
        << r.out;
  }
  const std::string bundled = std::string(RRR_TEST_DATA_DIR) + "/../../models/r3_tiny_synthetic.safetensors";
  const auto pairs = RunRrr("eval-pairs --checkpoint '" + bundled +
                            "' --synthetic-seed 1000 --synthetic-frames 60 --sequences 1 --clips 4 --json");
  ASSERT_EQ(pairs.exit_code, 0) << pairs.err;
  const nlohmann::json p = nlohmann::json::parse(pairs.out);
  EXPECT_DOUBLE_EQ(p.at("median_rot_err_deg").get<double>(), forward.at("median_rot_err_deg").get<double>());
  EXPECT_DOUBLE_EQ(p.at("median_trans_dir_err_deg").get<double>(),
                   forward.at("median_trans_dir_err_deg").get<double>());

  // `--reverse` renders the sequence played backwards. Its clips (starts 0, 15, 30, 45 of 60 frames)
  // are the forward run's reversed clips, so its forward pairs are the forward run's backward ones.
  TempDir reversed_dir("rrr_cli_demo_reversed");
  const auto rev = RunRrr("demo --reverse --out '" + reversed_dir.path().string() + "' --json");
  ASSERT_EQ(rev.exit_code, 0) << rev.err;
  const nlohmann::json jr = nlohmann::json::parse(rev.out);
  EXPECT_TRUE(jr.at("reversed").get<bool>());
  EXPECT_LT(jr.at("ate_rmse").get<double>(), jr.at("identity_ate_rmse").get<double>()) << rev.out;
  EXPECT_LT(jr.at("ate_rmse").get<double>(), jr.at("chaining_ate_rmse").get<double>()) << rev.out;
  EXPECT_NEAR(jr.at("identity_ate_rmse").get<double>(), j.at("identity_ate_rmse").get<double>(), 1e-12);
  EXPECT_DOUBLE_EQ(jr.at("pairs_forward").at("median_rot_err_deg").get<double>(),
                   backward.at("median_rot_err_deg").get<double>());
  EXPECT_DOUBLE_EQ(jr.at("pairs_backward").at("median_rot_err_deg").get<double>(),
                   forward.at("median_rot_err_deg").get<double>());
}

// `rrr demo --metric-depth` with a forced reset scores each segment alone: the segments of
// keyframes.json, both anchored, each with the Sim(3) and SE(3) numbers `rrr eval-traj` gives on
// that segment's lines of trajectory.tum (its frame ids turned into the ground truth's 10 fps).
TEST(CliDemo, MetricDepthScoresEachSegmentAlone) {
  TempDir dir("rrr_cli_demo_segments");
  const auto r = RunRrr("demo --frames 40 --metric-depth --set stream.segment.max_segment_frames=20 --out '" +
                        dir.path().string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("units").get<std::string>(), "metres") << r.out;
  const nlohmann::json& segments = j.at("segments");
  ASSERT_EQ(segments.size(), 2u) << r.out;
  const fs::path reconstruction = dir.path() / "reconstruction";
  std::vector<std::string> lines;
  {
    std::ifstream tum(reconstruction / "trajectory.tum");
    for (std::string line; std::getline(tum, line);) {
      if (!line.empty() && line[0] != '#') lines.push_back(line);
    }
  }
  ASSERT_EQ(lines.size(), 40u);
  int64_t next_first = 0;
  for (const nlohmann::json& s : segments) {
    const int64_t first = s.at("first_frame").get<int64_t>(), last = s.at("last_frame").get<int64_t>();
    EXPECT_EQ(first, next_first) << r.out;  // the segments cover the frames in order
    next_first = last + 1;
    EXPECT_EQ(s.at("units").get<std::string>(), "metres") << r.out;
    EXPECT_EQ(s.at("poses").get<int64_t>(), last - first + 1) << r.out;
    // Sim(3) has the SE(3) fit's freedoms and a scale: its error cannot be larger.
    EXPECT_LE(s.at("sim3_ate_rmse").get<double>(), s.at("se3_ate_rmse").get<double>() + 1e-12) << r.out;
    const fs::path part = dir.path() / ("segment" + std::to_string(s.at("segment").get<int>()) + ".tum");
    {
      std::ofstream out(part);
      for (int64_t f = first; f <= last; ++f) {
        const std::string& line = lines[static_cast<std::size_t>(f)];
        const std::size_t space = line.find(' ');
        ASSERT_EQ(std::stoll(line.substr(0, space)), f);
        out << std::to_string(0.1 * static_cast<double>(f)) << line.substr(space) << "\n";
      }
    }
    for (const std::string align : {"sim3", "se3"}) {
      const auto e = RunRrr("eval-traj --est '" + part.string() + "' --gt '" +
                            (dir.path() / "sequence" / "trajectory.tum").string() + "' --align " + align + " --json");
      ASSERT_EQ(e.exit_code, 0) << e.err;
      const nlohmann::json m = nlohmann::json::parse(e.out);
      const double ate = s.at(align + "_ate_rmse").get<double>();
      EXPECT_NEAR(m.at("ate_rmse").get<double>(), ate, 1e-6 * ate) << align << " " << e.out << r.out;
      if (align == "sim3") {
        EXPECT_NEAR(m.at("scale").get<double>(), s.at("sim3_scale").get<double>(), 1e-6) << e.out << r.out;
      }
    }
  }
  EXPECT_EQ(next_first, 40);
}

// Issue 25's target with sensor-like depth: the rendered depth maps as --metric-depth, the rendered
// camera's intrinsics (as an RGB-D camera's calibration) and every edge aligned to the depth maps
// (--align-edges), across a reset at frame 20: each segment's Sim(3) scale within 5 % of 1 and its
// SE(3) ATE (no scale fitted) within 1.2x its Sim(3) ATE. Measured: scales 1.0035 and 1.0001, ratios
// 1.16 and 1.00, ATE 2.3 mm. Anchoring alone leaves this model's segments at 0.84-1.53
// (docs/streaming.md, "Metric scale").
TEST(CliDemo, AlignedEdgesPutBothSegmentsInMetres) {
  TempDir dir("rrr_cli_demo_aligned");
  const auto r = RunRrr("demo --frames 40 --metric-depth --align-edges --known-intrinsics "
                        "--set stream.segment.max_segment_frames=20 --out '" + dir.path().string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const nlohmann::json& segments = j.at("segments");
  ASSERT_EQ(segments.size(), 2u) << r.out;
  for (const nlohmann::json& s : segments) {
    EXPECT_NEAR(s.at("sim3_scale").get<double>(), 1.0, 0.05) << r.out;
    EXPECT_LE(s.at("se3_ate_rmse").get<double>(), 1.2 * s.at("sim3_ate_rmse").get<double>()) << r.out;
  }
  EXPECT_LT(j.at("ate_rmse").get<double>(), 0.5 * j.at("chaining_ate_rmse").get<double>()) << r.out;
  // keyframes.json says, frame by frame, how many edges the alignment replaced.
  const nlohmann::json kf =
      nlohmann::json::parse(ReadFileToString((dir.path() / "reconstruction" / "keyframes.json").string()));
  int frames = 0, aligned = 0;
  for (const auto& e : kf.at("events")) {
    if (e.at("type") != "frame") continue;
    ++frames;
    ASSERT_TRUE(e.contains("aligned_edges")) << e.dump();
    aligned += e.at("aligned_edges").get<int>() > 0;
  }
  EXPECT_EQ(frames, 40);
  EXPECT_GE(aligned, 35) << "frames whose edges were aligned";

  const auto bad = RunRrr("demo --frames 5 --align-edges --out '" + (dir.path() / "bad").string() + "'");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--metric-depth"), std::string::npos) << bad.err;
}

// The bundled checkpoint reads image motion on held-out scenes, forwards and played backwards: the
// issue's targets on the 8-view protocol (rotation at most half the identity predictor's,
// translation direction below 30 deg, rotation confidence ranking its errors with Spearman below
// -0.3). Measured on seed 1000: 0.25 / 0.25, 20.5 / 19.2 deg, -0.70 / -0.77 (forwards / backwards).
TEST(CliDemo, BundledCheckpointReadsImageMotionBothWays) {
  const std::string bundled = std::string(RRR_TEST_DATA_DIR) + "/../../models/r3_tiny_synthetic.safetensors";
  for (const std::string way : {"", " --reverse"}) {
    const auto r = RunRrr("eval-pairs --checkpoint '" + bundled + "' --synthetic-seed 1000 --json" + way);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_LE(j.at("median_rot_err_deg").get<double>(), 0.5 * j.at("median_identity_rot_err_deg").get<double>())
        << way << r.out;
    EXPECT_LT(j.at("median_trans_dir_err_deg").get<double>(), 30.0) << way << r.out;
    EXPECT_LT(j.at("spearman_rot_conf_err").get<double>(), -0.3) << way << r.out;
  }
}

}  // namespace
}  // namespace rrr
