// tests/data_loaders/training_readers_test: the 15 training-set readers (data_loaders/readers/).
//
// Each reader is checked on a tiny fixture written in the dataset's native format, with known
// depth, intrinsics and poses: a world point placed in front of the camera must project, with
// the converted pose and intrinsics, to the pixel whose (converted) depth equals its z in the
// camera. HyperSim and TartanAir are also read from the real files in tests/data/samples/.
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "data_loaders/conversions.h"
#include "data_loaders/conversions_extra.h"
#include "data_loaders/readers/hypersim.h"
#include "data_loaders/readers/reader_util.h"
#include "data_loaders/registry.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/geometry/rotation.h"
#include "test_util.h"

namespace rrr {
namespace {

using testing::TempDir;

const std::string kSamples = std::string(RRR_TEST_DATA_DIR) + "/samples";

DatasetPtr Open(const std::string& name, const std::string& root, const std::string& split,
                std::vector<std::string> params = {}) {
  DatasetOptions o;
  o.name = name;
  o.root = root;
  o.split = split;
  o.params = std::move(params);
  return OpenDataset(o);
}

void WriteText(const std::string& path, const std::string& text) {
  CreateDirectories(std::filesystem::path(path).parent_path().string());
  WriteFileAtomic(path, text);
}

void WriteH5(const std::string& path, const std::string& key, const std::vector<int64_t>& shape,
             const std::vector<double>& values, bool as_float32 = true) {
  CreateDirectories(std::filesystem::path(path).parent_path().string());
  WriteHdf5Dataset(path, key, shape, values, as_float32);
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

// A smooth test image and a z-depth map with a ramp (so a wrong row/column order is visible).
cv::Mat TestRgb(int w, int h, int seed) {
  cv::Mat m(h, w, CV_8UC3);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) m.at<cv::Vec3b>(r, c) = cv::Vec3b((c * 7 + seed) % 256, (r * 11) % 256, 128);
  }
  return m;
}

// Projects a world point through a pose and intrinsics and checks that the frame's depth at the
// nearest pixel equals the point's z in the camera (within tol), and that the pixel is inside.
void ExpectDepthConsistent(const Frame& f, const Eigen::Vector3d& world_point, double tol) {
  const Eigen::Vector3d in_cam = f.world_from_cam.Inverse() * world_point;
  ASSERT_GT(in_cam.z(), 0.0);
  const Eigen::Vector2d uv = f.intrinsics.Project(in_cam);
  const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
  ASSERT_GE(u, 0);
  ASSERT_GE(v, 0);
  ASSERT_LT(u, f.depth.cols);
  ASSERT_LT(v, f.depth.rows);
  EXPECT_NEAR(f.depth.at<float>(v, u), in_cam.z(), tol) << "pixel " << u << "," << v;
}

// ---- conversions_extra --------------------------------------------------------------------

TEST(ConversionsExtra, Fisheye624ProjectUnprojectRoundTrip) {
  const Fisheye624 cam = AseRgbCalibration(704);
  for (double x : {-0.8, -0.3, 0.0, 0.2, 0.9}) {
    for (double y : {-0.7, 0.0, 0.4}) {
      const Eigen::Vector3d p(x, y, 1.0);
      const Eigen::Vector2d px = cam.Project(p);
      const Eigen::Vector3d ray = cam.Unproject(px);
      EXPECT_NEAR(ray.x(), x, 1e-9);
      EXPECT_NEAR(ray.y(), y, 1e-9);
      EXPECT_EQ(ray.z(), 1.0);
    }
  }
  // The optical axis hits the principal point; a 1408 calibration is the 704 one scaled.
  const Eigen::Vector2d centre = cam.Project(Eigen::Vector3d(0, 0, 2));
  EXPECT_NEAR(centre.x(), 357.6599197217746, 1e-12);
  const Fisheye624 big = AseRgbCalibration(1408);
  EXPECT_NEAR(big.f, 2 * 297.6375381033778, 1e-12);
  EXPECT_NEAR(big.cx, 2 * (357.6599197217746 + 0.5) - 0.5, 1e-12);
  const Eigen::Vector2d a = cam.Project(Eigen::Vector3d(0.3, -0.2, 1)), b = big.Project(Eigen::Vector3d(0.3, -0.2, 1));
  EXPECT_NEAR(b.x(), 2 * (a.x() + 0.5) - 0.5, 1e-9);
  EXPECT_THROW(AseRgbCalibration(512), InputError);
}

TEST(ConversionsExtra, Fisheye624MatchesHandComputedProjection) {
  // theta = atan(r); theta_d = theta (1 + k0 theta^2 + ...); pixel = f * theta_d / r * (a, b) + c
  // (+ tangential terms), evaluated by hand for a single radial coefficient.
  Fisheye624 cam;
  cam.f = 100.0;
  cam.cx = 50.0;
  cam.cy = 40.0;
  cam.k = {0.1, 0, 0, 0, 0, 0};
  cam.p = {0.01, -0.02};
  const double a = 0.5, b = 0.25, r = std::hypot(a, b), th = std::atan(r);
  const double td = th * (1 + 0.1 * th * th);
  const double xr = td / r * a, yr = td / r * b, r2 = xr * xr + yr * yr;
  const double xd = xr + 2 * xr * xr * 0.01 + r2 * 0.01 + 2 * xr * yr * -0.02;
  const double yd = yr + 2 * yr * yr * -0.02 + r2 * -0.02 + 2 * xr * yr * 0.01;
  const Eigen::Vector2d px = cam.Project(Eigen::Vector3d(a * 3, b * 3, 3));
  EXPECT_NEAR(px.x(), 100 * xd + 50, 1e-12);
  EXPECT_NEAR(px.y(), 100 * yd + 40, 1e-12);
}

TEST(ConversionsExtra, AseDeviceFromCameraIsTheProvidersQuaternion) {
  const Rigid3 t = AseDeviceFromRgbCamera();
  const Eigen::Vector4d wxyz = QuaternionToWxyz(t.quaternion());
  EXPECT_NEAR(std::abs(wxyz[0]), 0.9441858687689326, 1e-12);
  EXPECT_NEAR(wxyz[1] * (wxyz[0] > 0 ? 1 : -1), 0.326409343828490850, 1e-12);
  EXPECT_NEAR(t.translation().x(), -0.007530096566173914, 1e-15);
}

TEST(ConversionsExtra, FisheyeToPinholeMapsHitTheSameRay) {
  const Fisheye624 cam = AseRgbCalibration(704);
  const PinholeIntrinsics pin{200.0, 200.0, 31.5, 23.5};
  const FisheyeToPinholeMaps maps = MakeFisheyeToPinholeMaps(cam, AseRgbValidRadius(704), pin, 64, 48);
  for (int v : {0, 10, 47}) {
    for (int u : {0, 20, 63}) {
      const std::size_t i = v * 64 + u;
      ASSERT_GE(maps.map_x[i], 0.0f);
      const Eigen::Vector3d ray = cam.Unproject(Eigen::Vector2d(maps.map_x[i], maps.map_y[i]));
      const Eigen::Vector3d expect = pin.Ray(u, v);
      EXPECT_NEAR(ray.x(), expect.x(), 1e-5);
      EXPECT_NEAR(ray.y(), expect.y(), 1e-5);
      EXPECT_NEAR(maps.ray_norm[i], expect.norm(), 1e-6);
    }
  }
  // A very wide pinhole reaches outside the valid radius: those pixels are marked -1.
  const FisheyeToPinholeMaps wide = MakeFisheyeToPinholeMaps(cam, AseRgbValidRadius(704), {50, 50, 200, 200}, 400, 400);
  EXPECT_EQ(wide.map_x[0], -1.0f);
  EXPECT_GE(wide.map_x[200 * 400 + 200], 0.0f);
}

TEST(ConversionsExtra, OmniWorldDepthDecoding) {
  // d = v / 65535; depth = d / (1000 - 999 d) / 0.004.
  const double d = 30000.0 / 65535.0;
  EXPECT_NEAR(OmniWorldDepthFromPng(uint16_t{30000}), d / (1000.0 - 999.0 * d) / 0.004, 1e-12);
  EXPECT_EQ(OmniWorldDepthFromPng(uint16_t{50}), 0.0);     // < 0.0015: too near
  EXPECT_EQ(OmniWorldDepthFromPng(uint16_t{65535}), 0.0);  // sky
  EXPECT_GT(OmniWorldDepthFromPng(uint16_t{65500}), 0.0);  // exactly the limit is still valid
  cv::Mat raw(1, 2, CV_16UC1);
  raw.at<uint16_t>(0, 0) = 30000;
  raw.at<uint16_t>(0, 1) = 65535;
  const cv::Mat m = OmniWorldDepthFromPng(raw, "x.png");
  EXPECT_FLOAT_EQ(m.at<float>(0, 0), static_cast<float>(d / (1000.0 - 999.0 * d) / 0.004));
  EXPECT_EQ(m.at<float>(0, 1), 0.0f);
  EXPECT_THROW(OmniWorldDepthFromPng(cv::Mat(1, 1, CV_8UC1), "x.png"), InputError);
}

TEST(ConversionsExtra, HyperSimProjectionToIntrinsics) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = 1.5;
  m(1, 1) = 2.0;
  m(0, 2) = -0.1;
  m(1, 2) = 0.2;
  m(0, 1) = 0.01;
  double skew = 0;
  const PinholeIntrinsics k = HyperSimIntrinsicsFromProjection(m, 1024, 768, &skew);
  EXPECT_DOUBLE_EQ(k.fx, 768.0);
  EXPECT_DOUBLE_EQ(k.fy, 768.0);
  EXPECT_DOUBLE_EQ(k.cx, 1.1 * 512 - 0.5);
  EXPECT_DOUBLE_EQ(k.cy, 1.2 * 384 - 0.5);
  EXPECT_DOUBLE_EQ(skew, -5.12);
}

TEST(ConversionsExtra, HyperSimTonemap) {
  // Uniform grey 0.5: p90 = 0.5, scale = 0.8^2.2 / 0.5, out = (0.8^2.2)^(1/2.2) = 0.8 -> 204.
  cv::Mat hdr(4, 4, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5));
  hdr.at<cv::Vec3f>(0, 0) = cv::Vec3f(1.0f, 0.0f, 0.0f);  // 1 of 16: does not move the 90th percentile
  cv::Mat out = TonemapHyperSimColor(hdr, cv::Mat());
  EXPECT_EQ(out.at<cv::Vec3b>(2, 2), cv::Vec3b(204, 204, 204));
  const double scale = std::pow(0.8, 2.2) / 0.5;
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0)[0], std::min(255L, std::lround(std::pow(scale, 1 / 2.2) * 255)));
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0)[1], 0);
}

TEST(ConversionsExtra, PoseInterpolation) {
  const Rigid3 a(MatrixFromAxisAngle(Eigen::Vector3d(0, 0, 0.2)), Eigen::Vector3d(0, 0, 0));
  const Rigid3 b(MatrixFromAxisAngle(Eigen::Vector3d(0, 0, 0.6)), Eigen::Vector3d(2, 0, 4));
  const Rigid3 m = InterpolatePose(1.0, a, 2.0, b, 1.25);
  EXPECT_NEAR(AxisAngleFromMatrix(m.rotation()).z(), 0.3, 1e-12);
  EXPECT_NEAR(m.translation().x(), 0.5, 1e-12);
  EXPECT_NEAR(m.translation().z(), 1.0, 1e-12);
  EXPECT_THROW(InterpolatePose(1.0, a, 2.0, b, 2.5), Error);
}

// ---- HyperSim -----------------------------------------------------------------------------

TEST(HyperSim, RealSampleDepthIntrinsicsAndPose) {
  const DatasetPtr ds = Open("hypersim", kSamples + "/hypersim", "all");
  ASSERT_EQ(ds->ListSequences(), std::vector<std::string>{"ai_037_002/cam_00"});
  const SequencePtr seq = ds->OpenSequence("ai_037_002/cam_00");
  ASSERT_EQ(seq->size(), 1u);  // one depth file in the sample
  const Frame f = seq->LoadFrame(0);
  ASSERT_EQ(f.depth.cols, 1024);
  ASSERT_EQ(f.depth.rows, 768);
  EXPECT_TRUE(f.image.empty());  // the sample has no colour files
  // Intrinsics from the CSV row of ai_037_002 (M_proj_00 = 1.7253062268275619, M_proj_11 =
  // 2.2985281393428907, M_proj_02 = -0.11942983282195321, M_proj_12 = 0.21231970279458348).
  EXPECT_NEAR(f.intrinsics.fx, 1.7253062268275619 * 512, 1e-9);
  EXPECT_NEAR(f.intrinsics.fy, 2.2985281393428907 * 384, 1e-9);
  EXPECT_NEAR(f.intrinsics.cx, (1 + 0.11942983282195321) * 512 - 0.5, 1e-9);
  EXPECT_NEAR(f.intrinsics.cy, (1 + 0.21231970279458348) * 384 - 0.5, 1e-9);
  // Pixel (0, 0) stores ray distance 6.29296875 m (float16 in the file); z = d / |K^-1 (0, 0, 1)|.
  const Eigen::Vector3d ray = f.intrinsics.Ray(0, 0);
  EXPECT_NEAR(f.depth.at<float>(0, 0), 6.29296875 / ray.norm(), 1e-5);
  EXPECT_LT(f.depth.at<float>(0, 0), 6.29296875);
  // Pose of keyframe 0: R_gl row 0 = (1, 0, 0), row 1 = (0, 0.00932620559, -0.999956489); the
  // OpenCV rotation negates columns 1 and 2; the position (2.91323471, -443.653992, 97.6122208)
  // asset units times 0.009999999776482582 m.
  const Eigen::Matrix3d r = f.world_from_cam.rotation();
  EXPECT_NEAR(r(0, 0), 1.0, 1e-8);
  EXPECT_NEAR(r(1, 1), -0.00932620559, 1e-8);
  EXPECT_NEAR(r(1, 2), 0.999956489, 1e-8);
  EXPECT_NEAR(f.world_from_cam.translation().x(), 2.91323471 * 0.009999999776482582, 1e-7);
  EXPECT_NEAR(f.world_from_cam.translation().y(), -443.653992 * 0.009999999776482582, 1e-6);
  EXPECT_TRUE(f.metric);
  // The camera looks along world +y (OpenGL -z = -column 2 of R_gl = (0, 0.99996, -0.0093)).
  EXPECT_GT(r.col(2).y(), 0.99);
}

// Writes a HyperSim scene of two frames: a fronto-parallel wall at known z, seen by cameras with
// known OpenGL orientations; depth stored as ray distance, positions in asset units.
TEST(HyperSim, FixtureRayDistanceAndOpenGlPoses) {
  TempDir dir;
  const std::string root = dir.Sub("hypersim");
  const int w = 16, h = 12;
  const double unit = 0.0254;  // metres per asset unit (inches)
  // M_proj: fx = 1.5 * W/2 = 12, fy = 2 * H/2 = 12, principal point at the centre.
  std::string header = "scene_name,settings_output_img_height,settings_output_img_width,settings_units_info_meters_scale";
  std::string row = "ai_000_001,12.0,16.0,0.5";  // overridden by metadata_scene.csv below
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = 1.5;
  m(1, 1) = 2.0;
  m(2, 2) = -1.0;
  m(2, 3) = -2.0;
  m(3, 2) = -1.0;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      header += ",M_proj_" + std::to_string(i) + std::to_string(j);
      row += "," + Num(m(i, j));
    }
  }
  WriteText(root + "/metadata_camera_parameters.csv", header + ",\"quoted, field\"\n" + row + ",\"a, b\"\n");
  WriteText(root + "/ai_000_001/_detail/metadata_scene.csv",
            "parameter_name,parameter_value\nmeters_per_asset_unit," + Num(unit) + "\n");
  // Camera 0 at the origin looking along world -z (identity OpenGL rotation); camera 1 rotated
  // 30 degrees about world y and moved. Wall: world points of known position.
  const Eigen::Matrix3d r0 = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d r1 = MatrixFromAxisAngle(Eigen::Vector3d(0, 0.5236, 0));
  const Eigen::Vector3d c0(0, 0, 0), c1(20, -10, 5);  // asset units
  WriteH5(root + "/ai_000_001/_detail/cam_00/camera_keyframe_orientations.hdf5", "dataset", {2, 3, 3},
                   {r0(0, 0), r0(0, 1), r0(0, 2), r0(1, 0), r0(1, 1), r0(1, 2), r0(2, 0), r0(2, 1), r0(2, 2),
                    r1(0, 0), r1(0, 1), r1(0, 2), r1(1, 0), r1(1, 1), r1(1, 2), r1(2, 0), r1(2, 1), r1(2, 2)},
                   false);
  WriteH5(root + "/ai_000_001/_detail/cam_00/camera_keyframe_positions.hdf5", "dataset", {2, 3},
                   {c0.x(), c0.y(), c0.z(), c1.x(), c1.y(), c1.z()}, false);
  // Frame 1: the camera (OpenCV axes) sees a plane at z_cam = 3 m; store ray distances.
  const PinholeIntrinsics k{12.0, 12.0, 7.5, 5.5};  // cx = W/2 - 0.5 in rrr's convention
  std::vector<double> dist;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) dist.push_back(3.0 * k.Ray(u, v).norm());
  }
  dist[5] = NAN;  // HyperSim's "no geometry"
  const std::string geo = root + "/ai_000_001/images/scene_cam_00_geometry_hdf5";
  WriteH5(geo + "/frame.0001.depth_meters.hdf5", "dataset", {h, w}, dist);
  // A uniform colour survives JPEG almost exactly.
  WriteRgbImage(root + "/ai_000_001/images/scene_cam_00_final_preview/frame.0001.tonemap.jpg",
                cv::Mat(h, w, CV_8UC3, cv::Scalar(200, 100, 50)));

  const DatasetPtr ds = Open("hypersim", root, "all");
  const SequencePtr seq = ds->OpenSequence("ai_000_001/cam_00");
  ASSERT_EQ(seq->size(), 1u);
  EXPECT_EQ(seq->record(0).name, "frame.0001");
  const Frame f = seq->LoadFrame(0);
  EXPECT_NEAR(f.intrinsics.fx, 12.0, 1e-12);
  EXPECT_NEAR(f.intrinsics.cx, 7.5, 1e-12);
  ASSERT_EQ(f.image.size(), cv::Size(w, h));
  EXPECT_NEAR(f.image.at<cv::Vec3b>(4, 4)[0], 200, 3);  // RGB order
  EXPECT_NEAR(f.image.at<cv::Vec3b>(4, 4)[2], 50, 3);
  EXPECT_NEAR(f.depth.at<float>(7, 3), 3.0f, 1e-5);
  EXPECT_EQ(f.depth.at<float>(0, 5), 0.0f);
  EXPECT_EQ(f.valid_mask.at<uint8_t>(0, 5), 0);
  // Pose: centre in metres; OpenCV z axis = -(OpenGL z axis) = -r1.col(2).
  EXPECT_NEAR((f.world_from_cam.translation() - c1 * unit).norm(), 0.0, 1e-12);
  EXPECT_NEAR((f.world_from_cam.rotation().col(2) + r1.col(2)).norm(), 0.0, 1e-12);
  // A world point 3 m in front of camera 1 (along its viewing direction) has depth 3.
  ExpectDepthConsistent(f, c1 * unit - 3.0 * r1.col(2), 1e-4);
  EXPECT_THROW(ds->OpenSequence("ai_000_001/cam_01"), InputError);
  EXPECT_THROW(Open("hypersim", root, "train"), InputError);  // no official split file
}

}  // namespace
}  // namespace rrr
