// tests/eval/pair_evaluation_test: `rrr eval-pairs`' library on the tiny parity R^3 network and
// seeded synthetic scenes -- pair counts, the identity baseline recomputed independently from the
// scenes' ground-truth poses, determinism per seed, the rrr_input_size default and option errors.
#include <gtest/gtest.h>

#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "data_loaders/synthetic_scene.h"
#include "eval/pair_evaluation.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

std::string ParityCase(const std::string& rel) { return std::string(RRR_TEST_DATA_DIR) + "/parity/" + rel; }

PairEvaluationOptions TinyOptions() {
  PairEvaluationOptions o;
  o.checkpoint = ParityCase("r3_tiny_a/weights.safetensors");
  o.model_config = ParityCase("r3_tiny_a/model.json");
  o.synthetic_seed = 1000;
  o.sequences = 2;
  o.clips_per_sequence = 2;
  o.views = 4;
  o.stride = 3;
  o.image_width = 56;
  o.image_height = 42;
  return o;
}

// What TinyOptions' pairs should have, from the scenes' poses: 2 scenes, clips of 4 views at
// stride 3 starting at 0 and 14 (24 frames, span 10), causal pairs in evaluation order. A reversed
// clip's view v is frame start + 3 (3 - v).
struct PairTruth {
  double identity_rot_err_deg;  // the angle of the ground-truth rotation
  double centre_distance;       // the true translation length
};
std::vector<PairTruth> PairTruthFromPoses(bool reversed) {
  std::vector<PairTruth> truth;
  for (int k = 0; k < 2; ++k) {
    SyntheticSceneOptions scene;
    scene.seed = 1000 + k;
    scene.width = 56;
    scene.height = 42;
    scene.frames = 24;
    const SyntheticScene s(scene);
    auto frame = [reversed](int start, int view) { return start + 3 * (reversed ? 3 - view : view); };
    for (int start : {0, 14}) {
      for (int j = 1; j < 4; ++j) {
        for (int i = 0; i < j; ++i) {
          const Rigid3 a = s.Pose(frame(start, i)), b = s.Pose(frame(start, j));
          const Eigen::Matrix3d rel = b.rotation().transpose() * a.rotation();
          truth.push_back({Eigen::AngleAxisd(rel).angle() * 180.0 / M_PI, (b.translation() - a.translation()).norm()});
        }
      }
    }
  }
  return truth;
}

TEST(PairEvaluation, CountsBaselineAndDeterminism) {
  const PairEvaluationResult r = EvaluatePairs(TinyOptions());
  EXPECT_EQ(r.sequences, 2);
  EXPECT_EQ(r.clips, 4);
  EXPECT_EQ(r.accuracy.num_pairs, 4 * (4 * 3 / 2));  // causal pairs i < j of 4 views, 4 clips
  EXPECT_EQ(r.accuracy.num_trans_pairs, r.accuracy.num_pairs);
  for (const PairErrorRecord& p : r.pairs) {
    EXPECT_GE(p.rot_err_deg, 0.0);
    EXPECT_LE(p.rot_err_deg, 180.0);
    EXPECT_GT(p.rot_conf, 0.0);  // softplus
  }
  // Identity baseline from the ground truth directly.
  const std::vector<PairTruth> truth = PairTruthFromPoses(false);
  ASSERT_EQ(truth.size(), r.pairs.size());
  std::vector<double> identity;
  for (size_t k = 0; k < truth.size(); ++k) {
    EXPECT_NEAR(r.pairs[k].identity_rot_err_deg, truth[k].identity_rot_err_deg, 1e-6);
    identity.push_back(truth[k].identity_rot_err_deg);
  }
  EXPECT_NEAR(r.accuracy.median_identity_rot_err_deg, Median(identity), 1e-6);
  // The constant-length baseline from the true camera-centre distances, clip by clip (6 pairs each).
  for (size_t clip = 0; clip < truth.size() / 6; ++clip) {
    std::vector<double> distances;
    for (size_t k = 0; k < 6; ++k) distances.push_back(truth[6 * clip + k].centre_distance);
    const std::vector<double> expected = ClipLengthFactors(std::vector<double>(6, 1.0), distances);
    for (size_t k = 0; k < 6; ++k) {
      EXPECT_NEAR(r.pairs[6 * clip + k].constant_length_factor, expected[k], 1e-9);
      EXPECT_GE(r.pairs[6 * clip + k].trans_length_factor, 1.0);
    }
  }
  EXPECT_GE(r.accuracy.median_trans_length_factor, 1.0);

  const PairEvaluationResult again = EvaluatePairs(TinyOptions());
  ASSERT_EQ(again.pairs.size(), r.pairs.size());
  for (size_t k = 0; k < r.pairs.size(); ++k) EXPECT_DOUBLE_EQ(again.pairs[k].rot_err_deg, r.pairs[k].rot_err_deg);

  const std::string json = PairEvaluationJson(r);
  for (const char* key :
       {"median_rot_err_deg", "median_trans_dir_err_deg", "auc30", "spearman_rot_conf_err",
        "median_identity_rot_err_deg", "num_pairs", "median_trans_length_factor", "median_constant_length_factor"}) {
    EXPECT_NE(json.find(std::string("\"") + key + "\""), std::string::npos) << key;
  }
}

// Reversed clips hold the same frames last first: edge i -> j of a reversed clip joins frames
// start + 3 (3 - i) and start + 3 (3 - j), so the identity errors come in another order with the
// same median, and the network, fed the frames in another order, predicts other edges.
TEST(PairEvaluation, ReverseEvaluatesTheSameFramesBackwards) {
  const PairEvaluationResult forward = EvaluatePairs(TinyOptions());
  PairEvaluationOptions o = TinyOptions();
  o.reverse = true;
  const PairEvaluationResult reversed = EvaluatePairs(o);
  EXPECT_TRUE(reversed.reversed);
  EXPECT_FALSE(forward.reversed);
  EXPECT_NE(PairEvaluationJson(reversed).find("\"reversed\": true"), std::string::npos);
  ASSERT_EQ(reversed.pairs.size(), forward.pairs.size());
  const std::vector<PairTruth> truth = PairTruthFromPoses(true);
  ASSERT_EQ(truth.size(), reversed.pairs.size());
  for (size_t k = 0; k < truth.size(); ++k) {
    EXPECT_NEAR(reversed.pairs[k].identity_rot_err_deg, truth[k].identity_rot_err_deg, 1e-6);
  }
  EXPECT_NEAR(reversed.accuracy.median_identity_rot_err_deg, forward.accuracy.median_identity_rot_err_deg, 1e-9);
  double largest_change = 0.0;
  for (size_t k = 0; k < forward.pairs.size(); ++k) {
    largest_change = std::max(largest_change, std::abs(reversed.pairs[k].rot_err_deg - forward.pairs[k].rot_err_deg));
  }
  EXPECT_GT(largest_change, 1e-3);
}

TEST(PairEvaluation, OptionErrorsNameTheOption) {
  PairEvaluationOptions o = TinyOptions();
  o.views = 1;
  try {
    EvaluatePairs(o);
    FAIL() << "views = 1 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "views");
  }
  o = TinyOptions();
  o.image_width = 50;
  EXPECT_THROW(EvaluatePairs(o), InputError);
  o = TinyOptions();
  o.synthetic_seed = -1;  // and no dataset
  EXPECT_THROW(EvaluatePairs(o), InputError);
  o = TinyOptions();
  o.views = 30;  // synthetic scenes are rendered long enough for any clip
  o.stride = 1;
  EXPECT_EQ(EvaluatePairs(o).accuracy.num_pairs, 4 * (30 * 29 / 2));
}

}  // namespace
}  // namespace rrr
