// Tests of the point-map benchmark runner (eval/benchmark_pointmap): native-format 7-Scenes and
// NRGBD fixtures, predictions in the per-frame layout (depth/NNNNNN.npy + camera/NNNNNN.npz).
// Ideal predictions (the GT's own depth, pose and intrinsics) score Acc = Comp = 0 and NC = 1;
// a prediction scaled by 2 in a rigidly moved world is aligned away by the median shift / scale;
// the shift / scale of a known ×4 prediction are the analytic ones; predictions at half the GT
// resolution are matched against the resized GT and cropped to exactly 224 x 224 points per view;
// the keyframe rules (stride, NRGBD's min(kf_every, N / 2)) pick the documented frames; the
// written pred.ply / gt.ply reproduce each scene's numbers through EvaluatePointmapFiles (the
// function behind `rrr eval-pointmap`); bad predictions are InputErrors naming the file.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "data_loaders/readers/reader_util.h"
#include "data_loaders/registry.h"
#include "eval/benchmark_pointmap.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/npy.h"
#include "rrr/io/npz.h"
#include "tests/common/temp_dir.h"
#include "tests/eval/benchmark_test_fixtures.h"

namespace rrr {
namespace {

using namespace testing;  // NOLINT: the fixture writers

void WriteView(const std::string& dir, std::size_t index, const cv::Mat& depth, const Rigid3& world_from_cam,
               const PinholeIntrinsics& k) {
  CreateDirectories(dir + "/depth");
  CreateDirectories(dir + "/camera");
  const cv::Mat d = depth.clone();
  WriteNpy(dir + "/depth/" + ZeroPad(static_cast<long long>(index), 6) + ".npy",
           MakeNpyFloat32({d.rows, d.cols}, d.ptr<float>()));
  const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> m = world_from_cam.Matrix();
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> km = k.Matrix();
  std::map<std::string, NpyArray> arrays;
  arrays["pose"] = MakeNpyFloat64({4, 4}, m.data());
  arrays["intrinsics"] = MakeNpyFloat64({3, 3}, km.data());
  WriteNpz(dir + "/camera/" + ZeroPad(static_cast<long long>(index), 6) + ".npz", arrays);
}

SequencePtr OpenKeyframes(const std::string& benchmark, const std::string& root, const std::string& seq,
                          const PointmapBenchmarkOptions& o) {
  DatasetOptions d;
  d.name = o.dataset;
  d.root = root;
  d.params = o.dataset_params;
  return PointmapBenchmarkFrames(OpenDataset(d)->OpenSequence(seq), o);
}

// Predictions made from the GT keyframes: depth x depth_scale, translations x depth_scale, world
// moved by `world`; optionally resized to (width, height) first (nearest, intrinsics about centres).
void WritePredictionsFromGt(const SequencePtr& keyframes, const std::string& dir, double depth_scale,
                            const Rigid3& world, int width = 0, int height = 0) {
  for (std::size_t i = 0; i < keyframes->size(); ++i) {
    const Frame f = keyframes->LoadFrame(i);
    cv::Mat depth = f.depth * depth_scale;
    PinholeIntrinsics k = f.intrinsics;
    if (width > 0) {
      const double sx = static_cast<double>(width) / f.depth.cols, sy = static_cast<double>(height) / f.depth.rows;
      cv::resize(f.depth, depth, cv::Size(width, height), 0, 0, cv::INTER_NEAREST);
      depth *= depth_scale;
      k = {k.fx * sx, k.fy * sy, (k.cx + 0.5) * sx - 0.5, (k.cy + 0.5) * sy - 0.5};
    }
    const Rigid3 scaled(f.world_from_cam.rotation(), depth_scale * f.world_from_cam.translation());
    WriteView(dir, i, depth, world * scaled, k);
  }
}

TEST(PointmapBenchmark, KeyframeRules) {
  TempDir tmp;
  WriteSevenScenesSequence(tmp.Sub("7s"), "chess", 3, 9, 16, 12);
  PointmapBenchmarkOptions o = PointmapBenchmarkPreset("sevenscenes_pointmap");
  o.kf_every = 4;
  SequencePtr k = OpenKeyframes("s", tmp.Sub("7s"), "chess/seq-03", o);
  ASSERT_EQ(k->size(), 3u);  // 0, 4, 8
  EXPECT_EQ(k->record(2).name, "frame-000008");
  o.max_frames = 2;
  EXPECT_EQ(OpenKeyframes("s", tmp.Sub("7s"), "chess/seq-03", o)->size(), 2u);
  // NRGBD: min(kf_every, N / 2): 9 frames, kf_every 500 -> stride 4 -> 0, 4, 8.
  WriteNrgbdScene(tmp.Sub("nr/kitchen"), 9, 16, 12);
  const PointmapBenchmarkOptions n = PointmapBenchmarkPreset("nrgbd_pointmap");
  k = OpenKeyframes("n", tmp.Sub("nr"), "kitchen", n);
  ASSERT_EQ(k->size(), 3u);
  EXPECT_EQ(k->record(1).name, "img4");
  EXPECT_THROW(PointmapBenchmarkPreset("dtu_pointmap"), InputError);
}

TEST(PointmapBenchmark, IdealAndSimilarityMovedPredictionsScoreIdeal) {
  TempDir tmp;
  WriteSevenScenesSequence(tmp.Sub("data"), "chess", 1, 5, 64, 48);
  WriteSevenScenesSequence(tmp.Sub("data"), "fire", 2, 5, 64, 48);
  PointmapBenchmarkOptions o = PointmapBenchmarkPreset("sevenscenes_pointmap");
  o.kf_every = 2;  // 0, 2, 4
  o.crop_size = 32;
  const SequencePtr chess = OpenKeyframes("s", tmp.Sub("data"), "chess/seq-01", o);
  const SequencePtr fire = OpenKeyframes("s", tmp.Sub("data"), "fire/seq-02", o);
  WritePredictionsFromGt(chess, tmp.Sub("pred/chess/seq-01"), 1.0, Rigid3());
  const Rigid3 world(Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix(),
                     Eigen::Vector3d(3, -1, 2));
  WritePredictionsFromGt(fire, tmp.Sub("pred/fire/seq-02"), 2.0, world);
  const PointmapBenchmarkResult r = RunPointmapBenchmark("sevenscenes_pointmap", o, tmp.Sub("data"), tmp.Sub("pred"));
  ASSERT_EQ(r.scenes.size(), 2u);
  const PointmapSceneResult& ideal = r.scenes[0];
  EXPECT_EQ(ideal.name, "chess/seq-01");
  EXPECT_EQ(ideal.frames, 3u);
  EXPECT_EQ(ideal.metrics.num_pred, 3u * 32 * 32);
  EXPECT_NEAR(ideal.metrics.acc, 0.0, 1e-12);
  EXPECT_NEAR(ideal.metrics.comp, 0.0, 1e-12);
  // Open3D's normals (FastEigen3x3, as the reference) carry ~1e-9 of noise on nearly flat patches.
  EXPECT_NEAR(ideal.metrics.nc, 1.0, 1e-8);
  EXPECT_NEAR(ideal.metrics.nc_med, 1.0, 1e-8);
  const PointmapSceneResult& moved = r.scenes[1];
  EXPECT_NEAR(moved.pred_scale / moved.gt_scale, 2.0, 1e-12);
  EXPECT_NEAR(moved.pred_shift_z / moved.gt_shift_z, 2.0, 1e-12);
  EXPECT_LT(moved.metrics.acc, 1e-9);
  EXPECT_LT(moved.metrics.comp, 1e-9);
  EXPECT_NEAR(moved.metrics.nc, 1.0, 1e-8);
  EXPECT_NEAR(r.mean.acc, (ideal.metrics.acc + moved.metrics.acc) / 2, 1e-18);
  // The written clouds reproduce the numbers through eval-pointmap's function.
  WritePointmapBenchmarkResult(r, tmp.Sub("out"));
  const PointmapMetrics again = EvaluatePointmapFiles(tmp.Sub("out/fire/seq-02/pred.ply"),
                                                      tmp.Sub("out/fire/seq-02/gt.ply"), PointmapEvalOptions{});
  EXPECT_NEAR(again.acc, moved.metrics.acc, 1e-9 * moved.metrics.acc + 1e-15);
  EXPECT_NEAR(again.comp_med, moved.metrics.comp_med, 1e-9 * moved.metrics.comp_med + 1e-15);
  EXPECT_NEAR(again.nc, moved.metrics.nc, 1e-8);  // 30-NN ties on a pixel grid: ~1e-9
  const nlohmann::json j = nlohmann::json::parse(ReadFileToString(tmp.Sub("out/results.json")));
  EXPECT_EQ(j["scenes"].size(), 2u);
  EXPECT_EQ(j["acc"].get<double>(), r.mean.acc);
  EXPECT_NE(ReadFileToString(tmp.Sub("out/results.md"))
                .find("| chess/seq-01 | 3 | 0.000 | 0.000 | 0.000 | 0.000 | 1.000 | 1.000 | n/a | n/a |"),
            std::string::npos)
      << ReadFileToString(tmp.Sub("out/results.md"));
}

TEST(PointmapBenchmark, KnownScaleGivesAnalyticShiftAndScale) {
  TempDir tmp;
  WriteNrgbdScene(tmp.Sub("data/kitchen"), 4, 40, 30);
  PointmapBenchmarkOptions o = PointmapBenchmarkPreset("nrgbd_pointmap");  // stride min(500, 2) = 2: 0, 2
  o.crop_size = 0;
  o.metrics.icp = false;
  const SequencePtr k = OpenKeyframes("n", tmp.Sub("data"), "kitchen", o);
  ASSERT_EQ(k->size(), 2u);
  WritePredictionsFromGt(k, tmp.Sub("pred/kitchen"), 4.0, Rigid3());  // x4 is exact in float32
  const PointmapBenchmarkResult r = RunPointmapBenchmark("nrgbd_pointmap", o, tmp.Sub("data"), tmp.Sub("pred"));
  ASSERT_EQ(r.scenes.size(), 1u);
  const PointmapSceneResult& s = r.scenes[0];
  // GT shift = the lower median of the GT z over both views, computed here independently.
  std::vector<double> z;
  const Rigid3 cam0_from_world = k->LoadFrame(0).world_from_cam.Inverse();
  for (std::size_t i = 0; i < 2; ++i) {
    const Frame f = k->LoadFrame(i);
    for (int v = 0; v < f.depth.rows; ++v) {
      for (int u = 0; u < f.depth.cols; ++u) {
        const double d = f.depth.at<float>(v, u);
        const Eigen::Vector3d p((u - f.intrinsics.cx) / f.intrinsics.fx * d,
                                (v - f.intrinsics.cy) / f.intrinsics.fy * d, d);
        z.push_back((cam0_from_world * f.world_from_cam * p).z());
      }
    }
  }
  std::sort(z.begin(), z.end());
  EXPECT_EQ(z.size(), 2u * 40 * 30);
  EXPECT_NEAR(s.gt_shift_z, z[(z.size() - 1) / 2], 1e-12);
  EXPECT_NEAR(s.pred_shift_z, 4 * s.gt_shift_z, 1e-12);
  EXPECT_NEAR(s.pred_scale, 4 * s.gt_scale, 1e-12);
  EXPECT_LT(s.metrics.acc, 1e-9);
  EXPECT_EQ(s.metrics.num_gt, 2u * 40 * 30);
}

TEST(PointmapBenchmark, HalfResolutionPredictionsAndTheDefault224Crop) {
  TempDir tmp;
  WriteSevenScenesSequence(tmp.Sub("data"), "heads", 1, 3, 640, 480);
  PointmapBenchmarkOptions o = PointmapBenchmarkPreset("sevenscenes_pointmap");
  o.kf_every = 2;  // 0, 2
  const SequencePtr k = OpenKeyframes("s", tmp.Sub("data"), "heads/seq-01", o);
  WritePredictionsFromGt(k, tmp.Sub("pred/heads/seq-01"), 1.0, Rigid3(), 320, 240);
  const PointmapBenchmarkResult r = RunPointmapBenchmark("sevenscenes_pointmap", o, tmp.Sub("data"), tmp.Sub("pred"));
  ASSERT_EQ(r.scenes.size(), 1u);
  EXPECT_EQ(r.scenes[0].metrics.num_pred, 2u * 224 * 224);
  EXPECT_NEAR(r.scenes[0].metrics.acc, 0.0, 1e-12);
  EXPECT_NEAR(r.scenes[0].metrics.comp, 0.0, 1e-12);
  // Another aspect ratio, a missing view, a crop larger than the view: errors naming the file.
  WriteView(tmp.Sub("pred/heads/seq-01"), 1, cv::Mat(200, 320, CV_32FC1, cv::Scalar(1.0f)), Rigid3(),
            {100, 100, 160, 100});
  try {
    RunPointmapBenchmark("s", o, tmp.Sub("data"), tmp.Sub("pred"));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("000001.npy"), std::string::npos) << e.what();
  }
  std::filesystem::remove(tmp.Sub("pred/heads/seq-01/camera/000001.npz"));
  EXPECT_THROW(RunPointmapBenchmark("s", o, tmp.Sub("data"), tmp.Sub("pred")), InputError);
  WritePredictionsFromGt(k, tmp.Sub("pred/heads/seq-01"), 1.0, Rigid3(), 160, 120);
  try {
    RunPointmapBenchmark("s", o, tmp.Sub("data"), tmp.Sub("pred"));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("crop"), std::string::npos) << e.what();
  }
}

TEST(PointmapBenchmark, ConfigFilesHoldThePresets) {
  for (const std::string& name : PointmapBenchmarkNames()) {
    PointmapBenchmarkOptions preset = PointmapBenchmarkPreset(name);
    PointmapBenchmarkOptions loaded;
    LoadOptionsFile(loaded, std::string(RRR_TEST_DATA_DIR) + "/../../configs/eval/" + name + ".yaml");
    EXPECT_EQ(ToYaml(loaded), ToYaml(preset)) << name;
  }
}

}  // namespace
}  // namespace rrr
