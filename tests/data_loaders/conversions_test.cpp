// Tests of data_loaders/conversions against analytic values and the real HyperSim HDF5 samples.
#include "data_loaders/conversions.h"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {

const std::string kSamples = std::string(RRR_TEST_DATA_DIR) + "/samples";

TEST(Conversions, Uint16UnitsAndInvalidCodes) {
  cv::Mat raw = (cv::Mat_<uint16_t>(1, 5) << 0, 1000, 5000, 65535, 256);
  cv::Mat mm = DepthFromUint16(raw, kMillimetre, {65535});
  EXPECT_FLOAT_EQ(mm.at<float>(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(mm.at<float>(0, 1), 1.0f);
  EXPECT_FLOAT_EQ(mm.at<float>(0, 2), 5.0f);
  EXPECT_FLOAT_EQ(mm.at<float>(0, 3), 0.0f);  // 7-Scenes invalid code
  cv::Mat tum = DepthFromUint16(raw, kTumDepthUnit);
  EXPECT_FLOAT_EQ(tum.at<float>(0, 2), 1.0f);
  EXPECT_FLOAT_EQ(tum.at<float>(0, 3), 65535.0f / 5000.0f);
  cv::Mat kitti = DepthFromUint16(raw, kKittiDepthUnit);
  EXPECT_FLOAT_EQ(kitti.at<float>(0, 4), 1.0f);
  cv::Mat cm = DepthFromUint16(raw, kCentimetre, {65535});
  EXPECT_FLOAT_EQ(cm.at<float>(0, 1), 10.0f);
  cv::Mat sky = MaskOfUint16Code(raw, 65535);
  EXPECT_EQ(sky.at<uint8_t>(0, 3), 255);
  EXPECT_EQ(sky.at<uint8_t>(0, 1), 0);
  EXPECT_THROW(DepthFromUint16(cv::Mat(2, 2, CV_8UC1), kMillimetre, {}, "x.png"), InputError);
}

TEST(Conversions, Float16BitsRoundTripAndKnownPatterns) {
  // 0x3C00 = 1.0, 0x4000 = 2.0, 0x3800 = 0.5, 0x7C00 = +inf (-> invalid 0), 0xBC00 = -1 (-> 0).
  cv::Mat raw = (cv::Mat_<uint16_t>(1, 5) << 0x3C00, 0x4000, 0x3800, 0x7C00, 0xBC00);
  cv::Mat d = DepthFromFloat16Bits(raw);
  EXPECT_FLOAT_EQ(d.at<float>(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(d.at<float>(0, 1), 2.0f);
  EXPECT_FLOAT_EQ(d.at<float>(0, 2), 0.5f);
  EXPECT_FLOAT_EQ(d.at<float>(0, 3), 0.0f);
  EXPECT_FLOAT_EQ(d.at<float>(0, 4), 0.0f);
  EXPECT_FLOAT_EQ(DepthFromFloat16Bits(raw, 2.0).at<float>(0, 2), 1.0f);
  cv::Mat depth = (cv::Mat_<float>(1, 3) << 1.5f, 3.25f, 10.0f);
  cv::Mat back = DepthFromFloat16Bits(Float16BitsFromDepth(depth));
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(back.at<float>(0, i), depth.at<float>(0, i));
  EXPECT_EQ(Float16BitsFromDepth(depth).at<uint16_t>(0, 0), 0x3E00);  // 1.5 in binary16
}

TEST(Conversions, RayDistanceToZDepth) {
  PinholeIntrinsics k{100, 100, 2, 1};
  cv::Mat dist(3, 5, CV_32FC1, cv::Scalar(10.0f));
  cv::Mat z = ZDepthFromRayDistanceMap(dist, k);
  EXPECT_FLOAT_EQ(z.at<float>(1, 2), 10.0f);  // principal point: ray = optical axis
  const double x = (4 - 2) / 100.0, y = (0 - 1) / 100.0;
  EXPECT_NEAR(z.at<float>(0, 4), 10.0 / std::sqrt(1 + x * x + y * y), 1e-5);
  // HyperSim convention: pixel centres.
  cv::Mat zc = ZDepthFromRayDistanceMap(dist, k, 0.5);
  const double xc = (1.5 - 2) / 100.0, yc = (0.5 - 1) / 100.0;
  EXPECT_NEAR(zc.at<float>(0, 1), 10.0 / std::sqrt(1 + xc * xc + yc * yc), 1e-5);
  dist.at<float>(0, 0) = NAN;
  EXPECT_EQ(ZDepthFromRayDistanceMap(dist, k).at<float>(0, 0), 0.0f);
}

TEST(Conversions, DisparityAndRange) {
  cv::Mat disp = (cv::Mat_<float>(1, 4) << 10.0f, 0.0f, NAN, 65.0f);
  cv::Mat d = DepthFromDisparity(disp, 1000.0 * 0.065);
  EXPECT_FLOAT_EQ(d.at<float>(0, 0), 6.5f);
  EXPECT_EQ(d.at<float>(0, 1), 0.0f);
  EXPECT_EQ(d.at<float>(0, 2), 0.0f);
  EXPECT_FLOAT_EQ(d.at<float>(0, 3), 1.0f);
  ZeroDepthOutsideRange(d, 0.001, 5.0);
  EXPECT_EQ(d.at<float>(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(d.at<float>(0, 3), 1.0f);
}

// A camera 2 m along +x of the world, looking at the origin, with world +z up.
Rigid3 LookAtOriginFromPlusX() {
  // OpenCV axes: z forward = -x_world, y down = -z_world, x right = z_fwd cross... compute.
  const Eigen::Vector3d forward(-1, 0, 0), down(0, 0, -1);
  const Eigen::Vector3d right = down.cross(forward);
  Eigen::Matrix3d r;
  r.col(0) = right;
  r.col(1) = down;
  r.col(2) = forward;
  return Rigid3(r, Eigen::Vector3d(2, 0, 0));
}

TEST(Conversions, OpenGlToOpenCvKeepsViewingDirection) {
  const Rigid3 cv_pose = LookAtOriginFromPlusX();
  // The same camera in OpenGL axes: x right, y up (= -down), z backward (= -forward).
  Eigen::Matrix3d gl = cv_pose.rotation();
  gl.col(1) = -gl.col(1);
  gl.col(2) = -gl.col(2);
  const Rigid3 back = OpenCvFromOpenGlCamera(Rigid3(gl, cv_pose.translation()));
  EXPECT_TRUE(back.rotation().isApprox(cv_pose.rotation(), 1e-12));
  // The world origin projects to the image centre: it is straight ahead (+z) at 2 m.
  const Eigen::Vector3d origin_in_cam = back.Inverse() * Eigen::Vector3d::Zero();
  EXPECT_NEAR(origin_in_cam.z(), 2.0, 1e-12);
  EXPECT_NEAR(origin_in_cam.head<2>().norm(), 0.0, 1e-12);
}

TEST(Conversions, ExtrinsicToPose) {
  const Rigid3 pose = LookAtOriginFromPlusX();
  const Rigid3 back = WorldFromCamFromExtrinsic(pose.Inverse());
  EXPECT_TRUE(back.Matrix().isApprox(pose.Matrix(), 1e-12));
  EXPECT_NEAR((back.translation() - Eigen::Vector3d(2, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(Conversions, NedBodyToOpenCv) {
  // Identity NED body pose: body looks along world +x (north), right = +y (east), down = +z.
  const Rigid3 cam = OpenCvFromNedCamera(Rigid3::Identity());
  EXPECT_TRUE(cam.rotation().col(2).isApprox(Eigen::Vector3d(1, 0, 0)));  // z forward = north
  EXPECT_TRUE(cam.rotation().col(0).isApprox(Eigen::Vector3d(0, 1, 0)));  // x right = east
  EXPECT_TRUE(cam.rotation().col(1).isApprox(Eigen::Vector3d(0, 0, 1)));  // y down = down
  EXPECT_NEAR(cam.rotation().determinant(), 1.0, 1e-12);
  // The procedure of the TartanAir preprocessing: invert, permute rows [1, 2, 0], invert back.
  const Rigid3 body(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.2, 0.9).normalized())),
                    Eigen::Vector3d(1, 2, 3));
  Eigen::Matrix4d w2c = body.Inverse().Matrix();
  Eigen::Matrix4d permuted = w2c;
  permuted.row(0) = w2c.row(1);
  permuted.row(1) = w2c.row(2);
  permuted.row(2) = w2c.row(0);
  const Rigid3 expected = Rigid3::FromMatrix(permuted).Inverse();
  EXPECT_TRUE(OpenCvFromNedCamera(body).Matrix().isApprox(expected.Matrix(), 1e-12));
}

TEST(Conversions, PyTorch3DCameraAndNdcIntrinsics) {
  // Build a PyTorch3D camera from a known OpenCV pose and check that the conversion recovers it:
  // X_cam_p3d = X_world R + T, with p3d axes (-x_cv, -y_cv, z_cv).
  const Rigid3 pose = LookAtOriginFromPlusX();
  const Rigid3 w2c = pose.Inverse();
  Eigen::Matrix3d flip = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  const Eigen::Matrix3d r_p3d_colvec = flip * w2c.rotation();  // X_cam = r X_world + t
  const Eigen::Vector3d t_p3d = flip * w2c.translation();
  const Rigid3 back = WorldFromCamFromPyTorch3D(r_p3d_colvec.transpose(), t_p3d);
  EXPECT_TRUE(back.Matrix().isApprox(pose.Matrix(), 1e-12));

  // 400x300 image, isotropic NDC: s = 150.
  PinholeIntrinsics k = IntrinsicsFromPyTorch3DNdc({2.0, 2.0}, {0.1, -0.2}, 400, 300, "ndc_isotropic");
  EXPECT_DOUBLE_EQ(k.fx, 300.0);
  EXPECT_DOUBLE_EQ(k.fy, 300.0);
  EXPECT_DOUBLE_EQ(k.cx, 200.0 - 15.0);
  EXPECT_DOUBLE_EQ(k.cy, 150.0 + 30.0);
  PinholeIntrinsics kb = IntrinsicsFromPyTorch3DNdc({2.0, 2.0}, {0.0, 0.0}, 400, 300, "ndc_norm_image_bounds");
  EXPECT_DOUBLE_EQ(kb.fx, 400.0);
  EXPECT_DOUBLE_EQ(kb.fy, 300.0);
  EXPECT_THROW(IntrinsicsFromPyTorch3DNdc({1, 1}, {0, 0}, 4, 3, "screen", "ann.jgz"), InputError);
}

TEST(Conversions, SintelDptAndCamRoundTripAndRejectCorruptFiles) {
  testing::TempDir dir;
  cv::Mat depth = (cv::Mat_<float>(2, 3) << 1, 2, 3, 4, 5, 6);
  WriteSintelDepth(dir.Sub("a.dpt"), depth);
  // Byte layout: tag, width 3, height 2, then data.
  const std::string bytes = ReadFileToString(dir.Sub("a.dpt"));
  ASSERT_EQ(bytes.size(), 12u + 24u);
  float tag;
  int32_t w, h;
  std::memcpy(&tag, bytes.data(), 4);
  std::memcpy(&w, bytes.data() + 4, 4);
  std::memcpy(&h, bytes.data() + 8, 4);
  EXPECT_EQ(tag, 202021.25f);
  EXPECT_EQ(w, 3);
  EXPECT_EQ(h, 2);
  cv::Mat back = ReadSintelDepth(dir.Sub("a.dpt"));
  ASSERT_EQ(back.rows, 2);
  ASSERT_EQ(back.cols, 3);
  EXPECT_FLOAT_EQ(back.at<float>(1, 2), 6.0f);
  WriteFileAtomic(dir.Sub("short.dpt"), bytes.substr(0, bytes.size() - 4));
  EXPECT_THROW(ReadSintelDepth(dir.Sub("short.dpt")), InputError);
  WriteFileAtomic(dir.Sub("tag.dpt"), std::string(36, '\0'));
  EXPECT_THROW(ReadSintelDepth(dir.Sub("tag.dpt")), InputError);

  SintelCamera cam;
  cam.K << 1120, 0, 511.5, 0, 1120, 217.5, 0, 0, 1;
  cam.cam_from_world = LookAtOriginFromPlusX().Inverse();
  WriteSintelCamera(dir.Sub("a.cam"), cam);
  EXPECT_EQ(ReadFileToString(dir.Sub("a.cam")).size(), 4u + 21u * 8u);
  const SintelCamera read = ReadSintelCamera(dir.Sub("a.cam"));
  EXPECT_TRUE(read.K.isApprox(cam.K));
  EXPECT_TRUE(WorldFromCamFromExtrinsic(read.cam_from_world).Matrix().isApprox(LookAtOriginFromPlusX().Matrix()));
}

TEST(Conversions, RawFloatDepthChecksSize) {
  testing::TempDir dir;
  const float values[6] = {1.5f, 0.0f, INFINITY, 2.0f, 3.0f, 4.0f};
  WriteFileAtomic(dir.Sub("DSC_0001.JPG"), std::string(reinterpret_cast<const char*>(values), sizeof(values)));
  cv::Mat d = ReadRawFloat32Depth(dir.Sub("DSC_0001.JPG"), 3, 2);
  EXPECT_FLOAT_EQ(d.at<float>(0, 0), 1.5f);
  EXPECT_EQ(d.at<float>(0, 2), 0.0f);  // inf = invalid
  EXPECT_FLOAT_EQ(d.at<float>(1, 2), 4.0f);
  EXPECT_THROW(ReadRawFloat32Depth(dir.Sub("DSC_0001.JPG"), 4, 2), InputError);
}

TEST(Conversions, Hdf5RoundTripAndErrors) {
  testing::TempDir dir;
  WriteHdf5Dataset(dir.Sub("d.dsp5"), "disparity", {2, 3}, {1, 2, 3, 4, 5, 6});
  const Hdf5Array a = ReadHdf5Dataset(dir.Sub("d.dsp5"), "disparity");
  ASSERT_EQ(a.shape, (std::vector<int64_t>{2, 3}));
  EXPECT_DOUBLE_EQ(a.values[4], 5.0);
  cv::Mat m = Hdf5ArrayToMat(a, "d.dsp5");
  EXPECT_FLOAT_EQ(m.at<float>(1, 1), 5.0f);
  EXPECT_THROW(ReadHdf5Dataset(dir.Sub("d.dsp5"), "dataset"), InputError);
  WriteFileAtomic(dir.Sub("not.hdf5"), "plain text");
  EXPECT_THROW(ReadHdf5Dataset(dir.Sub("not.hdf5"), "dataset"), InputError);
  EXPECT_THROW(ReadHdf5Dataset(dir.Sub("missing.hdf5"), "dataset"), InputError);
}

TEST(Conversions, RealHyperSimDepthAndCameraFiles) {
  const std::string scene = kSamples + "/hypersim/ai_037_002";
  const Hdf5Array depth =
      ReadHdf5Dataset(scene + "/images/scene_cam_00_geometry_hdf5/frame.0000.depth_meters.hdf5", "dataset");
  ASSERT_EQ(depth.shape, (std::vector<int64_t>{768, 1024}));  // 1024x768 per the camera CSV
  int finite = 0;
  double lo = 1e9, hi = 0;
  for (double v : depth.values) {
    if (!std::isfinite(v)) continue;
    ++finite;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_GT(finite, 0.9 * depth.size());
  EXPECT_GT(lo, 0.05);  // an indoor scene: ray distances from centimetres to tens of metres
  EXPECT_LT(hi, 100.0);

  const Hdf5Array rot = ReadHdf5Dataset(scene + "/_detail/cam_00/camera_keyframe_orientations.hdf5", "dataset");
  const Hdf5Array pos = ReadHdf5Dataset(scene + "/_detail/cam_00/camera_keyframe_positions.hdf5", "dataset");
  ASSERT_EQ(rot.shape.size(), 3u);
  EXPECT_EQ(rot.shape[1], 3);
  EXPECT_EQ(rot.shape[2], 3);
  ASSERT_EQ(pos.shape.size(), 2u);
  EXPECT_EQ(pos.shape[0], rot.shape[0]);
  EXPECT_EQ(pos.shape[1], 3);
  for (int64_t i = 0; i < rot.shape[0]; ++i) {
    Eigen::Matrix3d r;
    for (int j = 0; j < 9; ++j) r(j / 3, j % 3) = rot.values[i * 9 + j];
    EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-5) << "frame " << i;
    EXPECT_NEAR(r.determinant(), 1.0, 1e-5);
    // Converted to OpenCV axes, still a rotation.
    EXPECT_NEAR(OpenCvFromOpenGlCamera(Rigid3(r, Eigen::Vector3d::Zero())).rotation().determinant(), 1.0, 1e-5);
  }
}

}  // namespace
}  // namespace rrr
