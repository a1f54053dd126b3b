// The output folder read back by real readers: points.ply through Open3D, trajectory.tum through
// rrr's TUM reader, .npy / .npz through libzip (rrr/io) plus a raw header check, the COLMAP text
// model through a parser of its documented format, keyframes.json / run_stats.jsonl as JSON. First
// on hand-made frames with analytic values, then on whole `rrr reconstruct` runs of the official
// local and strided (fallback_small settings) presets on the parity stream, whose camera/*.npz and
// depth/*.npy must match the recorded runs.
#include "rrr/reconstruct/reconstruct_run.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <open3d/io/PointCloudIO.h>
#include <open3d/geometry/PointCloud.h>

#include "rrr/core/file_util.h"
#include "rrr/geometry/rotation.h"
#include "rrr/io/colmap_model.h"
#include "rrr/io/npy.h"
#include "rrr/io/npz.h"
#include "rrr/io/safetensors.h"
#include "rrr/io/trajectory_io.h"
#include "rrr/reconstruct/reconstruction_writer.h"

namespace rrr {
namespace {
namespace fs = std::filesystem;

const std::string kData = RRR_TEST_DATA_DIR;

fs::path TempDir(const std::string& tag) {
  return fs::temp_directory_path() /
         ("rrr_reconstruct_" + tag + "_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
}

// A frame looking at a fronto-parallel plane at depth 2 + frame, camera moved along x.
ReconstructedFrame PlaneFrame(int64_t id, bool accepted = true) {
  ReconstructedFrame f;
  f.frame = id;
  f.source_index = id;
  f.name = "img" + std::to_string(id) + ".png";
  f.accepted = accepted;
  f.width = 8;
  f.height = 6;
  f.world_from_cam = Rigid3(MatrixFromAxisAngle(Eigen::Vector3d(0, 0.1 * id, 0)), Eigen::Vector3d(0.5 * id, 0, 0));
  f.cam_from_world = f.world_from_cam.Inverse();
  f.intrinsics = {10.0, 11.0, 4.0, 3.0};
  f.depth.assign(48, 2.0f + id);
  f.confidence.resize(48);
  for (int k = 0; k < 48; ++k) f.confidence[k] = 1.0f + k;  // pixel k has confidence 1 + k
  f.color = Image8(8, 6, 3);
  for (size_t k = 0; k < f.color.pixels.size(); ++k) f.color.pixels[k] = static_cast<uint8_t>(k % 256);
  f.keyframe = id == 0;
  f.cache = {0, id};
  return f;
}

// A COLMAP images.txt: image id -> (qw qx qy qz tx ty tz camera name), two lines per image.
struct ColmapTextImage {
  Eigen::Quaterniond q;
  Eigen::Vector3d t;
  int camera;
  std::string name;
};
std::map<int, ColmapTextImage> ParseColmapImages(const std::string& path) {
  std::istringstream in(ReadFileToString(path));
  std::string line;
  std::map<int, ColmapTextImage> images;
  bool expect_points = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '#') continue;
    if (expect_points) {  // POINTS2D line (may be empty)
      expect_points = false;
      continue;
    }
    if (line.empty()) continue;
    std::istringstream f(line);
    int id;
    double qw, qx, qy, qz;
    ColmapTextImage im;
    f >> id >> qw >> qx >> qy >> qz >> im.t.x() >> im.t.y() >> im.t.z() >> im.camera >> im.name;
    EXPECT_FALSE(f.fail()) << line;
    im.q = Eigen::Quaterniond(qw, qx, qy, qz);
    images[id] = im;
    expect_points = true;
  }
  return images;
}

std::vector<std::vector<double>> ParseColmapRows(const std::string& path) {
  std::istringstream in(ReadFileToString(path));
  std::string line, word;
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    std::vector<double> row;
    while (f >> word) row.push_back(word == "PINHOLE" ? -1.0 : std::stod(word));
    rows.push_back(row);
  }
  return rows;
}

TEST(ReconstructOutputs, HandMadeFramesReadBackWithRealReaders) {
  const fs::path dir = TempDir("writer");
  WriterOptions o;
  o.hand_off.point_confidence_quantile = 0.5;
  o.hand_off.point_stride = 1;
  o.progress = false;
  o.stats_every = 1;
  {
    ReconstructionWriter w(dir.string(), o, "mode: stream\n");
    w.Write(PlaneFrame(0));
    w.RecordSkipped({1, "broken.jpg", "cannot be decoded as an image"});
    ReconstructedFrame f2 = PlaneFrame(2, /*accepted=*/false);
    f2.reset = ResetReason::kLossOfTrack;  // the rejection that ends the track
    f2.bridge = {0};
    w.Write(f2);
    ReconstructedFrame f3 = PlaneFrame(3);
    f3.culled = 0;
    f3.evicted = {0};
    w.Write(f3);
    RunStatsSample s;
    s.frames = 3;
    s.device = "cpu";
    w.WriteStats(s);
    const WriterSummary sum = w.Finish({3});
    EXPECT_EQ(sum.frames_written, 2);
    EXPECT_EQ(sum.rejected, 1);
    EXPECT_EQ(sum.skipped, 1);
    EXPECT_EQ(sum.points, 2 * 25);  // confidence >= the 0.5 quantile (sorted[23] = 24): 25 of 48 pixels
  }
  // Output indices are compacted: frames 0 and 3 -> 000000, 000001.
  ASSERT_TRUE(fs::exists(dir / "depth/000001.npy"));
  EXPECT_FALSE(fs::exists(dir / "depth/000002.npy"));
  EXPECT_TRUE(fs::exists(dir / "color/000001.png"));
  EXPECT_TRUE(fs::exists(dir / "depth_vis/000001.png"));
  EXPECT_TRUE(fs::exists(dir / "conf_vis/000001.png"));
  EXPECT_TRUE(fs::exists(dir / "trajectory.png"));
  EXPECT_EQ(ReadFileToString((dir / "options.yaml").string()), "mode: stream\n");

  // npy: raw header, then values.
  const std::string raw = ReadFileToString((dir / "depth/000001.npy").string());
  ASSERT_GT(raw.size(), 10u);
  EXPECT_EQ(raw.substr(0, 6), "\x93NUMPY");
  EXPECT_NE(raw.find("'descr': '<f4'"), std::string::npos);
  EXPECT_NE(raw.find("'shape': (6, 8)"), std::string::npos);
  const NpyArray depth = ReadNpy((dir / "depth/000001.npy").string());
  EXPECT_EQ(depth.ToFloat32(), std::vector<float>(48, 5.0f));
  EXPECT_EQ(ReadNpy((dir / "conf/000000.npy").string()).ToFloat32(), PlaneFrame(0).confidence);

  // npz (libzip): pose = world_from_cam 4x4, intrinsics 3x3.
  const auto cam = ReadNpz((dir / "camera/000001.npz").string());
  ASSERT_EQ(cam.at("pose").shape, (std::vector<int64_t>{4, 4}));
  EXPECT_EQ(cam.at("pose").dtype, "<f4");
  const std::vector<double> pose = cam.at("pose").ToFloat64();
  const Eigen::Matrix4d expected = PlaneFrame(3).world_from_cam.Matrix();
  for (int k = 0; k < 16; ++k) EXPECT_NEAR(pose[k], expected(k / 4, k % 4), 1e-6);
  EXPECT_EQ(cam.at("intrinsics").ToFloat64(), (std::vector<double>{10, 0, 4, 0, 11, 3, 0, 0, 1}));

  // TUM through rrr's reader: c2w, frame id as the timestamp.
  const Trajectory traj = ReadTumTrajectory((dir / "trajectory.tum").string());
  ASSERT_EQ(traj.size(), 2u);
  EXPECT_EQ(traj.timestamps, (std::vector<double>{0, 3}));
  EXPECT_LT((traj.world_from_cam[1].Matrix() - expected).cwiseAbs().maxCoeff(), 1e-12);

  // PLY through Open3D: the analytic unprojection of the kept pixels.
  open3d::geometry::PointCloud cloud;
  ASSERT_TRUE(open3d::io::ReadPointCloud((dir / "points.ply").string(), cloud));
  ASSERT_EQ(cloud.points_.size(), 50u);
  ASSERT_TRUE(cloud.HasColors());
  // The first point: frame 0, pixel 23 (the first with confidence >= 24): u 7, v 2.
  const Eigen::Vector3d p0 = PlaneFrame(0).world_from_cam * (2.0 * Eigen::Vector3d((7 - 4.0) / 10, (2 - 3.0) / 11, 1));
  EXPECT_LT((cloud.points_[0] - p0).norm(), 1e-6);
  EXPECT_NEAR(cloud.colors_[0].x() * 255, 69, 1e-6);  // pixel 23, channel 0: byte 69

  // COLMAP text model: images hold cam_from_world, cameras PINHOLE W H fx fy cx cy.
  const auto images = ParseColmapImages((dir / "colmap/images.txt").string());
  ASSERT_EQ(images.size(), 2u);
  const Rigid3 w2c(images.at(2).q.normalized().toRotationMatrix(), images.at(2).t);
  EXPECT_LT((w2c.Matrix() - PlaneFrame(3).cam_from_world.Matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(images.at(2).name, "000001.png");
  // COLMAP's pixel centres are at +0.5: cx 4 -> 4.5.
  const auto cameras = ParseColmapRows((dir / "colmap/cameras.txt").string());
  ASSERT_EQ(cameras.size(), 2u);
  EXPECT_EQ(cameras[1], (std::vector<double>{2, -1, 8, 6, 10, 11, 4.5, 3.5}));
  // The two frames' planes (depth 2 and 5) disagree: no point has the 3 observations a track needs.
  EXPECT_TRUE(ReadColmapModelText((dir / "colmap").string()).points3D.empty());
  // transforms.json: the c2w pose with the camera's y and z axes negated.
  const nlohmann::json transforms = nlohmann::json::parse(ReadFileToString((dir / "transforms.json").string()));
  ASSERT_EQ(transforms.at("frames").size(), 2u);
  EXPECT_EQ(transforms["frames"][1]["file_path"], "color/000001.png");
  EXPECT_EQ(transforms["frames"][1]["depth_file_path"], "depth/000001.npy");
  EXPECT_EQ(transforms["ply_file_path"], "points.ply");
  EXPECT_DOUBLE_EQ(transforms["frames"][1]["cx"].get<double>(), 4.5);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      const double sign = (c == 1 || c == 2) ? -1.0 : 1.0;
      EXPECT_NEAR(transforms["frames"][1]["transform_matrix"][r][c].get<double>(), sign * expected(r, c), 1e-6);
    }
  }

  // keyframes.json: events and segments.
  std::ifstream kin(dir / "keyframes.json");
  const nlohmann::json kf = nlohmann::json::parse(kin);
  std::vector<std::string> types;
  for (const auto& e : kf["events"]) types.push_back(e["type"]);
  EXPECT_EQ(types, (std::vector<std::string>{"frame", "admission", "skipped", "rejection", "reset", "eviction", "frame",
                                             "eviction"}));
  EXPECT_EQ(kf["events"][4]["reason"], "loss_of_track");
  EXPECT_EQ(kf["events"][7]["reason"], "culled");
  EXPECT_EQ(kf["final_keyframes"], nlohmann::json::array({3}));
  EXPECT_EQ(kf["segments"][0]["frames"], 2);
  std::ifstream sin(dir / "run_stats.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(sin, line));
  EXPECT_EQ(nlohmann::json::parse(line)["device"], "cpu");
  fs::remove_all(dir);
}

TEST(ReconstructOutputs, RunStatsMeansCoverTheFramesSinceThePreviousSample) {
  RunStats stats(2, "cpu");
  EXPECT_FALSE(stats.FrameDone(0.010, {0.001, 0.006, 0.004, 0.002}));
  ASSERT_TRUE(stats.FrameDone(0.030, {0.003, 0.020, 0.010, 0.004}));
  RunStatsSample a = stats.Sample(0, 2);
  EXPECT_EQ(a.frames, 2);
  EXPECT_DOUBLE_EQ(a.latency_ms, 30.0);
  EXPECT_DOUBLE_EQ(a.mean_latency_ms, 20.0);
  EXPECT_DOUBLE_EQ(a.mean_timing.read_s, 0.002);
  EXPECT_DOUBLE_EQ(a.mean_timing.network_s, 0.013);
  EXPECT_DOUBLE_EQ(a.mean_timing.back_end_s, 0.007);
  EXPECT_DOUBLE_EQ(a.mean_timing.write_s, 0.003);
  const nlohmann::json j = nlohmann::json::parse(a.ToJson());
  EXPECT_DOUBLE_EQ(j["mean_network_ms"].get<double>(), 13.0);
  EXPECT_DOUBLE_EQ(j["mean_write_ms"].get<double>(), 3.0);
  // The next window starts empty.
  EXPECT_FALSE(stats.FrameDone(0.050, {0.0, 0.040, 0.010, 0.0}));
  ASSERT_TRUE(stats.FrameDone(0.050, {0.0, 0.040, 0.010, 0.0}));
  RunStatsSample b = stats.Sample(0, 2);
  EXPECT_DOUBLE_EQ(b.mean_latency_ms, 50.0);
  EXPECT_DOUBLE_EQ(b.mean_timing.network_s, 0.040);
  EXPECT_DOUBLE_EQ(b.mean_timing.read_s, 0.0);
}

TEST(ReconstructOutputs, VoxelGridAveragesPoints) {
  const fs::path dir = TempDir("voxel");
  WriterOptions o;
  o.hand_off.point_confidence_quantile = 0.0;
  o.voxel_size = 100.0;  // everything in one voxel (all points have x, y, z in [0, 100))
  o.progress = false;
  o.colmap = false;
  ReconstructedFrame f = PlaneFrame(0);
  f.world_from_cam = Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(10, 10, 0));
  f.cam_from_world = f.world_from_cam.Inverse();
  {
    ReconstructionWriter w(dir.string(), o, "");
    w.Write(f);
    EXPECT_EQ(w.Finish({}).points, 1);
  }
  open3d::geometry::PointCloud cloud;
  ASSERT_TRUE(open3d::io::ReadPointCloud((dir / "points.ply").string(), cloud));
  ASSERT_EQ(cloud.points_.size(), 1u);
  // Mean of the unprojected 4 x 3 grid (stride 2) of pixels u in {0,2,4,6}, v in {0,2,4} at depth 2.
  EXPECT_NEAR(cloud.points_[0].x(), 10 + 2.0 * ((3.0 - 4.0) / 10), 1e-6);
  EXPECT_NEAR(cloud.points_[0].y(), 10 + 2.0 * ((2.0 - 3.0) / 11), 1e-6);
  EXPECT_NEAR(cloud.points_[0].z(), 2.0, 1e-6);
  fs::remove_all(dir);
}

// `rrr reconstruct --preset <preset> --set <overrides>` on the parity stream, read back from disk:
// camera/*.npz poses and depth/*.npy of every frame against the recorded official run `run`.
nlohmann::json CheckWholeRun(const fs::path& dir, const std::string& preset, const std::string& run,
                             const std::vector<std::string>& overrides) {
  ReconstructRunOptions o;
  o.input = kData + "/reconstruct/r3_tiny_a/inputs.safetensors";
  o.input_options.input_key = "stream_images";
  o.checkpoint = kData + "/parity/r3_tiny_a/weights.safetensors";
  o.model_config = kData + "/parity/r3_tiny_a/model.json";
  o.out_dir = dir.string();
  o.preset = preset;
  std::vector<std::string> sets = {"output.progress=false", "output.stats_every=5"};
  sets.insert(sets.end(), overrides.begin(), overrides.end());
  ResolveReconstructOptions(o, sets);
  const ReconstructRunReport report = RunReconstruction(o);
  EXPECT_EQ(report.frames, 10);
  EXPECT_EQ(report.written, 10);

  SafetensorsReader ref(kData + "/reconstruct/r3_tiny_a/streaming_run.safetensors");
  const std::vector<float> c2w = ref.ReadFloat32(run + ".c2w_3x4"), depth = ref.ReadFloat32(run + ".depth");
  for (int j = 0; j < 10; ++j) {
    const auto cam = ReadNpz((dir / "camera" / (OutputIndexName(j) + ".npz")).string());
    const std::vector<float> pose = cam.at("pose").ToFloat32();
    double diff = 0, scale = 0;
    for (int k = 0; k < 12; ++k) {
      diff = std::max(diff, std::abs(double(pose[k]) - c2w[12 * j + k]));
      scale = std::max(scale, std::abs(double(c2w[12 * j + k])));
    }
    EXPECT_LT(diff / scale, 1e-4) << run << " frame " << j;
    EXPECT_EQ(pose[12], 0.0f);
    EXPECT_EQ(pose[15], 1.0f);
    const std::vector<float> d = ReadNpy((dir / "depth" / (OutputIndexName(j) + ".npy")).string()).ToFloat32();
    diff = scale = 0;
    for (size_t k = 0; k < d.size(); ++k) {
      diff = std::max(diff, std::abs(double(d[k]) - depth[42 * 56 * j + k]));
      scale = std::max(scale, std::abs(double(depth[42 * 56 * j + k])));
    }
    EXPECT_LT(diff / scale, 1e-4) << run << " frame " << j;
  }
  int stats_lines = 0;
  std::ifstream sin(dir / "run_stats.jsonl");
  for (std::string line; std::getline(sin, line);) {
    const nlohmann::json s = nlohmann::json::parse(line);
    EXPECT_GT(s["peak_resident_mb"].get<double>(), 0.0);
    // The itemised latency adds up: Push = network step + back-end.
    EXPECT_GT(s["mean_network_ms"].get<double>(), 0.0);
    EXPECT_GE(s["mean_back_end_ms"].get<double>(), 0.0);
    EXPECT_NEAR(s["mean_network_ms"].get<double>() + s["mean_back_end_ms"].get<double>(),
                s["mean_latency_ms"].get<double>(), 1e-6 * s["mean_latency_ms"].get<double>());
    EXPECT_GT(s["mean_read_ms"].get<double>(), 0.0);
    EXPECT_GT(s["mean_write_ms"].get<double>(), 0.0);
    ++stats_lines;
  }
  EXPECT_EQ(stats_lines, 2);
  const std::string yaml = ReadFileToString((dir / "options.yaml").string());
  EXPECT_NE(yaml.find("preset: " + preset), std::string::npos) << yaml;
  open3d::geometry::PointCloud cloud;
  EXPECT_TRUE(open3d::io::ReadPointCloud((dir / "points.ply").string(), cloud));
  EXPECT_EQ(static_cast<int64_t>(cloud.points_.size()), report.points);
  std::ifstream kin(dir / "keyframes.json");
  return nlohmann::json::parse(kin);
}

TEST(ReconstructOutputs, WholeRunMatchesTheRecordedOfficialLocalRun) {
  const fs::path dir = TempDir("run");
  const nlohmann::json kf = CheckWholeRun(dir, "official-local", "local", {});
  EXPECT_EQ(kf["final_keyframes"], nlohmann::json::array({0, 3, 6, 8}));
  fs::remove_all(dir);
}

// The issue-5 must-show: `rrr reconstruct --preset official-strided` with the fallback_small run's
// settings reproduces the official run at every frame, across its forced reset after frame 5.
TEST(ReconstructOutputs, WholeRunMatchesTheRecordedOfficialFallbackRun) {
  const fs::path dir = TempDir("fallback");
  const nlohmann::json kf = CheckWholeRun(dir, "official-strided", "fallback_small",
                                          {"stream.segment.max_segment_frames=6", "stream.segment.min_segment_frames=4",
                                           "stream.segment.num_bridge_frames=3"});
  EXPECT_EQ(kf["final_keyframes"], nlohmann::json::array({3, 6, 8}));
  bool reset_seen = false;
  for (const auto& e : kf["events"]) {
    if (e["type"] != "reset") continue;
    reset_seen = true;
    EXPECT_EQ(e["frame"], 5);
    EXPECT_EQ(e["bridge"], nlohmann::json::array({3, 4, 5}));
    EXPECT_EQ(e["accepted"], true);
    EXPECT_NEAR(e["scale"].get<double>(), 1.0005171298980713, 1e-6);
  }
  EXPECT_TRUE(reset_seen);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rrr
