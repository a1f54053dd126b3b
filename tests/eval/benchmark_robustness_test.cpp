// Tests of the robustness benchmark runner (eval/benchmark_robustness) on a tiny native-format
// ETH3D fixture (three scenes, COLMAP text models): the planned streams are deterministic per
// seed, take distractors from the other scenes only and keep the calibration prefix clean; a
// decisions file that rejects all but one distractor and accepts all but one clean frame scores
// the hand count SR 1/2, CleanAccept 4/5, BFS 0.65.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

#include "eval/benchmark_robustness.h"
#include "rrr/core/error.h"
#include "rrr/io/colmap_model.h"
#include "tests/common/temp_dir.h"
#include "tests/eval/benchmark_test_fixtures.h"

namespace rrr {
namespace {
using namespace testing;  // NOLINT: the fixture writers

// ETH3D: <scene>/dslr_calibration_jpg/{cameras,images,points3D}.txt, images/dslr_images/*.JPG,
// ground_truth_depth/dslr_images/*.JPG (raw float32).
void WriteEth3dScene(const std::string& scene, int images) {
  ColmapModel m;
  ColmapCamera cam;
  cam.camera_id = 1;
  cam.model = "PINHOLE";
  cam.width = kW;
  cam.height = kH;
  cam.params = {10, 10, 4, 3};
  m.cameras[1] = cam;
  for (int i = 0; i < images; ++i) {
    ColmapImage image;
    image.image_id = 1 + i;
    image.camera_id = 1;
    image.name = "dslr_images/DSC_" + ZeroPad(i, 4) + ".JPG";
    image.SetCamFromWorld(GtPose(i).Inverse());
    m.images[image.image_id] = image;
    WriteRgbImage(scene + "/images/" + image.name, Rgb());
    std::vector<float> depth(kW * kH, 2.0f);
    WriteText(scene + "/ground_truth_depth/" + image.name,
              std::string(reinterpret_cast<const char*>(depth.data()), depth.size() * 4));
  }
  WriteColmapModelText(scene + "/dslr_calibration_jpg", m);
}

RobustnessBenchmarkOptions SmallOptions() {
  RobustnessBenchmarkOptions o = RobustnessBenchmarkPreset("eth3d_robustness");
  o.num_clean = 5;
  o.num_distractors = {2};
  o.trials = 3;
  return o;
}

TEST(RobustnessBenchmark, StreamsAreSeededFromOtherScenesWithCleanPrefix) {
  TempDir tmp;
  for (const std::string s : {"courtyard", "delivery_area", "facade"}) WriteEth3dScene(tmp.Sub("data/" + s), 6);
  const RobustnessBenchmarkOptions o = SmallOptions();
  const auto a = PlanRobustnessStreams(o, tmp.Sub("data"));
  const auto b = PlanRobustnessStreams(o, tmp.Sub("data"));
  ASSERT_EQ(a.size(), 9u);  // 3 scenes x 1 setting x 3 trials
  bool trials_differ = false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].frames.size(), 7u);
    EXPECT_EQ(a[k].seed, static_cast<uint64_t>(a[k].trial));
    int distractors = 0;
    for (std::size_t i = 0; i < a[k].frames.size(); ++i) {
      const PlannedFrame& f = a[k].frames[i];
      EXPECT_EQ(f.image, b[k].frames[i].image);  // deterministic
      if (i < 3) EXPECT_FALSE(f.is_distractor);
      if (f.is_distractor) {
        ++distractors;
        EXPECT_NE(f.scene, a[k].scene);
      } else {
        EXPECT_EQ(f.scene, a[k].scene);
      }
    }
    EXPECT_EQ(distractors, 2);
    if (k % 3 != 0) {
      for (std::size_t i = 0; i < 7; ++i) trials_differ |= a[k].frames[i].image != a[k - 1].frames[i].image;
    }
  }
  EXPECT_TRUE(trials_differ);
  WriteRobustnessStreams(a, tmp.Sub("out"));
  const std::string text = ReadFileToString(tmp.Sub("out/streams/courtyard/n2/trial_1.txt"));
  EXPECT_NE(text.find("clean\t" + a[1].frames[0].image + "\n"), std::string::npos);
}

TEST(RobustnessBenchmark, HandCountedDecisions) {
  TempDir tmp;
  for (const std::string s : {"courtyard", "delivery_area", "facade"}) WriteEth3dScene(tmp.Sub("data/" + s), 6);
  const RobustnessBenchmarkOptions o = SmallOptions();
  for (const PlannedStream& s : PlanRobustnessStreams(o, tmp.Sub("data"))) {
    // Accept the first distractor (a miss) and reject the last clean frame (a false alarm).
    std::string text = "# decisions\n";
    bool first_distractor = true;
    int clean_left = 5;
    for (const PlannedFrame& f : s.frames) {
      bool accept;
      if (f.is_distractor) {
        accept = first_distractor;
        first_distractor = false;
      } else {
        accept = --clean_left > 0;
      }
      text += accept ? "accept\n" : "0\n";
    }
    WriteText(tmp.Sub("pred/" + s.RelativeDir() + "/decisions.txt"), text);
  }
  const RobustnessBenchmarkResult r = RunRobustnessBenchmark("eth3d_robustness", o, tmp.Sub("data"), tmp.Sub("pred"));
  ASSERT_EQ(r.settings.size(), 1u);
  ASSERT_EQ(r.settings[0].scenes.size(), 3u);
  for (const FilteringScore& f : r.settings[0].per_scene) {
    EXPECT_DOUBLE_EQ(f.success_rate, 0.5);
    EXPECT_DOUBLE_EQ(f.clean_accept, 0.8);
    EXPECT_DOUBLE_EQ(f.bfs, 0.65);
    EXPECT_EQ(f.num_distractors, 6);  // 3 trials x 2
  }
  EXPECT_DOUBLE_EQ(r.settings[0].mean.bfs, 0.65);
  WriteRobustnessBenchmarkResult(r, tmp.Sub("out"));
  std::ifstream in(tmp.Sub("out/results.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_DOUBLE_EQ(j["settings"][0]["bfs"].get<double>(), 0.65);
  // One decision too few is an error naming the file.
  WriteText(tmp.Sub("pred/facade/n2/trial_2/decisions.txt"), "1\n1\n1\n");
  EXPECT_THROW(RunRobustnessBenchmark("eth3d_robustness", o, tmp.Sub("data"), tmp.Sub("pred")), InputError);
  WriteText(tmp.Sub("pred/facade/n2/trial_2/decisions.txt"), "maybe\n");
  EXPECT_THROW(ReadDecisions(tmp.Sub("pred/facade/n2/trial_2/decisions.txt")), InputError);
}

TEST(RobustnessBenchmark, ConfigFilesHoldThePresets) {
  for (const std::string& name : RobustnessBenchmarkNames()) {
    RobustnessBenchmarkOptions preset = RobustnessBenchmarkPreset(name);
    RobustnessBenchmarkOptions loaded;
    LoadOptionsFile(loaded, std::string(RRR_TEST_DATA_DIR) + "/../../configs/eval/" + name + ".yaml");
    EXPECT_EQ(ToYaml(loaded), ToYaml(preset)) << name;
  }
}

}  // namespace
}  // namespace rrr
