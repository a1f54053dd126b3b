// The exporters on an output folder written in the true formats (camera/*.npz, depth/ and conf/*.npy,
// color/*.png, trajectory.tum) of the analytic plane scene: the COLMAP model (text and binary) read
// back by rrr's COLMAP reader, transforms.json against trajectory.tum, the point cloud, `rrr convert`'s
// defaults, and the errors bad folders get.
#include "rrr/export/exporters.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/core/options.h"
#include "rrr/io/colmap_model.h"
#include "rrr/io/image_io.h"
#include "rrr/io/npy.h"
#include "rrr/io/npz.h"
#include "rrr/io/ply.h"
#include "rrr/io/trajectory_io.h"
#include "tests/export/plane_folder.h"
#include "tests/export/plane_scene.h"

namespace rrr {
namespace {
namespace fs = std::filesystem;
using test::PlaneScene;
using test::Stem;
using test::WriteFolder;

struct Folder {
  fs::path dir;
  explicit Folder(const std::string& tag)
      : dir(fs::temp_directory_path() /
            ("rrr_export_" + tag + "_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()))) {
  }
  ~Folder() { fs::remove_all(dir); }
};

PlaneScene TiltedScene(int frames) {
  PlaneScene scene(frames);
  // A small roll about the optical axis keeps the plane fronto-parallel: depths stay 4.
  for (size_t k = 0; k < scene.world_from_cam.size(); ++k) {
    scene.world_from_cam[k].rotation() =
        Eigen::AngleAxisd(0.001 * static_cast<double>(k), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  return scene;
}

TEST(Exporters, ColmapModelOfAFolderEqualsTheFusionOfItsFrames) {
  Folder f("colmap");
  PlaneScene scene = TiltedScene(8);
  WriteFolder(f.dir, scene);
  TrackFusionOptions o;
  o.confidence_quantile = 0.0;
  const OutputFolder folder(f.dir.string());
  ASSERT_EQ(folder.size(), 8);
  const TrackFusionSummary text = ExportColmap(folder, (f.dir / "colmap").string(), o, ColmapFormat::kText);
  const TrackFusionSummary binary = ExportColmap(folder, (f.dir / "colmap_bin").string(), o, ColmapFormat::kBinary);
  EXPECT_TRUE(fs::exists(f.dir / "colmap" / "points3D.txt"));
  EXPECT_TRUE(fs::exists(f.dir / "colmap_bin" / "points3D.bin"));
  TrackFusion fusion(o);
  for (int k = 0; k < 8; ++k) fusion.AddFrame(scene.Frame(k));
  std::vector<std::string> names;
  for (int k = 0; k < 8; ++k) names.push_back(Stem(k) + ".png");
  TrackFusionSummary direct;
  const ColmapModel expected = fusion.Finish(names, &direct);
  EXPECT_EQ(text.points, direct.points);
  EXPECT_EQ(binary.observations, direct.observations);
  for (const std::string sub : {"colmap", "colmap_bin"}) {
    const ColmapModel model = ReadColmapModel((f.dir / sub).string());
    ASSERT_EQ(model.points3D.size(), expected.points3D.size()) << sub;
    ASSERT_EQ(model.images.size(), 8u);
    for (const auto& [id, p] : expected.points3D) {
      const ColmapPoint3D& q = model.points3D.at(id);
      EXPECT_LT((q.xyz - p.xyz).norm(), 1e-9) << sub;
      EXPECT_EQ(q.track, p.track) << sub;
      EXPECT_EQ(q.rgb, p.rgb) << sub;
    }
    // The poses come from trajectory.tum (exact), not from the float32 npz.
    const Rigid3 w2c = model.images.at(5).CamFromWorld();
    EXPECT_LT((w2c.Matrix() - scene.world_from_cam[4].Inverse().Matrix()).cwiseAbs().maxCoeff(), 1e-12) << sub;
    EXPECT_EQ(model.images.at(5).name, "000004.png");
  }
}

// The check: transform_matrix is the written c2w pose (trajectory.tum) with the camera's y
// and z axes negated, OpenCV -> nerfstudio's OpenGL camera axes.
TEST(Exporters, NerfstudioTransformsAreTheTrajectoryInOpenGlCameraAxes) {
  Folder f("nerfstudio");
  PlaneScene scene = TiltedScene(5);
  WriteFolder(f.dir, scene);
  const OutputFolder folder(f.dir.string());
  EXPECT_EQ(ExportNerfstudio(folder, (f.dir / "transforms.json").string()), 5);
  const nlohmann::json j = nlohmann::json::parse(ReadFileToString((f.dir / "transforms.json").string()));
  EXPECT_EQ(j.at("camera_model"), "OPENCV");
  EXPECT_FALSE(j.contains("ply_file_path"));  // the folder has no points.ply
  const Trajectory tum = ReadTumTrajectory((f.dir / "trajectory.tum").string());
  ASSERT_EQ(j.at("frames").size(), tum.size());
  for (size_t k = 0; k < tum.size(); ++k) {
    const nlohmann::json& frame = j["frames"][k];
    EXPECT_EQ(frame.at("file_path"), "color/" + Stem(static_cast<int>(k)) + ".png");
    EXPECT_EQ(frame.at("depth_file_path"), "depth/" + Stem(static_cast<int>(k)) + ".npy");
    EXPECT_EQ(frame.at("w"), 64);
    EXPECT_EQ(frame.at("h"), 48);
    EXPECT_DOUBLE_EQ(frame.at("fl_x").get<double>(), 100.0);
    EXPECT_DOUBLE_EQ(frame.at("cx").get<double>(), 32.5);
    EXPECT_DOUBLE_EQ(frame.at("cy").get<double>(), 24.5);
    const Eigen::Matrix4d c2w = tum.world_from_cam[k].Matrix();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) {
        const double axis = (c == 1 || c == 2) ? -1.0 : 1.0;
        EXPECT_EQ(frame["transform_matrix"][r][c].get<double>(), axis * c2w(r, c) + 0.0) << k << " " << r << c;
      }
    }
    // The camera looks along -z in OpenGL axes: the third column is minus the OpenCV viewing direction.
    EXPECT_LT(frame["transform_matrix"][2][2].get<double>(), 0.0);
  }
  // Written elsewhere, its paths lead back to the folder's files.
  fs::create_directories(f.dir / "elsewhere");
  ExportNerfstudio(folder, (f.dir / "elsewhere" / "transforms.json").string());
  const nlohmann::json moved =
      nlohmann::json::parse(ReadFileToString((f.dir / "elsewhere" / "transforms.json").string()));
  EXPECT_EQ(moved["frames"][0]["file_path"], "../color/000000.png");
}

TEST(Exporters, ConvertWritesEachHandOffWhereTheRunWouldHave) {
  Folder f("convert");
  PlaneScene scene(4);
  WriteFolder(f.dir, scene);
  ConvertOptions o;
  o.to = ExportTarget::kPly;
  o.hand_off.point_confidence_quantile = 0.0;
  ConvertResult r = ConvertOutputFolder(f.dir.string(), o);
  EXPECT_EQ(r.path, (f.dir / "points.ply").string());
  EXPECT_EQ(r.points, 4 * 32 * 24);  // every 2nd pixel of 64 x 48, 4 frames
  const PointCloud cloud = ReadPly(r.path);
  ASSERT_EQ(static_cast<int64_t>(cloud.points.size()), r.points);
  EXPECT_NEAR(cloud.points[0].z(), 4.0, 1e-6);
  o.to = ExportTarget::kNerfstudio;
  r = ConvertOutputFolder(f.dir.string(), o);
  EXPECT_EQ(r.path, (f.dir / "transforms.json").string());
  EXPECT_EQ(nlohmann::json::parse(ReadFileToString(r.path)).at("ply_file_path"), "points.ply");
  o.to = ExportTarget::kColmap;
  o.hand_off.colmap_format = ColmapFormat::kBinary;
  r = ConvertOutputFolder(f.dir.string(), o);
  EXPECT_EQ(r.path, (f.dir / "colmap").string());
  EXPECT_TRUE(fs::exists(f.dir / "colmap" / "cameras.bin"));
  EXPECT_GT(r.tracks.mean_track_length, 3.0);
  // The names are read at the options boundary: an unknown one is an error naming the key and the choices.
  EXPECT_NO_THROW(SetOption(VisitOf(o), "colmap_format", "text"));
  EXPECT_EQ(o.hand_off.colmap_format, ColmapFormat::kText);
  try {
    SetOption(VisitOf(o), "colmap_format", "bin");
    ADD_FAILURE() << "colmap_format=bin accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("text, binary"), std::string::npos) << e.what();
  }
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Exporters, BadFoldersGetErrorsNamingTheFileAndField) {
  Folder f("bad");
  PlaneScene scene(3);
  WriteFolder(f.dir, scene);
  // A gap in the camera files.
  fs::rename(f.dir / "camera" / "000001.npz", f.dir / "camera.npz");
  EXPECT_NE(ErrorOf([&] { OutputFolder{f.dir.string()}; }).find("camera/000001.npz: missing"), std::string::npos);
  fs::rename(f.dir / "camera.npz", f.dir / "camera" / "000001.npz");
  // A confidence map of another shape.
  std::vector<float> small(10, 1.0f);
  WriteNpy((f.dir / "conf" / "000002.npy").string(), MakeNpyFloat32({2, 5}, small.data()));
  const OutputFolder folder(f.dir.string());
  EXPECT_NE(ErrorOf([&] { folder.Read(2, true, false); }).find("conf/000002.npy:shape"), std::string::npos);
  // A pose that is not a rigid transform.
  float pose[16] = {2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  float k[9] = {100, 0, 32, 0, 100, 24, 0, 0, 1};
  WriteNpz((f.dir / "camera" / "000001.npz").string(),
           {{"pose", MakeNpyFloat32({4, 4}, pose)}, {"intrinsics", MakeNpyFloat32({3, 3}, k)}});
  EXPECT_NE(ErrorOf([&] { folder.Read(1, false, false); }).find("000001.npz:pose: is not a rigid transform"),
            std::string::npos);
  // A camera file of another run than trajectory.tum.
  pose[0] = 1;
  pose[3] = 5;  // tx 5, the trajectory says 0.08
  WriteNpz((f.dir / "camera" / "000001.npz").string(),
           {{"pose", MakeNpyFloat32({4, 4}, pose)}, {"intrinsics", MakeNpyFloat32({3, 3}, k)}});
  EXPECT_NE(ErrorOf([&] { folder.Read(1, false, false); }).find("differs from line 2"), std::string::npos);
  // No depth maps: the COLMAP tracks cannot be made.
  fs::remove_all(f.dir / "depth");
  const OutputFolder no_depth(f.dir.string());
  EXPECT_NE(ErrorOf([&] {
              ExportColmap(no_depth, (f.dir / "colmap").string(), {}, ColmapFormat::kText);
            }).find("no depth maps"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { OutputFolder{(f.dir / "nothing").string()}; }).find("camera/: no such folder"),
            std::string::npos);
}

}  // namespace
}  // namespace rrr
