// Tests of the evaluation-dataset readers (data_loaders/eval_readers/): each writes a tiny
// fixture in the dataset's native format with known depth, intrinsics and poses, reads it through
// the registry and checks the values after the documented conversions. Plus the real TUM
// ground-truth sample read as a TUM sequence.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "data_loaders/registry.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/io/colmap_model.h"
#include "rrr/io/text_format.h"
#include "rrr/io/trajectory_io.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {

constexpr int kW = 8, kH = 6;

Rigid3 TestPose(int i) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.1 * (i + 1), Eigen::Vector3d(0.2, 1.0, -0.3).normalized()));
  return Rigid3(q.toRotationMatrix(), Eigen::Vector3d(0.5 * i, -0.25 * i, 1.0 + 0.1 * i));
}

cv::Mat TestRgb(int i) { return cv::Mat(kH, kW, CV_8UC3, cv::Scalar(10 * i, 100, 200)); }

// A uint16 depth image of `value`, with pixel (0, 0) = `corner`.
cv::Mat Uint16Depth(uint16_t value, uint16_t corner = 0, int w = kW, int h = kH) {
  cv::Mat d(h, w, CV_16UC1, cv::Scalar(value));
  d.at<uint16_t>(0, 0) = corner;
  return d;
}

void WriteText(const std::string& path, const std::string& text) {
  CreateDirectories(std::filesystem::path(path).parent_path().string());
  WriteFileAtomic(path, text);
}

std::string MatrixText(const Eigen::Matrix4d& m) {
  std::string s;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) s += FormatDouble(m(r, c)) + (c < 3 ? " " : "\n");
  }
  return s;
}

void ExpectPose(const Rigid3& got, const Rigid3& want, double tol = 1e-9) {
  EXPECT_LT((got.Matrix() - want.Matrix()).cwiseAbs().maxCoeff(), tol) << got.Matrix() << "\nvs\n" << want.Matrix();
}

SequencePtr OpenOnly(const std::string& name, const std::string& root, std::vector<std::string> params = {},
                     const std::string& split = "test") {
  DatasetOptions o;
  o.name = name;
  o.root = root;
  o.split = split;
  o.params = std::move(params);
  const DatasetPtr d = OpenDataset(o);
  const auto seqs = d->ListSequences();
  EXPECT_EQ(seqs.size(), 1u);
  return d->OpenSequence(seqs.at(0));
}

// ---- TUM RGB-D and Bonn --------------------------------------------------------------------

void WriteTumSequence(const std::string& dir, int frames) {
  std::string rgb = "# color images\n# timestamp filename\n", depth = "# depth\n", gt = "# ground truth\n";
  for (int i = 0; i < frames; ++i) {
    const double t = 100.0 + i / 30.0;
    const std::string stamp = FormatDouble(t), dstamp = FormatDouble(t + 0.005);
    rgb += stamp + " rgb/" + stamp + ".png\n";
    depth += dstamp + " depth/" + dstamp + ".png\n";
    WriteRgbImage(dir + "/rgb/" + stamp + ".png", TestRgb(i));
    WriteSingleChannelImage(dir + "/depth/" + dstamp + ".png", Uint16Depth(static_cast<uint16_t>(5000 + 500 * i)));
    Trajectory one;
    one.Append(t + 0.001, TestPose(i));
    std::string line = FormatTumTrajectory(one);
    gt += line.substr(line.find('\n', line.find('#')) + 1);  // drop the writer's header line
  }
  // An rgb frame long after the ground truth ends: dropped by the association.
  rgb += "200.0 rgb/200.png\n";
  WriteText(dir + "/rgb.txt", rgb);
  WriteText(dir + "/depth.txt", depth);
  WriteText(dir + "/groundtruth.txt", gt);
}

TEST(EvalReaders, TumRgbdAssociationUnitsIntrinsicsAndSubset) {
  testing::TempDir root;
  WriteTumSequence(root.Sub("rgbd_dataset_freiburg1_xyz"), 7);
  const SequencePtr all = OpenOnly("tum_rgbd", root.path().string(), {"stride=1", "max_frames=0"});
  ASSERT_EQ(all->size(), 7u);  // the 200.0 frame has no ground truth
  const Frame f = all->LoadFrame(2);
  EXPECT_FLOAT_EQ(f.depth.at<float>(1, 1), 6000.0f / 5000.0f);
  EXPECT_EQ(f.depth.at<float>(0, 0), 0.0f);
  EXPECT_EQ(f.valid_mask.at<uint8_t>(0, 0), 0);
  EXPECT_DOUBLE_EQ(f.intrinsics.fx, 517.3);  // freiburg1
  EXPECT_DOUBLE_EQ(f.intrinsics.cy, 255.3);
  ExpectPose(f.world_from_cam, TestPose(2));
  EXPECT_EQ(f.image.at<cv::Vec3b>(0, 0), cv::Vec3b(20, 100, 200));  // RGB order
  EXPECT_TRUE(f.metric && f.dynamic);
  // Default: the peers' subset, every 3rd frame.
  const SequencePtr subset = OpenOnly("tum_rgbd", root.path().string());
  ASSERT_EQ(subset->size(), 3u);
  ExpectPose(subset->record(1).world_from_cam, TestPose(3));
  EXPECT_FLOAT_EQ(subset->LoadFrame(2).depth.at<float>(2, 2), 8000.0f / 5000.0f);
}

TEST(EvalReaders, BonnDefaultSubsetIsFrames30To139) {
  testing::TempDir root;
  WriteTumSequence(root.Sub("rgbd_bonn_balloon2"), 33);
  const SequencePtr seq = OpenOnly("bonn", root.path().string());
  ASSERT_EQ(seq->size(), 3u);  // frames 30, 31, 32
  ExpectPose(seq->record(0).world_from_cam, TestPose(30));
  const Frame f = seq->LoadFrame(1);
  EXPECT_FLOAT_EQ(f.depth.at<float>(3, 3), (5000.0f + 500 * 31) / 5000.0f);
  EXPECT_DOUBLE_EQ(f.intrinsics.fx, 542.822841);
}

TEST(EvalReaders, RealTumGroundTruthAsSequence) {
  // The real fr1/xyz ground truth, paired with synthetic rgb/depth lists at its own timestamps.
  testing::TempDir root;
  const std::string dir = root.Sub("rgbd_dataset_freiburg1_xyz");
  CreateDirectories(dir);
  std::filesystem::copy_file(std::string(RRR_TEST_DATA_DIR) + "/samples/tum_rgbd/freiburg1_xyz-groundtruth.txt",
                             dir + "/groundtruth.txt");
  const Trajectory gt = ReadTumTrajectory(dir + "/groundtruth.txt");
  ASSERT_GT(gt.size(), 100u);
  std::string rgb, depth;
  for (int i = 0; i < 10; ++i) {
    const std::string stamp = FormatDouble(gt.timestamps[10 * i] + 0.004);
    rgb += stamp + " rgb/" + stamp + ".png\n";
    depth += stamp + " depth/" + stamp + ".png\n";
  }
  WriteText(dir + "/rgb.txt", rgb);
  WriteText(dir + "/depth.txt", depth);
  const SequencePtr seq = OpenOnly("tum_rgbd", root.path().string(), {"stride=1", "max_frames=0"});
  ASSERT_EQ(seq->size(), 10u);
  for (int i = 0; i < 10; ++i) ExpectPose(seq->record(i).world_from_cam, gt.world_from_cam[10 * i], 1e-12);
  // First fr1/xyz pose (groundtruth.txt line 4): 1305031098.6659 1.3563 0.6305 1.6380 qx..qw.
  EXPECT_NEAR(seq->record(0).timestamp, 1305031098.6659 + 0.004, 1e-6);
  EXPECT_NEAR((seq->record(0).world_from_cam.translation() - Eigen::Vector3d(1.3563, 0.6305, 1.6380)).norm(), 0, 1e-12);
  const Eigen::Quaterniond q = seq->record(0).world_from_cam.quaternion();
  EXPECT_NEAR(std::abs(q.coeffs().dot(Eigen::Vector4d(0.6132, 0.5962, -0.3311, -0.3986).normalized())), 1.0, 1e-12);
}

// ---- Sintel --------------------------------------------------------------------------------

TEST(EvalReaders, SintelDepthCameraAndEvalSet) {
  testing::TempDir root;
  for (const std::string seq : {"alley_2", "not_an_eval_seq"}) {
    for (int i = 1; i <= 2; ++i) {
      const std::string stem = "frame_" + ZeroPad(i, 4);
      WriteRgbImage(root.Sub("final/" + seq + "/" + stem + ".png"), TestRgb(i));
      CreateDirectories(root.Sub("depth/" + seq));
      CreateDirectories(root.Sub("camdata_left/" + seq));
      WriteSintelDepth(root.Sub("depth/" + seq + "/" + stem + ".dpt"), cv::Mat(kH, kW, CV_32FC1, cv::Scalar(3.5f * i)));
      SintelCamera cam;
      cam.K << 1120.0, 0, 511.5, 0, 1121.0, 217.5, 0, 0, 1;
      cam.cam_from_world = TestPose(i).Inverse();
      WriteSintelCamera(root.Sub("camdata_left/" + seq + "/" + stem + ".cam"), cam);
    }
  }
  const SequencePtr seq = OpenOnly("sintel", root.path().string());  // only alley_2 by default
  EXPECT_EQ(seq->name(), "alley_2");
  ASSERT_EQ(seq->size(), 2u);
  const Frame f = seq->LoadFrame(1);
  EXPECT_FLOAT_EQ(f.depth.at<float>(2, 3), 7.0f);
  ExpectPose(f.world_from_cam, TestPose(2));  // w2c inverted
  EXPECT_DOUBLE_EQ(f.intrinsics.fy, 1121.0);
  EXPECT_DOUBLE_EQ(f.intrinsics.cx, 511.5);
  EXPECT_FALSE(f.metric);
  DatasetOptions o;
  o.name = "sintel";
  o.root = root.path().string();
  o.params = {"set=all"};
  EXPECT_EQ(OpenDataset(o)->ListSequences().size(), 2u);
  o.params = {"pass=albedo"};
  EXPECT_THROW(OpenDataset(o), InputError);
}

// ---- KITTI depth ---------------------------------------------------------------------------

TEST(EvalReaders, KittiDepthGatheredLayout) {
  testing::TempDir root;
  const std::string seq = "2011_09_26_drive_0002_sync_02";
  for (int i = 0; i < 2; ++i) {
    const std::string name = ZeroPad(5 + i, 10) + ".png";
    WriteRgbImage(root.Sub("image_gathered/" + seq + "/" + name), TestRgb(i));
    WriteSingleChannelImage(root.Sub("groundtruth_depth_gathered/" + seq + "/" + name), Uint16Depth(640 + 256 * i));
  }
  const SequencePtr s = OpenOnly("kitti_depth", root.path().string());
  ASSERT_EQ(s->size(), 2u);
  const Frame f = s->LoadFrame(1);
  EXPECT_FLOAT_EQ(f.depth.at<float>(1, 1), 3.5f);  // (640 + 256) / 256
  EXPECT_EQ(f.depth.at<float>(0, 0), 0.0f);        // no LiDAR return
  EXPECT_FALSE(f.has_pose);
  EXPECT_FALSE(f.has_intrinsics);
  EXPECT_EQ(f.name, "0000000006");
}

// ---- ScanNet test --------------------------------------------------------------------------

TEST(EvalReaders, ScanNetTestStride3Subset) {
  testing::TempDir root;
  const std::string scene = root.Sub("scans_test/scene0707_00");
  Eigen::Matrix4d k = Eigen::Matrix4d::Identity();
  k(0, 0) = 577.6;
  k(1, 1) = 578.7;
  k(0, 2) = 318.9;
  k(1, 2) = 242.7;
  WriteText(scene + "/intrinsic/intrinsic_depth.txt", MatrixText(k));
  for (int i = 0; i < 8; ++i) {
    WriteRgbImage(scene + "/color/" + std::to_string(i) + ".jpg", TestRgb(i));
    WriteSingleChannelImage(scene + "/depth/" + std::to_string(i) + ".png", Uint16Depth(1000 + 100 * i));
    WriteText(scene + "/pose/" + std::to_string(i) + ".txt", MatrixText(TestPose(i).Matrix()));
  }
  const SequencePtr s = OpenOnly("scannet_test", root.path().string());
  ASSERT_EQ(s->size(), 3u);  // frames 0, 3, 6
  ExpectPose(s->record(1).world_from_cam, TestPose(3), 1e-12);
  const Frame f = s->LoadFrame(2);
  EXPECT_FLOAT_EQ(f.depth.at<float>(2, 2), 1.6f);  // 1600 mm
  ExpectPose(f.world_from_cam, TestPose(6), 1e-12);
  EXPECT_DOUBLE_EQ(f.intrinsics.fx, 577.6);
}

// ---- 7-Scenes ------------------------------------------------------------------------------

TEST(EvalReaders, SevenScenesSplitUnitsInvalidCodesAndRange) {
  testing::TempDir root;
  WriteText(root.Sub("chess/TestSplit.txt"), "sequence3\n");
  WriteText(root.Sub("chess/TrainSplit.txt"), "sequence1\n");
  for (const std::string seq : {"seq-01", "seq-03"}) {
    for (int i = 0; i < 2; ++i) {
      const std::string stem = root.Sub("chess/" + seq + "/frame-" + ZeroPad(i, 6));
      WriteRgbImage(stem + ".color.png", TestRgb(i));
      cv::Mat d = Uint16Depth(1500 + 10 * i, 65535);
      d.at<uint16_t>(0, 1) = 12000;  // 12 m: beyond the 10 m cut
      WriteSingleChannelImage(stem + ".depth.proj.png", d);
      WriteSingleChannelImage(stem + ".depth.png", Uint16Depth(900));
      WriteText(stem + ".pose.txt", MatrixText(TestPose(i).Matrix()));
    }
  }
  const SequencePtr s = OpenOnly("7scenes", root.path().string());
  EXPECT_EQ(s->name(), "chess/seq-03");
  ASSERT_EQ(s->size(), 2u);
  const Frame f = s->LoadFrame(1);
  EXPECT_FLOAT_EQ(f.depth.at<float>(3, 3), 1.51f);
  EXPECT_EQ(f.depth.at<float>(0, 0), 0.0f);  // 65535 invalid
  EXPECT_EQ(f.depth.at<float>(0, 1), 0.0f);  // > 10 m dropped
  EXPECT_DOUBLE_EQ(f.intrinsics.fx, 525.0);
  ExpectPose(f.world_from_cam, TestPose(1), 1e-12);
  const SequencePtr raw = OpenOnly("7scenes", root.path().string(), {"depth=raw"}, "train");
  EXPECT_EQ(raw->name(), "chess/seq-01");
  const Frame r = raw->LoadFrame(0);
  EXPECT_FLOAT_EQ(r.depth.at<float>(1, 1), 0.9f);
  EXPECT_DOUBLE_EQ(r.intrinsics.fx, 585.0);
}

// ---- NRGBD ---------------------------------------------------------------------------------

TEST(EvalReaders, NrgbdOpenGlPosesNanBlocksAndDepth) {
  testing::TempDir root;
  const std::string dir = root.Sub("breakfast_room");
  std::string poses;
  for (int i = 0; i < 3; ++i) {
    WriteRgbImage(dir + "/images/img" + std::to_string(i) + ".png", TestRgb(i));
    cv::Mat d = Uint16Depth(2000 + 100 * i);
    d.at<uint16_t>(0, 1) = 11000;
    WriteSingleChannelImage(dir + "/depth/depth" + std::to_string(i) + ".png", d);
    // Stored: c2w with OpenGL axes = OpenCV c2w * diag(1, -1, -1, 1).
    Eigen::Matrix4d gl = TestPose(i).Matrix();
    gl.col(1) = -gl.col(1);
    gl.col(2) = -gl.col(2);
    poses += i == 1 ? "nan nan nan nan\nnan nan nan nan\nnan nan nan nan\nnan nan nan nan\n" : MatrixText(gl);
  }
  WriteText(dir + "/poses.txt", poses);
  const SequencePtr s = OpenOnly("nrgbd", root.path().string());
  ASSERT_EQ(s->size(), 2u);  // img1 has no ground truth
  EXPECT_EQ(s->record(1).name, "img2");
  const Frame f = s->LoadFrame(1);
  ExpectPose(f.world_from_cam, TestPose(2), 1e-12);
  EXPECT_FLOAT_EQ(f.depth.at<float>(2, 2), 2.2f);
  EXPECT_EQ(f.depth.at<float>(0, 1), 0.0f);  // > 10 m
  EXPECT_DOUBLE_EQ(f.intrinsics.fx, 554.2562584220408);
  // A pose count that does not match the images is reported.
  WriteText(dir + "/poses.txt", MatrixText(Eigen::Matrix4d::Identity()));
  DatasetOptions o;
  o.name = "nrgbd";
  o.root = root.path().string();
  EXPECT_THROW(OpenDataset(o)->OpenSequence("breakfast_room"), InputError);
}

// ---- COLMAP-based: ETH3D, RobustNeRF; and DL3DV-Benchmark ---------------------------------

ColmapModel TwoImageModel(const std::string& model, std::vector<double> params, const std::string& prefix) {
  ColmapModel m;
  ColmapCamera cam;
  cam.camera_id = 1;
  cam.model = model;
  cam.width = kW;
  cam.height = kH;
  cam.params = std::move(params);
  m.cameras[1] = cam;
  for (int i = 0; i < 2; ++i) {
    ColmapImage image;
    image.image_id = 10 + i;
    image.camera_id = 1;
    image.name = prefix + "DSC_000" + std::to_string(i) + ".JPG";
    image.SetCamFromWorld(TestPose(i).Inverse());
    m.images[image.image_id] = image;
  }
  return m;
}

TEST(EvalReaders, Eth3dRawFloatDepthAndColmapText) {
  testing::TempDir root;
  const std::string scene = root.Sub("courtyard");
  // THIN_PRISM_FISHEYE: fx fy cx cy k1 k2 p1 p2 k3 k4 sx1 sy1.
  WriteColmapModelText(
      scene + "/dslr_calibration_jpg",
      TwoImageModel("THIN_PRISM_FISHEYE", {3400, 3410, 3.5, 2.5, 0.1, 0, 0, 0, 0, 0, 0, 0}, "dslr_images/"));
  for (int i = 0; i < 2; ++i) {
    const std::string name = "dslr_images/DSC_000" + std::to_string(i) + ".JPG";
    WriteRgbImage(scene + "/images/" + name, TestRgb(i));  // a real JPEG
    std::vector<float> depth(kW * kH, 4.0f + i);
    depth[0] = INFINITY;
    WriteText(scene + "/ground_truth_depth/" + name,
              std::string(reinterpret_cast<const char*>(depth.data()), depth.size() * 4));
  }
  const SequencePtr s = OpenOnly("eth3d", root.path().string());
  ASSERT_EQ(s->size(), 2u);
  const Frame f = s->LoadFrame(1);
  EXPECT_FLOAT_EQ(f.depth.at<float>(2, 2), 5.0f);
  EXPECT_EQ(f.depth.at<float>(0, 0), 0.0f);  // inf = invalid
  ExpectPose(f.world_from_cam, TestPose(1), 1e-9);
  EXPECT_DOUBLE_EQ(f.intrinsics.fx, 3400);
  EXPECT_DOUBLE_EQ(f.intrinsics.cx, 3.0);  // COLMAP pixel-centre convention: 3.5 - 0.5
  EXPECT_EQ(f.name, "DSC_0001");
  // A depth file of the wrong size is reported, naming the file.
  WriteFileAtomic(scene + "/ground_truth_depth/dslr_images/DSC_0000.JPG", std::string(12, '\0'));
  EXPECT_THROW(s->LoadFrame(0), InputError);
}

TEST(EvalReaders, RobustNerfColmapBinaryDownscaledImagesAndDistractors) {
  testing::TempDir root;
  const std::string scene = root.Sub("statue");
  ColmapModel m = TwoImageModel("PINHOLE", {200, 210, 8.5, 6.5}, "");
  m.cameras[1].width = 2 * kW;
  m.cameras[1].height = 2 * kH;
  m.images[11].name = "1clutter0001.png";
  m.images[10].name = "0clean0000.png";
  WriteColmapModelBinary(scene + "/sparse/0", m);
  WriteRgbImage(scene + "/images_2/0clean0000.png", TestRgb(0));
  WriteRgbImage(scene + "/images_2/1clutter0001.png", TestRgb(1));
  const SequencePtr s = OpenOnly("robustnerf", root.path().string(), {"downscale=2"});
  ASSERT_EQ(s->size(), 2u);
  EXPECT_FALSE(s->record(0).distractor);
  EXPECT_TRUE(s->record(1).distractor);
  const Frame f = s->LoadFrame(1);
  EXPECT_EQ(f.image.cols, kW);
  EXPECT_DOUBLE_EQ(f.intrinsics.fx, 100.0);
  EXPECT_DOUBLE_EQ(f.intrinsics.cy, 6.5 / 2 - 0.5);
  ExpectPose(f.world_from_cam, TestPose(1), 1e-9);
  EXPECT_TRUE(f.distractor);
  EXPECT_TRUE(f.depth.empty());
}

TEST(EvalReaders, Dl3dvBenchmarkTransformsJson) {
  testing::TempDir root;
  const std::string scene = root.Sub("0a1b2c");
  nlohmann::json j;
  j["fl_x"] = 400.0;
  j["fl_y"] = 404.0;
  j["cx"] = 16.0;
  j["cy"] = 12.0;
  j["w"] = 2 * kW;
  j["h"] = 2 * kH;
  for (int i : {1, 0}) {  // out of order on purpose
    Eigen::Matrix4d gl = TestPose(i).Matrix();
    gl.col(1) = -gl.col(1);
    gl.col(2) = -gl.col(2);
    nlohmann::json frame;
    frame["file_path"] = "images/frame_0000" + std::to_string(i) + ".png";
    for (int r = 0; r < 4; ++r) frame["transform_matrix"].push_back({gl(r, 0), gl(r, 1), gl(r, 2), gl(r, 3)});
    j["frames"].push_back(frame);
    WriteRgbImage(scene + "/images_2/frame_0000" + std::to_string(i) + ".png", TestRgb(i));
  }
  WriteText(scene + "/transforms.json", j.dump());
  const SequencePtr s = OpenOnly("dl3dv_benchmark", root.path().string(), {"downscale=2"});
  ASSERT_EQ(s->size(), 2u);
  EXPECT_EQ(s->record(0).name, "frame_00000");
  const Frame f = s->LoadFrame(1);
  ExpectPose(f.world_from_cam, TestPose(1), 1e-9);
  EXPECT_DOUBLE_EQ(f.intrinsics.fy, 202.0);
  EXPECT_DOUBLE_EQ(f.intrinsics.cx, 7.5);
  WriteText(scene + "/transforms.json", "{\"fl_x\": 1}");
  EXPECT_THROW(OpenOnly("dl3dv_benchmark", root.path().string()), InputError);
}

}  // namespace
}  // namespace rrr
