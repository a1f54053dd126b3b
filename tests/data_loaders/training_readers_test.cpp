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
#include <nlohmann/json.hpp>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "data_loaders/conversions.h"
#include "data_loaders/conversions_extra.h"
#include "data_loaders/readers/reader_util.h"
#include "data_loaders/registry.h"
#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/geometry/rotation.h"
#include "rrr/io/npy.h"
#include "tests/common/temp_dir.h"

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

// Projects a world point through the frame's pose and intrinsics and checks that the frame's
// depth there (bilinear between the 4 nearest pixels) equals the point's z in the camera.
void ExpectDepthConsistent(const Frame& f, const Eigen::Vector3d& world_point, double tol) {
  const Eigen::Vector3d in_cam = f.world_from_cam.Inverse() * world_point;
  ASSERT_GT(in_cam.z(), 0.0);
  const Eigen::Vector2d uv = f.intrinsics.Project(in_cam);
  const int u0 = static_cast<int>(std::floor(uv.x())), v0 = static_cast<int>(std::floor(uv.y()));
  ASSERT_GE(u0, 0);
  ASSERT_GE(v0, 0);
  ASSERT_LT(u0 + 1, f.depth.cols);
  ASSERT_LT(v0 + 1, f.depth.rows);
  const double a = uv.x() - u0, b = uv.y() - v0;
  const double d = (1 - a) * (1 - b) * f.depth.at<float>(v0, u0) + a * (1 - b) * f.depth.at<float>(v0, u0 + 1) +
                   (1 - a) * b * f.depth.at<float>(v0 + 1, u0) + a * b * f.depth.at<float>(v0 + 1, u0 + 1);
  EXPECT_NEAR(d, in_cam.z(), tol) << "at pixel " << uv.transpose();
}

// The scene of every fixture: the world plane n . X = d. The z-depth map of a camera on it.
struct Plane {
  Eigen::Vector3d n;
  double d;
};
Eigen::Vector3d PlanePoint(const PinholeIntrinsics& k, const Rigid3& world_from_cam, double u, double v,
                           const Plane& plane) {
  const Eigen::Vector3d ray_world = world_from_cam.rotation() * k.Ray(u, v);
  const Eigen::Vector3d c = world_from_cam.translation();
  const double s = (plane.d - plane.n.dot(c)) / plane.n.dot(ray_world);  // z-depth (ray has z = 1)
  return c + s * ray_world;
}
std::vector<double> PlaneDepth(const PinholeIntrinsics& k, const Rigid3& world_from_cam, int w, int h,
                               const Plane& plane) {
  std::vector<double> z(static_cast<std::size_t>(w) * h);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      z[v * w + u] = (world_from_cam.Inverse() * PlanePoint(k, world_from_cam, u, v, plane)).z();
    }
  }
  return z;
}

// Poses of a three-frame fixture: moving forward and sideways, turning a little; they look along
// world +z at a wall z = 6.
std::vector<Rigid3> FixturePoses() {
  return {Rigid3(MatrixFromAxisAngle(Eigen::Vector3d(0.0, 0.0, 0.0)), Eigen::Vector3d(0.0, 0.0, 0.0)),
          Rigid3(MatrixFromAxisAngle(Eigen::Vector3d(0.05, -0.1, 0.02)), Eigen::Vector3d(0.3, -0.1, 0.4)),
          Rigid3(MatrixFromAxisAngle(Eigen::Vector3d(-0.04, 0.12, -0.03)), Eigen::Vector3d(-0.2, 0.15, 0.8))};
}
const Plane kWall{Eigen::Vector3d(0.05, -0.02, 1.0).normalized(), 6.0};

void ExpectPoseNear(const Rigid3& got, const Rigid3& want, double tol) {
  EXPECT_NEAR((got.rotation() - want.rotation()).norm(), 0.0, tol);
  EXPECT_NEAR((got.translation() - want.translation()).norm(), 0.0, tol);
}

// Every loaded frame agrees with the truth: pose, intrinsics, and the wall seen at the pixel of
// a world point picked in frame 0 (so poses, intrinsics and depth are checked together).
void ExpectFixtureFrames(const Sequence& seq, const std::vector<Rigid3>& truth, const PinholeIntrinsics& k,
                         double pose_tol, double depth_tol) {
  ASSERT_EQ(seq.size(), truth.size());
  const Eigen::Vector3d probe = PlanePoint(k, truth[0], k.cx + 3.0, k.cy - 2.0, kWall);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const Frame f = seq.LoadFrame(i);
    SCOPED_TRACE("frame " + std::to_string(i));
    ExpectPoseNear(f.world_from_cam, truth[i], pose_tol);
    EXPECT_NEAR(f.intrinsics.fx, k.fx, 1e-9);
    EXPECT_NEAR(f.intrinsics.fy, k.fy, 1e-9);
    EXPECT_NEAR(f.intrinsics.cx, k.cx, 1e-9);
    EXPECT_NEAR(f.intrinsics.cy, k.cy, 1e-9);
    ExpectDepthConsistent(f, probe, depth_tol);
    // The whole depth map against the wall's true depth (pixels the reader marked invalid excepted).
    const std::vector<double> z = PlaneDepth(k, truth[i], f.depth.cols, f.depth.rows, kWall);
    double worst = 0.0;
    int valid = 0;
    for (int v = 0; v < f.depth.rows; ++v) {
      for (int u = 0; u < f.depth.cols; ++u) {
        const float d = f.depth.at<float>(v, u);
        if (d == 0.0f) continue;
        ++valid;
        worst = std::max(worst, std::abs(d - z[v * f.depth.cols + u]));
      }
    }
    EXPECT_LE(worst, depth_tol);
    EXPECT_GT(valid, f.depth.rows * f.depth.cols / 2);
  }
}

// z-depth -> uint16 map of round(z / metres_per_unit).
cv::Mat Uint16Depth(const std::vector<double>& z, int w, int h, double metres_per_unit) {
  cv::Mat m(h, w, CV_16UC1);
  for (int i = 0; i < w * h; ++i) {
    m.at<uint16_t>(i / w, i % w) = static_cast<uint16_t>(std::lround(z[i] / metres_per_unit));
  }
  return m;
}

std::string MatrixText(const Eigen::Matrix4d& m) {
  std::string s;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) s += Num(m(r, c)) + (c == 3 ? "\n" : " ");
  }
  return s;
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
  std::string header =
      "scene_name,settings_output_img_height,settings_output_img_width,settings_units_info_meters_scale";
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
          {r0(0, 0), r0(0, 1), r0(0, 2), r0(1, 0), r0(1, 1), r0(1, 2), r0(2, 0), r0(2, 1), r0(2, 2), r1(0, 0), r1(0, 1),
           r1(0, 2), r1(1, 0), r1(1, 1), r1(1, 2), r1(2, 0), r1(2, 1), r1(2, 2)},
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

// ---- TartanAir ----------------------------------------------------------------------------

// The NED body frame of an OpenCV camera, written out by hand: body x (forward) = camera z,
// body y (right) = camera x, body z (down) = camera y.
Rigid3 NedBodyOf(const Rigid3& world_from_cam) {
  Eigen::Matrix3d r;
  r.col(0) = world_from_cam.rotation().col(2);
  r.col(1) = world_from_cam.rotation().col(0);
  r.col(2) = world_from_cam.rotation().col(1);
  return Rigid3(r, world_from_cam.translation());
}

std::string TartanPoseLine(const Rigid3& body) {
  const Eigen::Vector4d q = QuaternionToXyzw(body.quaternion());
  const Eigen::Vector3d t = body.translation();
  return Num(t.x()) + " " + Num(t.y()) + " " + Num(t.z()) + " " + Num(q[0]) + " " + Num(q[1]) + " " + Num(q[2]) + " " +
         Num(q[3]) + "\n";
}

void WriteNpyDepth(const std::string& path, const std::vector<double>& z, int w, int h) {
  std::vector<float> f(z.begin(), z.end());
  CreateDirectories(std::filesystem::path(path).parent_path().string());
  WriteNpy(path, MakeNpyFloat32({h, w}, f.data()));
}

TEST(TartanAir, FixtureNedPosesNpyDepthAndSky) {
  TempDir dir;
  const std::string seq_dir = dir.Sub("tartan/abandonedfactory/Easy/P001");
  const PinholeIntrinsics k{320, 320, 320, 240};
  const std::vector<Rigid3> truth = FixturePoses();
  std::string poses;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    poses += TartanPoseLine(NedBodyOf(truth[i]));
    std::vector<double> z = PlaneDepth(k, truth[i], 640, 480, kWall);
    for (int u = 0; u < 640; ++u) z[u] = 10000.0f;  // top row: sky
    WriteNpyDepth(seq_dir + "/depth_left/" + ZeroPad(i, 6) + "_left_depth.npy", z, 640, 480);
    WriteRgbImage(seq_dir + "/image_left/" + ZeroPad(i, 6) + "_left.png", TestRgb(640, 480, i));
  }
  WriteText(seq_dir + "/pose_left.txt", poses);
  const DatasetPtr ds = Open("tartanair", dir.Sub("tartan"), "train");
  ASSERT_EQ(ds->ListSequences(), std::vector<std::string>{"abandonedfactory/Easy/P001"});
  const SequencePtr seq = ds->OpenSequence("abandonedfactory/Easy/P001");
  ExpectFixtureFrames(*seq, truth, k, 1e-9, 2e-3);
  const Frame f = seq->LoadFrame(1);
  EXPECT_EQ(f.sky_mask.at<uint8_t>(0, 10), 255);
  EXPECT_EQ(f.depth.at<float>(0, 10), 0.0f);
  EXPECT_EQ(f.sky_mask.at<uint8_t>(1, 10), 0);
  EXPECT_EQ(f.image.at<cv::Vec3b>(3, 5), TestRgb(640, 480, 1).at<cv::Vec3b>(3, 5));
  EXPECT_THROW(Open("tartanair", dir.Sub("tartan"), "train", {"camera=middle"}), InputError);
  // A pose file with one line fewer than there are images is reported.
  WriteText(seq_dir + "/pose_left.txt", poses.substr(0, poses.rfind('\n', poses.size() - 2) + 1));
  EXPECT_THROW(ds->OpenSequence("abandonedfactory/Easy/P001"), InputError);
}

// The real ground-truth trajectory of tartanair_tools (734 NED poses): every line is read, and
// the converted cameras have the expected axes (TartanAir cameras do not fly forward -- their
// motion in the body frame is spread over all three axes -- so the check is on the axes).
TEST(TartanAir, RealTrajectoryAxes) {
  TempDir dir;
  const std::string seq_dir = dir.Sub("t/env/Hard/P000");
  const std::string poses = ReadFileToString(kSamples + "/tartanair/pose_gt.txt");
  WriteText(seq_dir + "/pose_left.txt", poses);
  const long n = std::count(poses.begin(), poses.end(), '\n');
  ASSERT_EQ(n, 734);
  CreateDirectories(seq_dir + "/image_left");
  for (long i = 0; i < n; ++i) std::ofstream(seq_dir + "/image_left/" + ZeroPad(i, 6) + "_left.png");
  const SequencePtr seq = Open("tartanair", dir.Sub("t"), "train")->OpenSequence("env/Hard/P000");
  ASSERT_EQ(seq->size(), static_cast<std::size_t>(n));
  // Line 1: t = (8.2573757, -27.301435, -3.2294457), q = (0, 0, 0.13245195, 0.99118942) (xyzw):
  // a pure yaw about the NED down axis, so the optical axis is horizontal at that yaw and the
  // image's down direction is NED down.
  const Rigid3& p0 = seq->record(0).world_from_cam;
  const double yaw = 2 * std::atan2(1.324519515037536621e-01, 9.911894202232360840e-01);
  EXPECT_NEAR((p0.rotation().col(2) - Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0)).norm(), 0, 1e-7);
  EXPECT_NEAR((p0.rotation().col(0) - Eigen::Vector3d(-std::sin(yaw), std::cos(yaw), 0)).norm(), 0, 1e-7);
  EXPECT_NEAR((p0.rotation().col(1) - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-7);
  EXPECT_NEAR(p0.translation().x(), 8.257375717163085938, 1e-12);
  // Line 101: q = (0.27090341, -0.26587552, 0.59688306, 0.70686078); its matrix by the textbook
  // formula; optical axis = body x = column 0, image right = body y = column 1.
  const double x = 0.27090340852737427, y = -0.26587551832199097, z = 0.5968830585479736, w = 0.7068607807159424;
  const double nq = std::sqrt(x * x + y * y + z * z + w * w);
  const Eigen::Vector3d body_x(1 - 2 * (y * y + z * z) / (nq * nq), 2 * (x * y + z * w) / (nq * nq),
                               2 * (x * z - y * w) / (nq * nq));
  const Eigen::Vector3d body_y(2 * (x * y - z * w) / (nq * nq), 1 - 2 * (x * x + z * z) / (nq * nq),
                               2 * (y * z + x * w) / (nq * nq));
  EXPECT_NEAR((seq->record(100).world_from_cam.rotation().col(2) - body_x).norm(), 0, 1e-9);
  EXPECT_NEAR((seq->record(100).world_from_cam.rotation().col(0) - body_y).norm(), 0, 1e-9);
}

// ---- ScanNet ------------------------------------------------------------------------------

TEST(ScanNet, FixtureMillimetreDepthPosesAndSkippedInvalidFrame) {
  TempDir dir;
  const std::string scene = dir.Sub("scannet/scans_train/scene0000_00");
  const int w = 40, h = 30;
  const PinholeIntrinsics k{35.0, 36.0, 19.5, 14.0};
  Eigen::Matrix4d k4 = Eigen::Matrix4d::Identity();
  k4.topLeftCorner<3, 3>() = k.Matrix();
  WriteText(scene + "/intrinsic/intrinsic_depth.txt", MatrixText(k4));
  const std::vector<Rigid3> truth = FixturePoses();
  const int ids[3] = {0, 2, 10};  // frame 1 has an invalid pose; numeric (not lexical) order: 10 after 2
  for (int i = 0; i < 3; ++i) {
    const std::string n = std::to_string(ids[i]);
    WriteText(scene + "/pose/" + n + ".txt", MatrixText(truth[i].Matrix()));
    WriteSingleChannelImage(scene + "/depth/" + n + ".png",
                            Uint16Depth(PlaneDepth(k, truth[i], w, h, kWall), w, h, 1e-3));
    WriteRgbImage(scene + "/color/" + n + ".jpg", cv::Mat(2 * h, 2 * w, CV_8UC3, cv::Scalar(10, 120, 240)));
  }
  WriteText(scene + "/pose/1.txt",
            "-inf -inf -inf -inf\n-inf -inf -inf -inf\n-inf -inf -inf -inf\n-inf -inf -inf -inf\n");
  const SequencePtr seq = Open("scannet", dir.Sub("scannet"), "train")->OpenSequence("scene0000_00");
  EXPECT_EQ(seq->record(1).name, "2");
  EXPECT_EQ(seq->record(2).name, "10");
  ExpectFixtureFrames(*seq, truth, k, 1e-12, 6e-4);  // mm rounding
  const Frame f = seq->LoadFrame(0);
  EXPECT_EQ(f.image.size(), cv::Size(w, h));  // colour resized to the depth resolution
  EXPECT_NEAR(f.image.at<cv::Vec3b>(5, 5)[2], 240, 3);
  EXPECT_THROW(Open("scannet", dir.Sub("scannet"), "test"), InputError);  // no scans_test/
}

// ---- CO3Dv2 and Dynamic Replica (PyTorch3D cameras) ----------------------------------------

// The PyTorch3D viewpoint of an OpenCV camera, inverted by hand: w2c (R_cv, t_cv) with
// R_cv = R^T diag-flipped in rows 0 and 1 means R = R_cv^T diag(-1, -1, 1), T = (-t0, -t1, t2).
nlohmann::json PyTorch3DViewpoint(const Rigid3& world_from_cam, const PinholeIntrinsics& k, int w, int h,
                                  bool isotropic) {
  const Rigid3 w2c = world_from_cam.Inverse();
  const Eigen::Matrix3d r = w2c.rotation().transpose() * Eigen::Vector3d(-1, -1, 1).asDiagonal();
  const Eigen::Vector3d t = w2c.translation();
  const double sx = isotropic ? std::min(w, h) / 2.0 : w / 2.0, sy = isotropic ? std::min(w, h) / 2.0 : h / 2.0;
  nlohmann::json vp;
  vp["R"] = {{r(0, 0), r(0, 1), r(0, 2)}, {r(1, 0), r(1, 1), r(1, 2)}, {r(2, 0), r(2, 1), r(2, 2)}};
  vp["T"] = {-t.x(), -t.y(), t.z()};
  vp["focal_length"] = {k.fx / sx, k.fy / sy};
  vp["principal_point"] = {(w / 2.0 - k.cx) / sx, (h / 2.0 - k.cy) / sy};
  vp["intrinsics_format"] = isotropic ? "ndc_isotropic" : "ndc_norm_image_bounds";
  return vp;
}

cv::Mat Float16Depth(const std::vector<double>& z, int w, int h) {
  cv::Mat d(h, w, CV_32FC1);
  for (int i = 0; i < w * h; ++i) d.at<float>(i / w, i % w) = static_cast<float>(z[i]);
  return Float16BitsFromDepth(d);
}

TEST(Co3dV2, FixtureFloat16DepthPyTorch3DCamerasAndSetLists) {
  TempDir dir;
  const std::string root = dir.Sub("co3d");
  const int w = 40, h = 30;
  const PinholeIntrinsics k{30.0, 30.0, 20.5, 14.0};
  const std::vector<Rigid3> truth = FixturePoses();
  nlohmann::json frames = nlohmann::json::array();
  const int order[3] = {2, 0, 1};  // annotations are not sorted by frame number
  for (int j : order) {
    const std::string stem = "frame" + ZeroPad(j + 1, 6);
    const std::string seq = "apple/110_13051_23361";
    WriteRgbImage(root + "/" + seq + "/images/" + stem + ".jpg", TestRgb(w, h, j));
    WriteSingleChannelImage(root + "/" + seq + "/depths/" + stem + ".jpg.geometric.png",
                            Float16Depth(PlaneDepth(k, truth[j], w, h, kWall), w, h));
    cv::Mat mask(h, w, CV_8UC1, cv::Scalar(255));
    mask.at<uint8_t>(0, 0) = 0;
    WriteSingleChannelImage(root + "/" + seq + "/depth_masks/" + stem + ".png", mask);
    nlohmann::json f;
    f["sequence_name"] = "110_13051_23361";
    f["frame_number"] = j + 1;
    f["frame_timestamp"] = 0.1 * j;
    f["image"] = {{"path", seq + "/images/" + stem + ".jpg"}, {"size", {h, w}}};
    f["depth"] = {{"path", seq + "/depths/" + stem + ".jpg.geometric.png"},
                  {"scale_adjustment", 1.0},
                  {"mask_path", seq + "/depth_masks/" + stem + ".png"}};
    f["viewpoint"] = PyTorch3DViewpoint(truth[j], k, w, h, true);
    frames.push_back(f);
  }
  WriteGzipFile(root + "/apple/frame_annotations.jgz", frames.dump());
  WriteText(root + "/apple/set_lists/set_lists_fewview_dev.json",
            R"({"train": [["110_13051_23361", 1, "x"]], "val": [["other_seq", 1, "y"]]})");
  const DatasetPtr ds = Open("co3dv2", root, "all");
  ASSERT_EQ(ds->ListSequences(), std::vector<std::string>{"apple/110_13051_23361"});
  const SequencePtr seq = ds->OpenSequence("apple/110_13051_23361");
  EXPECT_EQ(seq->record(0).name, "frame000001");
  EXPECT_DOUBLE_EQ(seq->record(2).timestamp, 0.2);
  // float16 keeps 11 significant bits: 6 m +- 3 mm.
  ExpectFixtureFrames(*seq, truth, k, 1e-9, 4e-3);
  EXPECT_EQ(seq->LoadFrame(0).depth.at<float>(0, 0), 0.0f);  // depth mask 0
  EXPECT_FALSE(ds->Info().metric);
  EXPECT_EQ(Open("co3dv2", root, "train", {"set_list=set_lists_fewview_dev.json"})->ListSequences().size(), 1u);
  EXPECT_EQ(Open("co3dv2", root, "val", {"set_list=set_lists_fewview_dev.json"})->ListSequences().size(), 0u);
  EXPECT_THROW(Open("co3dv2", root, "train"), InputError);  // a split needs a set list
  WriteGzipFile(root + "/apple/frame_annotations.jgz", R"([{"sequence_name": "s", "frame_number": 1}])");
  EXPECT_THROW(Open("co3dv2", root, "all"), InputError);  // record without image / viewpoint
}

TEST(DynamicReplica, FixtureCamerasAndNormImageBoundsIntrinsics) {
  TempDir dir;
  const std::string split = dir.Sub("dr/train");
  const int w = 48, h = 24;  // non-square: ndc_norm_image_bounds scales x and y differently
  const PinholeIntrinsics k{30.0, 28.0, 23.5, 12.5};
  const std::vector<Rigid3> truth = FixturePoses();
  nlohmann::json frames = nlohmann::json::array();
  for (const std::string cam : {"left", "right"}) {
    for (int j = 0; j < 3; ++j) {
      const std::string stem = "seq_a_" + cam + "-" + ZeroPad(j, 4);
      const Rigid3 pose = cam == "left" ? truth[j] : truth[j] * Rigid3(Eigen::Matrix3d::Identity(), {0.1, 0, 0});
      WriteRgbImage(split + "/seq_a/images/" + stem + ".png", TestRgb(w, h, j));
      WriteSingleChannelImage(split + "/seq_a/depths/" + stem + ".png",
                              Float16Depth(PlaneDepth(k, pose, w, h, kWall), w, h));
      nlohmann::json f;
      f["sequence_name"] = "seq_a";
      f["camera_name"] = cam;
      f["frame_number"] = j;
      f["image"] = {{"path", "seq_a/images/" + stem + ".png"}, {"size", {h, w}}};
      f["depth"] = {{"path", "seq_a/depths/" + stem + ".png"}, {"scale_adjustment", 1.0}};
      f["viewpoint"] = PyTorch3DViewpoint(pose, k, w, h, false);
      frames.push_back(f);
    }
  }
  WriteGzipFile(split + "/frame_annotations_train.jgz", frames.dump());
  const DatasetPtr ds = Open("dynamic_replica", dir.Sub("dr"), "train");
  ASSERT_EQ(ds->ListSequences(), (std::vector<std::string>{"seq_a/left", "seq_a/right"}));
  ExpectFixtureFrames(*ds->OpenSequence("seq_a/left"), truth, k, 1e-9, 4e-3);
  const Frame right = ds->OpenSequence("seq_a/right")->LoadFrame(1);
  EXPECT_NEAR((right.world_from_cam.translation() - truth[1] * Eigen::Vector3d(0.1, 0, 0)).norm(), 0, 1e-9);
  EXPECT_TRUE(right.dynamic);
  EXPECT_EQ(Open("dynamic_replica", dir.Sub("dr"), "train", {"camera=left"})->ListSequences().size(), 1u);
  EXPECT_THROW(Open("dynamic_replica", dir.Sub("dr"), "valid"), InputError);
}

// ---- Virtual KITTI 2 -----------------------------------------------------------------------

std::string RowMajor16(const Eigen::Matrix4d& m) {
  std::string s;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) s += " " + Num(m(r, c));
  }
  return s;
}

TEST(VirtualKitti2, FixtureCentimetreDepthSkyAndInterleavedCameras) {
  TempDir dir;
  const std::string root = dir.Sub("vkitti");
  const int w = 40, h = 30;
  const PinholeIntrinsics k{30.0, 31.0, 19.0, 15.5};
  const std::vector<Rigid3> truth = FixturePoses();
  const Rigid3 right_offset(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.532725, 0, 0));
  std::string intr = "frame cameraID K[0,0] K[1,1] K[0,2] K[1,2]\n";
  std::string extr = "frame cameraID r1,1 r1,2 r1,3 t1 r2,1 r2,2 r2,3 t2 r3,1 r3,2 r3,3 t3 0 0 0 1\n";
  for (int i = 0; i < 3; ++i) {
    for (int cam = 0; cam < 2; ++cam) {
      const Rigid3 pose = cam == 0 ? truth[i] : truth[i] * right_offset;
      intr += std::to_string(i) + " " + std::to_string(cam) + " 30 31 19 15.5\n";
      extr += std::to_string(i) + " " + std::to_string(cam) + RowMajor16(pose.Inverse().Matrix()) + "\n";
      const std::string c = "Camera_" + std::to_string(cam), n = ZeroPad(i, 5);
      cv::Mat depth = Uint16Depth(PlaneDepth(k, pose, w, h, kWall), w, h, 0.01);
      for (int u = 0; u < w; ++u) depth.at<uint16_t>(0, u) = 65535;  // sky row
      WriteSingleChannelImage(root + "/vkitti_2.0.3_depth/Scene01/clone/frames/depth/" + c + "/depth_" + n + ".png",
                              depth);
      WriteRgbImage(root + "/vkitti_2.0.3_rgb/Scene01/clone/frames/rgb/" + c + "/rgb_" + n + ".jpg", TestRgb(w, h, i));
    }
  }
  WriteText(root + "/vkitti_2.0.3_textgt/Scene01/clone/intrinsic.txt", intr);
  WriteText(root + "/vkitti_2.0.3_textgt/Scene01/clone/extrinsic.txt", extr);
  WriteText(root + "/vkitti_2.0.3_textgt/Scene02/fog/extrinsic.txt", extr);  // the test scene
  const DatasetPtr ds = Open("vkitti2", root, "train");
  ASSERT_EQ(ds->ListSequences(), (std::vector<std::string>{"Scene01/clone/Camera_0", "Scene01/clone/Camera_1"}));
  const SequencePtr left = ds->OpenSequence("Scene01/clone/Camera_0");
  ExpectFixtureFrames(*left, truth, k, 1e-9, 6e-3);  // cm rounding
  const Frame f = left->LoadFrame(2);
  EXPECT_EQ(f.sky_mask.at<uint8_t>(0, 3), 255);
  EXPECT_EQ(f.depth.at<float>(0, 3), 0.0f);
  const Frame r = ds->OpenSequence("Scene01/clone/Camera_1")->LoadFrame(1);
  ExpectPoseNear(r.world_from_cam, truth[1] * right_offset, 1e-9);
  EXPECT_EQ(Open("vkitti2", root, "test")->ListSequences().size(), 2u);  // Scene02, both cameras
  EXPECT_EQ(Open("vkitti2", root, "all", {"camera=1"})->ListSequences().size(), 2u);
}

// ---- ARKitScenes ---------------------------------------------------------------------------

TEST(ArkitScenes, FixtureW2cAxisAngleTrajInterpolationAndPincam) {
  TempDir dir;
  const std::string video = "41069025";
  const std::string vdir = dir.Sub("arkit/raw/Training/" + video);
  const int w = 32, h = 24;
  const PinholeIntrinsics k{28.0, 28.5, 15.5, 11.75};
  const std::vector<Rigid3> truth = FixturePoses();
  const double traj_t[3] = {100.0, 100.5, 101.0};
  std::string traj;
  for (int i = 0; i < 3; ++i) {
    const Rigid3 w2c = truth[i].Inverse();
    const Eigen::Vector3d aa = AxisAngleFromMatrix(w2c.rotation());
    traj += Num(traj_t[i]) + " " + Num(aa.x()) + " " + Num(aa.y()) + " " + Num(aa.z()) + " " +
            Num(w2c.translation().x()) + " " + Num(w2c.translation().y()) + " " + Num(w2c.translation().z()) + "\n";
  }
  WriteText(vdir + "/lowres_wide.traj", traj);
  // Images at the trajectory times, one between samples, one after the trajectory's end.
  const char* stamps[5] = {"100.000", "100.250", "100.500", "101.000", "102.000"};
  for (int i = 0; i < 5; ++i) {
    const std::string stem = video + "_" + stamps[i];
    WriteRgbImage(vdir + "/lowres_wide/" + stem + ".png", TestRgb(w, h, i));
    const Rigid3 pose = i == 0 ? truth[0] : i == 2 ? truth[1] : i == 3 ? truth[2] : truth[0];
    WriteSingleChannelImage(vdir + "/lowres_depth/" + stem + ".png",
                            Uint16Depth(PlaneDepth(k, pose, w, h, kWall), w, h, 1e-3));
    // One .pincam is written one millisecond late, as in the release.
    const std::string k_stem = i == 2 ? video + "_100.501" : stem;
    WriteText(vdir + "/lowres_wide_intrinsics/" + k_stem + ".pincam", "32 24 28 28.5 15.5 11.75\n");
  }
  const SequencePtr all = Open("arkitscenes", dir.Sub("arkit"), "train")->OpenSequence(video);
  ASSERT_EQ(all->size(), 4u);  // 102.000 is past the trajectory
  EXPECT_EQ(all->record(1).name, video + "_100.250");
  const Rigid3 mid = all->record(1).world_from_cam;
  ExpectPoseNear(mid, InterpolatePose(100.0, truth[0], 100.5, truth[1], 100.25), 1e-12);
  EXPECT_NEAR((mid.translation() - 0.5 * (truth[0].translation() + truth[1].translation())).norm(), 0, 1e-12);
  for (int i : {0, 2, 3}) {
    const Frame f = all->LoadFrame(i);
    const Rigid3& want = truth[i == 0 ? 0 : i == 2 ? 1 : 2];
    ExpectPoseNear(f.world_from_cam, want, 1e-9);
    EXPECT_NEAR(f.intrinsics.fy, 28.5, 1e-12);
    ExpectDepthConsistent(f, PlanePoint(k, truth[0], 18.0, 10.0, kWall), 1e-3);
  }
  EXPECT_THROW(Open("arkitscenes", dir.Sub("arkit"), "test"), InputError);  // no Validation/
}

// ---- WildRGB-D -----------------------------------------------------------------------------

TEST(WildRgbd, FixtureColumnMajorKAndC2wPoses) {
  TempDir dir;
  const std::string root = dir.Sub("wild");
  const std::string sdir = root + "/apple/scenes/scene_000";
  const int w = 32, h = 24;
  const PinholeIntrinsics k{27.0, 29.0, 16.25, 11.5};
  const std::vector<Rigid3> truth = FixturePoses();
  // Column-major: K^T flattened row by row = (fx, 0, 0, 0, fy, 0, cx, cy, 1).
  WriteText(sdir + "/metadata", R"({"K": [27.0, 0.0, 0.0, 0.0, 29.0, 0.0, 16.25, 11.5, 1.0], "w": 32, "h": 24})");
  std::string poses;
  for (int i = 0; i < 3; ++i) {
    poses += std::to_string(i) + RowMajor16(truth[i].Matrix()) + "\n";
    WriteRgbImage(sdir + "/rgb/" + ZeroPad(i, 5) + ".png", TestRgb(w, h, i));
    WriteSingleChannelImage(sdir + "/depth/" + ZeroPad(i, 5) + ".png",
                            Uint16Depth(PlaneDepth(k, truth[i], w, h, kWall), w, h, 1e-3));
  }
  WriteText(sdir + "/cam_poses.txt", poses);
  WriteText(root + "/apple/scenes/scene_001/cam_poses.txt", "");
  WriteText(root + "/apple/camera_eval_list.json", R"({"train": ["scene_000", "scene_001"], "test": []})");
  WriteText(root + "/apple/nvs_list.json", R"({"train": ["scenes/scene_000"], "test": ["scene_001"]})");
  const DatasetPtr train = Open("wildrgbd", root, "train");
  ASSERT_EQ(train->ListSequences(), std::vector<std::string>{"apple/scene_000"});
  ExpectFixtureFrames(*train->OpenSequence("apple/scene_000"), truth, k, 1e-12, 6e-4);
  EXPECT_EQ(Open("wildrgbd", root, "test")->ListSequences(), std::vector<std::string>{"apple/scene_001"});
}

// ---- Spring --------------------------------------------------------------------------------

TEST(Spring, FixtureDoubleResolutionDisparityAndW2c) {
  TempDir dir;
  const std::string sdir = dir.Sub("spring/train/0001");
  const int w = 32, h = 24;
  const PinholeIntrinsics k{30.0, 30.0, 15.5, 12.0};
  const double baseline = 0.065;
  const std::vector<Rigid3> truth = FixturePoses();
  std::string intr, extr;
  for (int i = 0; i < 3; ++i) {
    const std::string n = ZeroPad(i + 1, 4);
    intr += "30 30 15.5 12\n";
    extr += RowMajor16(truth[i].Inverse().Matrix()).substr(1) + "\n";
    const std::vector<double> z = PlaneDepth(k, truth[i], w, h, kWall);
    std::vector<double> disp(4 * w * h, 999.0);  // odd rows / columns must be skipped
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) disp[(2 * v) * (2 * w) + 2 * u] = k.fx * baseline / z[v * w + u];
    }
    disp[0] = NAN;  // no ground truth
    WriteH5(sdir + "/disp1_left/disp1_left_" + n + ".dsp5", "disparity", {2 * h, 2 * w}, disp);
    WriteRgbImage(sdir + "/frame_left/frame_left_" + n + ".png", TestRgb(w, h, i));
  }
  WriteText(sdir + "/cam_data/intrinsics.txt", intr);
  WriteText(sdir + "/cam_data/extrinsics.txt", extr);
  const SequencePtr seq = Open("spring", dir.Sub("spring"), "train")->OpenSequence("0001");
  EXPECT_EQ(seq->record(0).name, "0001");
  ExpectFixtureFrames(*seq, truth, k, 1e-9, 1e-4);
  EXPECT_EQ(seq->LoadFrame(0).depth.at<float>(0, 0), 0.0f);
  EXPECT_THROW(Open("spring", dir.Sub("spring"), "test"), InputError);
}

// ---- MVS-Synth -----------------------------------------------------------------------------

TEST(MvsSynth, FixtureExrDepthAndLeftHandedExtrinsics) {
  TempDir dir;
  const std::string sdir = dir.Sub("mvs/GTAV_720/0000");
  const int w = 32, h = 24;
  const PinholeIntrinsics k{25.0, 26.0, 16.0, 12.0};
  const std::vector<Rigid3> truth = FixturePoses();
  Eigen::Matrix3d swap;
  swap << 0, 1, 0, 1, 0, 0, 0, 0, 1;
  for (int i = 0; i < 3; ++i) {
    const std::string n = ZeroPad(i, 4);
    // c2w = swap * inverse(E): R_E = R^T swap, t_E = -R_E (swap c).
    const Eigen::Matrix3d r_e = truth[i].rotation().transpose() * swap;
    const Eigen::Vector3d t_e = -r_e * (swap * truth[i].translation());
    Eigen::Matrix4d e = Eigen::Matrix4d::Identity();
    e.topLeftCorner<3, 3>() = r_e;
    e.topRightCorner<3, 1>() = t_e;
    nlohmann::json j;
    j["f_x"] = 25.0;
    j["f_y"] = 26.0;
    j["c_x"] = 16.0;
    j["c_y"] = 12.0;
    j["extrinsic"] = {{e(0, 0), e(0, 1), e(0, 2), e(0, 3)},
                      {e(1, 0), e(1, 1), e(1, 2), e(1, 3)},
                      {e(2, 0), e(2, 1), e(2, 2), e(2, 3)},
                      {0, 0, 0, 1}};
    WriteText(sdir + "/poses/" + n + ".json", j.dump());
    const std::vector<double> z = PlaneDepth(k, truth[i], w, h, kWall);
    cv::Mat d(h, w, CV_32FC1);
    for (int p = 0; p < w * h; ++p) d.at<float>(p / w, p % w) = static_cast<float>(z[p]);
    d.at<float>(0, 1) = INFINITY;
    WriteSingleChannelImage(sdir + "/depths/" + n + ".exr", d);
    WriteRgbImage(sdir + "/images/" + n + ".png", TestRgb(w, h, i));
  }
  const SequencePtr seq = Open("mvs_synth", dir.Sub("mvs"), "train")->OpenSequence("0000");
  ExpectFixtureFrames(*seq, truth, k, 1e-9, 1e-4);  // bilinear probe: depth is not linear in pixels
  const Frame f = seq->LoadFrame(0);
  EXPECT_EQ(f.depth.at<float>(0, 1), 0.0f);
  EXPECT_EQ(f.sky_mask.at<uint8_t>(0, 1), 255);
  EXPECT_GT(f.world_from_cam.rotation().determinant(), 0.999);
}

// ---- OmniWorld-Game ------------------------------------------------------------------------

TEST(OmniWorldGame, FixtureNonlinearDepthWxyzW2cAndPixelCentres) {
  TempDir dir;
  const std::string sdir = dir.Sub("omni/b04f88d1f85a");
  const int w = 32, h = 18;
  const PinholeIntrinsics k{24.0, 24.0, 15.5, 8.5};  // the file stores cx + 0.5, cy + 0.5
  const std::vector<Rigid3> truth = FixturePoses();
  const int frame_ids[3] = {10, 12, 14};
  nlohmann::json cam;
  cam["focals"] = nlohmann::json::array();
  cam["quats"] = nlohmann::json::array();
  cam["trans"] = nlohmann::json::array();
  cam["cx"] = 16.0;
  cam["cy"] = 9.0;
  for (int i = 0; i < 3; ++i) {
    const Rigid3 w2c = truth[i].Inverse();
    const Eigen::Vector4d q = QuaternionToWxyz(w2c.quaternion());
    cam["focals"].push_back(24.0);
    cam["quats"].push_back({q[0], q[1], q[2], q[3]});
    cam["trans"].push_back({w2c.translation().x(), w2c.translation().y(), w2c.translation().z()});
    const std::vector<double> z = PlaneDepth(k, truth[i], w, h, kWall);
    cv::Mat raw(h, w, CV_16UC1);
    for (int p = 0; p < w * h; ++p) {
      const double dz = z[p] * 0.004, code = 1000.0 * dz / (1.0 + 999.0 * dz);  // inverse of the decoding
      raw.at<uint16_t>(p / w, p % w) = static_cast<uint16_t>(std::lround(code * 65535.0));
    }
    raw.at<uint16_t>(0, 0) = 65535;  // sky
    WriteSingleChannelImage(sdir + "/depth/" + ZeroPad(frame_ids[i], 6) + ".png", raw);
    WriteRgbImage(sdir + "/color/" + ZeroPad(frame_ids[i], 6) + ".png", TestRgb(w, h, i));
  }
  WriteText(sdir + "/camera/split_1.json", cam.dump());
  WriteText(sdir + "/split_info.json", R"({"split": [[0, 1, 2], [10, 12, 14]]})");
  const DatasetPtr ds = Open("omniworld_game", dir.Sub("omni"), "train");
  ASSERT_EQ(ds->ListSequences(), (std::vector<std::string>{"b04f88d1f85a/split_0", "b04f88d1f85a/split_1"}));
  const SequencePtr seq = ds->OpenSequence("b04f88d1f85a/split_1");
  EXPECT_EQ(seq->record(2).name, "000014");
  ExpectFixtureFrames(*seq, truth, k, 1e-9, 3e-3);  // one code step is ~2.4 mm at 6 m
  EXPECT_EQ(seq->LoadFrame(0).depth.at<float>(0, 0), 0.0f);
  EXPECT_THROW(ds->OpenSequence("b04f88d1f85a/split_0"), InputError);  // its camera file is missing
}

// ---- MapFree -------------------------------------------------------------------------------

TEST(MapFree, FixtureW2cWxyzPosesAndIntrinsicsWithoutDepth) {
  TempDir dir;
  const std::string sdir = dir.Sub("mapfree/train/s00000");
  const std::vector<Rigid3> truth = FixturePoses();
  std::string poses = "# image qw qx qy qz tx ty tz\n", intr;
  for (int i = 0; i < 3; ++i) {
    const std::string name = "seq" + std::to_string(i == 0 ? 0 : 1) + "/frame_" + ZeroPad(i, 5) + ".jpg";
    const Rigid3 w2c = truth[i].Inverse();
    const Eigen::Vector4d q = QuaternionToWxyz(w2c.quaternion());
    poses += name + " " + Num(q[0]) + " " + Num(q[1]) + " " + Num(q[2]) + " " + Num(q[3]) + " " +
             Num(w2c.translation().x()) + " " + Num(w2c.translation().y()) + " " + Num(w2c.translation().z()) + "\n";
    intr += name + " 590 591 269.5 359.25 540 720\n";
    WriteRgbImage(sdir + "/" + name, TestRgb(54, 72, i));
  }
  WriteRgbImage(sdir + "/seq1/frame_00009.jpg", TestRgb(54, 72, 9));  // no pose: a hidden test query
  WriteText(sdir + "/poses.txt", poses);
  WriteText(sdir + "/intrinsics.txt", intr);
  const DatasetPtr ds = Open("mapfree", dir.Sub("mapfree"), "train");
  ASSERT_EQ(ds->ListSequences(), (std::vector<std::string>{"s00000/seq0", "s00000/seq1"}));
  const SequencePtr seq1 = ds->OpenSequence("s00000/seq1");
  ASSERT_EQ(seq1->size(), 2u);
  const Frame f = seq1->LoadFrame(1);
  ExpectPoseNear(f.world_from_cam, truth[2], 1e-9);
  EXPECT_EQ(f.intrinsics.cy, 359.25);
  EXPECT_TRUE(f.depth.empty());
  EXPECT_FALSE(ds->Info().has_depth);
  WriteText(sdir + "/poses.txt", "seq0/frame_00000.jpg 1 0 0 0 0 0\n");
  EXPECT_THROW(ds->OpenSequence("s00000/seq0"), InputError);  // 6 numbers instead of 7
}

// ---- DL3DV ---------------------------------------------------------------------------------

TEST(Dl3dv, FixtureNerfstudioOpenGlPosesAndDownsampledImages) {
  TempDir dir;
  const std::string sdir = dir.Sub("dl3dv/1K/0a1b2c");
  const PinholeIntrinsics k_full{60.0, 61.0, 31.5, 23.5};
  const std::vector<Rigid3> truth = FixturePoses();
  nlohmann::json j;
  j["fl_x"] = 60.0;
  j["fl_y"] = 61.0;
  j["cx"] = 31.5;
  j["cy"] = 23.5;
  j["w"] = 64;
  j["h"] = 48;
  j["k1"] = 0.0;
  j["frames"] = nlohmann::json::array();
  for (int i = 2; i >= 0; --i) {
    const std::string stem = "frame_" + ZeroPad(i + 1, 5);
    // OpenGL c2w by hand: camera y and z axes flipped.
    Eigen::Matrix4d gl = truth[i].Matrix();
    gl.col(1) = -gl.col(1);
    gl.col(2) = -gl.col(2);
    nlohmann::json f;
    f["file_path"] = "images/" + stem + ".png";
    f["transform_matrix"] = {{gl(0, 0), gl(0, 1), gl(0, 2), gl(0, 3)},
                             {gl(1, 0), gl(1, 1), gl(1, 2), gl(1, 3)},
                             {gl(2, 0), gl(2, 1), gl(2, 2), gl(2, 3)},
                             {0, 0, 0, 1}};
    j["frames"].push_back(f);
    WriteRgbImage(sdir + "/images_4/" + stem + ".png", TestRgb(32, 24, i));  // half size
  }
  WriteText(sdir + "/transforms.json", j.dump());
  const DatasetPtr ds = Open("dl3dv", dir.Sub("dl3dv"), "train", {"images=images_4"});
  ASSERT_EQ(ds->ListSequences(), std::vector<std::string>{"1K/0a1b2c"});
  const SequencePtr seq = ds->OpenSequence("1K/0a1b2c");
  ASSERT_EQ(seq->size(), 3u);
  EXPECT_EQ(seq->record(0).name, "frame_00001");
  const PinholeIntrinsics k = k_full.Scaled(0.5, 0.5);
  for (int i = 0; i < 3; ++i) {
    const Frame f = seq->LoadFrame(i);
    ExpectPoseNear(f.world_from_cam, truth[i], 1e-12);
    EXPECT_DOUBLE_EQ(f.intrinsics.fx, k.fx);
    EXPECT_DOUBLE_EQ(f.intrinsics.cy, k.cy);
    EXPECT_EQ(f.image.size(), cv::Size(32, 24));
  }
  // Without the images param the full-resolution folder is expected and missing.
  EXPECT_THROW(Open("dl3dv", dir.Sub("dl3dv"), "train")->OpenSequence("1K/0a1b2c"), InputError);
}

// ---- Aria Synthetic Environments ------------------------------------------------------------

TEST(Ase, FixtureFisheyeRayDistanceResampledToPinhole) {
  TempDir dir;
  const std::string sdir = dir.Sub("ase/17");
  const int n = 704;
  const Fisheye624 fisheye = AseRgbCalibration(n);
  const PinholeIntrinsics k{297.6375381033778, 297.6375381033778, 351.5, 351.5};
  const std::vector<Rigid3> truth = FixturePoses();
  const Rigid3 device_from_camera = AseDeviceFromRgbCamera();
  std::string csv =
      "graph_uid,tracking_timestamp_us,utc_timestamp_ns,tx_world_device,ty_world_device,"
      "tz_world_device,qx_world_device,qy_world_device,qz_world_device,qw_world_device\n";
  for (int i = 0; i < 3; ++i) {
    const Rigid3 world_from_device = truth[i] * device_from_camera.Inverse();
    const Eigen::Vector4d q = QuaternionToXyzw(world_from_device.quaternion());
    const Eigen::Vector3d t = world_from_device.translation();
    csv += "g," + std::to_string(100000 * i) + ",0," + Num(t.x()) + "," + Num(t.y()) + "," + Num(t.z()) + "," +
           Num(q[0]) + "," + Num(q[1]) + "," + Num(q[2]) + "," + Num(q[3]) + "\n";
    // Ray distance along every fisheye pixel's ray to the wall, in mm.
    cv::Mat depth(n, n, CV_16UC1);
    for (int v = 0; v < n; ++v) {
      for (int u = 0; u < n; ++u) {
        const Eigen::Vector3d ray = truth[i].rotation() * fisheye.Unproject(Eigen::Vector2d(u, v));
        const Eigen::Vector3d c = truth[i].translation();
        const double s = (kWall.d - kWall.n.dot(c)) / kWall.n.dot(ray);
        const double d = s > 0 ? (s * ray).norm() : 0.0;
        depth.at<uint16_t>(v, u) = static_cast<uint16_t>(std::min(65535.0, std::round(d * 1000.0)));
      }
    }
    WriteSingleChannelImage(sdir + "/depth/depth" + ZeroPad(i, 7) + ".png", depth);
    WriteRgbImage(sdir + "/rgb/vignette" + ZeroPad(i, 7) + ".jpg", cv::Mat(n, n, CV_8UC3, cv::Scalar(90, 160, 30)));
  }
  WriteText(sdir + "/trajectory.csv", csv);
  const DatasetPtr ds = Open("ase", dir.Sub("ase"), "train");
  const SequencePtr seq = ds->OpenSequence("17");
  EXPECT_DOUBLE_EQ(seq->record(2).timestamp, 0.2);
  // Nearest-neighbour depth resampling: half a fisheye pixel is ~1/600 rad, which moves the ray
  // distance by d tan(theta) / 600, up to ~4 cm at 7 m and 60 degrees off axis (0.6 %); the
  // probe near the centre is far tighter.
  ExpectFixtureFrames(*seq, truth, k, 1e-9, 0.05);
  const Frame f = seq->LoadFrame(1);
  ExpectDepthConsistent(f, PlanePoint(k, truth[1], 352.0, 352.0, kWall), 5e-3);
  EXPECT_NEAR(f.image.at<cv::Vec3b>(352, 352)[1], 160, 3);
  EXPECT_EQ(f.depth.at<float>(0, 0), 0.0f);  // the pinhole corner lies outside the fisheye's valid radius
  EXPECT_EQ(f.image.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
}

// ---- ScanNet++ (iPhone) --------------------------------------------------------------------

TEST(ScanNetPP, FixtureAlignedPoseAndRgbScaledToDepth) {
  TempDir dir;
  const std::string idir = dir.Sub("scannetpp/data/0a5c013435/iphone");
  const int w = 32, h = 24;                                 // depth resolution
  const PinholeIntrinsics k_rgb{120.0, 121.0, 64.0, 48.0};  // at 4x (128x96) RGB
  const PinholeIntrinsics k{30.0, 30.25, 16.0, 12.0};       // K * (32 / 128)
  const std::vector<Rigid3> truth = FixturePoses();
  nlohmann::json j;
  for (int i = 0; i < 3; ++i) {
    const std::string key = "frame_" + ZeroPad(10 * i, 6);
    const Eigen::Matrix4d m = truth[i].Matrix();
    j[key]["intrinsic"] = {{k_rgb.fx, 0, k_rgb.cx}, {0, k_rgb.fy, k_rgb.cy}, {0, 0, 1}};
    j[key]["aligned_pose"] = {{m(0, 0), m(0, 1), m(0, 2), m(0, 3)},
                              {m(1, 0), m(1, 1), m(1, 2), m(1, 3)},
                              {m(2, 0), m(2, 1), m(2, 2), m(2, 3)},
                              {0, 0, 0, 1}};
    j[key]["pose"] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};  // raw ARKit: not used
    j[key]["timestamp"] = 0.5 * i;
    WriteRgbImage(idir + "/rgb/" + key + ".jpg", TestRgb(4 * w, 4 * h, i));
    WriteSingleChannelImage(idir + "/depth/" + key + ".png",
                            Uint16Depth(PlaneDepth(k, truth[i], w, h, kWall), w, h, 1e-3));
  }
  j["frame_000040"] = j["frame_000000"];  // no image files: skipped
  WriteText(idir + "/pose_intrinsic_imu.json", j.dump());
  const DatasetPtr ds = Open("scannetpp", dir.Sub("scannetpp"), "train");
  ASSERT_EQ(ds->ListSequences(), std::vector<std::string>{"0a5c013435"});
  const SequencePtr seq = ds->OpenSequence("0a5c013435");
  EXPECT_EQ(seq->record(1).name, "frame_000010");
  EXPECT_DOUBLE_EQ(seq->record(2).timestamp, 1.0);
  ExpectFixtureFrames(*seq, truth, k, 1e-12, 6e-4);
  EXPECT_EQ(seq->LoadFrame(0).image.size(), cv::Size(w, h));
}

}  // namespace
}  // namespace rrr
