// tests/cli/train_cli_test: `rrr train`, `rrr export`, `rrr eval-pairs` and `rrr demo` through the
// real program -- a config error named before training, a short synthetic run leaving its export,
// the evaluation reading the input size from that export, and the bundled checkpoint beating the
// identity and chaining baselines on the README's demo.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "run_command.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;
using testing::RunRrr;
using testing::TempDir;

const std::string kSourceDir = fs::path(RRR_TEST_DATA_DIR).parent_path().parent_path().string();

// A 3-step run of the tiny model on two small synthetic scenes.
std::string WriteTinyConfig(const fs::path& dir, const std::string& extra = "") {
  const fs::path path = dir / "train.yaml";
  std::ofstream(path) << "stage: 2\nsteps: 3\nseed: 1\n"
                      << "model:\n  config: " << kSourceDir << "/configs/model/r3_tiny.yaml\n"
                      << "  trainable: ['^backbone\\.', '^head\\.', '^cam_dec\\.']\n"
                      << "data:\n  dataset:\n    name: synthetic\n    params: [\"scenes=2\", \"frames=10\", "
                         "\"width=56\", \"height=42\"]\n"
                      << "  clips_per_batch: 1\n  views_min: 3\n  views_max: 3\n  views_max_late: 3\n"
                      << "  image_width: 56\n  image_height: 42\n  cache_views: true\n"
                      << "optimizer:\n  schedule:\n    kind: constant\n    base_lr: 1.0e-3\n    total_steps: 3\n"
                      << "checkpoint:\n  every: 2\n"
                      << "log:\n  every: 1\n  progress: false\n"
                      << extra;
  return path.string();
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

// The README's main job: the bundled checkpoint on the default demo sequence must beat both
// baselines it prints (measured 0.521 m against chaining's 0.733 m and identity's 0.803 m; on
// seeds 1001, 1003 and 1004 chaining wins, docs/training.md).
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
}

// The bundled checkpoint's pairwise accuracy on held-out scenes: the two learning targets it meets
// (translation direction below 30 deg, rotation confidence ranking its errors, Spearman below -0.3;
// measured 28.3 deg and -0.501 on seed 1000). Its rotation error (11.7 deg vs identity 23.2) does
// not meet the third (a third of identity's).
TEST(CliDemo, BundledCheckpointLearntTranslationDirectionsAndConfidences) {
  const std::string bundled = std::string(RRR_TEST_DATA_DIR) + "/../../models/r3_tiny_synthetic.safetensors";
  const auto r = RunRrr("eval-pairs --checkpoint '" + bundled + "' --synthetic-seed 1000 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_LT(j.at("median_trans_dir_err_deg").get<double>(), 30.0) << r.out;
  EXPECT_LT(j.at("spearman_rot_conf_err").get<double>(), -0.3) << r.out;
  EXPECT_LT(j.at("median_rot_err_deg").get<double>(), j.at("median_identity_rot_err_deg").get<double>()) << r.out;
}

}  // namespace
}  // namespace rrr
