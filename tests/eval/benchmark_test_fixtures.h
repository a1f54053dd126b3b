// tests/eval/benchmark_test_fixtures: tiny native-format datasets (TUM / Bonn, ScanNet, Sintel)
// and per-frame predictions (camera/NNNNNN.npz, depth/NNNNNN.npy) for the benchmark-runner tests.
#pragma once

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "data_loaders/conversions.h"
#include "data_loaders/readers/reader_util.h"
#include "rrr/core/file_util.h"
#include "rrr/io/colmap_model.h"
#include "rrr/io/npy.h"
#include "rrr/io/npz.h"
#include "rrr/io/text_format.h"
#include "rrr/io/trajectory_io.h"

namespace rrr::testing {

constexpr int kW = 8, kH = 6;

// A curved, rotating camera path (non-degenerate for Umeyama).
inline Rigid3 GtPose(int i) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d(0.2, 1.0, -0.3).normalized()));
  return Rigid3(q.toRotationMatrix(), Eigen::Vector3d(std::cos(0.3 * i), 0.5 * std::sin(0.3 * i), 0.1 * i));
}

inline cv::Mat Rgb() { return cv::Mat(kH, kW, CV_8UC3, cv::Scalar(10, 100, 200)); }
inline cv::Mat Depth16(uint16_t v) { return cv::Mat(kH, kW, CV_16UC1, cv::Scalar(v)); }

inline void WriteText(const std::string& path, const std::string& text) {
  CreateDirectories(std::filesystem::path(path).parent_path().string());
  WriteFileAtomic(path, text);
}

// A 64 x 48 RGB image that changes with `i` (moving gradients and a bright square), so a network
// sees different frames (the constant Rgb() gives every frame the same output).
inline cv::Mat TexturedRgb(int i) {
  cv::Mat m(48, 64, CV_8UC3);
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) {
      const bool square = std::abs(c - 20 - 3 * i) < 6 && std::abs(r - 24) < 6;
      m.at<cv::Vec3b>(r, c) =
          square ? cv::Vec3b(250, 250, 250)
                 : cv::Vec3b(static_cast<uint8_t>((4 * c + 7 * i) % 256), static_cast<uint8_t>((5 * r + 11 * i) % 256),
                             static_cast<uint8_t>((2 * (r + c) + 13 * i) % 256));
    }
  }
  return m;
}

// TUM native layout: rgb.txt / depth.txt / groundtruth.txt, 30 Hz, `frames` frames; with
// `textured` the images are TexturedRgb(i) (64 x 48, depth maps the same size).
inline void WriteTumSequence(const std::string& dir, int frames, uint16_t depth_base = 5000, bool textured = false) {
  std::string rgb, depth;
  Trajectory gt;
  for (int i = 0; i < frames; ++i) {
    const double t = 100.0 + i / 30.0;
    const std::string stamp = FormatDouble(t);
    rgb += stamp + " rgb/" + stamp + ".png\n";
    depth += stamp + " depth/" + stamp + ".png\n";
    WriteRgbImage(dir + "/rgb/" + stamp + ".png", textured ? TexturedRgb(i) : Rgb());
    const cv::Mat depth = Depth16(static_cast<uint16_t>(depth_base + 100 * i));
    cv::Mat big;
    if (textured) cv::resize(depth, big, cv::Size(64, 48), 0, 0, cv::INTER_NEAREST);
    WriteSingleChannelImage(dir + "/depth/" + stamp + ".png", textured ? big : depth);
    gt.Append(t + 0.001, GtPose(i));
  }
  WriteText(dir + "/rgb.txt", rgb);
  WriteText(dir + "/depth.txt", depth);
  WriteTumTrajectory(dir + "/groundtruth.txt", gt);
}

inline std::string MatrixText(const Eigen::Matrix4d& m) {
  std::string s;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) s += FormatDouble(m(r, c)) + (c < 3 ? " " : "\n");
  }
  return s;
}

// ScanNet SensReader export: color/, depth/, pose/ per frame id, intrinsic/intrinsic_depth.txt.
inline void WriteScanNetScene(const std::string& scene, int frames) {
  Eigen::Matrix4d k = Eigen::Matrix4d::Identity();
  k(0, 0) = 577.6, k(1, 1) = 578.7, k(0, 2) = 318.9, k(1, 2) = 242.7;
  WriteText(scene + "/intrinsic/intrinsic_depth.txt", MatrixText(k));
  for (int i = 0; i < frames; ++i) {
    WriteRgbImage(scene + "/color/" + std::to_string(i) + ".jpg", Rgb());
    WriteSingleChannelImage(scene + "/depth/" + std::to_string(i) + ".png", Depth16(1000));
    WriteText(scene + "/pose/" + std::to_string(i) + ".txt", MatrixText(GtPose(i).Matrix()));
  }
}

// Sintel: final/<seq>/frame_NNNN.png, depth/<seq>/*.dpt, camdata_left/<seq>/*.cam (w2c); with
// `textured` 64 x 48 TexturedRgb images and depth maps.
inline void WriteSintelSequence(const std::string& root, const std::string& seq, int frames, bool textured = false) {
  CreateDirectories(root + "/depth/" + seq);
  CreateDirectories(root + "/camdata_left/" + seq);
  for (int i = 1; i <= frames; ++i) {
    const std::string stem = "frame_" + ZeroPad(i, 4);
    WriteRgbImage(root + "/final/" + seq + "/" + stem + ".png", textured ? TexturedRgb(i) : Rgb());
    WriteSintelDepth(root + "/depth/" + seq + "/" + stem + ".dpt",
                     cv::Mat(textured ? 48 : kH, textured ? 64 : kW, CV_32FC1, cv::Scalar(2.0f + 0.5f * i)));
    SintelCamera cam;
    cam.K << 1120.0, 0, 511.5, 0, 1120.0, 217.5, 0, 0, 1;
    cam.cam_from_world = GtPose(i - 1).Inverse();
    WriteSintelCamera(root + "/camdata_left/" + seq + "/" + stem + ".cam", cam);
  }
}

// A smooth, non-planar depth surface in millimetres at pixel (u, v) of frame i (for the
// point-map fixtures: curved so that normals and ICP have something to work with).
inline uint16_t SurfaceDepthMm(int u, int v, int i) {
  return static_cast<uint16_t>(2000 + 300 * std::sin(0.02 * u + 0.3 * i) + 200 * std::cos(0.025 * v));
}
inline cv::Mat SurfaceDepth16(int width, int height, int i) {
  cv::Mat d(height, width, CV_16UC1);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) d.at<uint16_t>(v, u) = SurfaceDepthMm(u, v, i);
  }
  return d;
}

// 7-Scenes: <scene>/TestSplit.txt ("sequence<N>") and <scene>/seq-0N/frame-NNNNNN.{color.png,
// depth.proj.png, pose.txt} (mm depth, c2w pose), `width` x `height` images.
inline void WriteSevenScenesSequence(const std::string& root, const std::string& scene, int seq, int frames, int width,
                                     int height) {
  WriteText(root + "/" + scene + "/TestSplit.txt", "sequence" + std::to_string(seq) + "\n");
  const std::string dir = root + "/" + scene + "/seq-" + ZeroPad(seq, 2);
  for (int i = 0; i < frames; ++i) {
    const std::string stem = dir + "/frame-" + ZeroPad(i, 6);
    cv::Mat rgb;
    cv::resize(TexturedRgb(i), rgb, cv::Size(width, height), 0, 0, cv::INTER_NEAREST);
    WriteRgbImage(stem + ".color.png", rgb);
    WriteSingleChannelImage(stem + ".depth.proj.png", SurfaceDepth16(width, height, i));
    WriteText(stem + ".pose.txt", MatrixText(GtPose(i).Matrix()));
  }
}

// NRGBD: <scene>/images/img<i>.png, depth/depth<i>.png (mm), poses.txt (c2w, OpenGL axes).
inline void WriteNrgbdScene(const std::string& dir, int frames, int width, int height) {
  std::string poses;
  for (int i = 0; i < frames; ++i) {
    cv::Mat rgb;
    cv::resize(TexturedRgb(i), rgb, cv::Size(width, height), 0, 0, cv::INTER_NEAREST);
    WriteRgbImage(dir + "/images/img" + std::to_string(i) + ".png", rgb);
    WriteSingleChannelImage(dir + "/depth/depth" + std::to_string(i) + ".png", SurfaceDepth16(width, height, i));
    Eigen::Matrix4d gl = GtPose(i).Matrix();
    gl.col(1) = -gl.col(1);
    gl.col(2) = -gl.col(2);
    poses += MatrixText(gl);
  }
  WriteText(dir + "/poses.txt", poses);
}

// DL3DV-Benchmark: <scene>/transforms.json (nerfstudio, OpenGL c2w) + images/frame_NNNNN.png.
inline void WriteDl3dvScene(const std::string& dir, int frames) {
  std::string json = "{\"fl_x\": 40.0, \"fl_y\": 40.0, \"cx\": 4.0, \"cy\": 3.0, \"w\": 8, \"h\": 6, \"frames\": [";
  for (int i = 0; i < frames; ++i) {
    Eigen::Matrix4d gl = GtPose(i).Matrix();
    gl.col(1) = -gl.col(1);
    gl.col(2) = -gl.col(2);
    const std::string file = "images/frame_" + ZeroPad(i + 1, 5) + ".png";
    json += std::string(i ? ", " : "") + "{\"file_path\": \"" + file + "\", \"transform_matrix\": [";
    for (int r = 0; r < 4; ++r) {
      json += std::string(r ? ", " : "") + "[";
      for (int c = 0; c < 4; ++c) json += (c ? ", " : "") + FormatDouble(gl(r, c));
      json += "]";
    }
    json += "]}";
    WriteRgbImage(dir + "/" + file, Rgb());
  }
  WriteText(dir + "/transforms.json", json + "]}");
}

// ETH3D: <scene>/dslr_calibration_jpg/{cameras,images,points3D}.txt, images/dslr_images/*.JPG,
// ground_truth_depth/dslr_images/*.JPG (raw float32).
inline void WriteEth3dScene(const std::string& scene, int images) {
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

// camera/NNNNNN.npz with `pose` (float64 keeps ideal predictions exact; float32 as rrr writes).
inline void WritePrediction(const std::string& dir, const std::vector<Rigid3>& poses, bool float64) {
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> m = poses[i].Matrix();
    std::map<std::string, NpyArray> arrays;
    if (float64) {
      arrays["pose"] = MakeNpyFloat64({4, 4}, m.data());
    } else {
      const Eigen::Matrix<float, 4, 4, Eigen::RowMajor> f = m.cast<float>();
      arrays["pose"] = MakeNpyFloat32({4, 4}, f.data());
    }
    const Eigen::Matrix<float, 3, 3, Eigen::RowMajor> k = Eigen::Matrix3f::Identity();
    arrays["intrinsics"] = MakeNpyFloat32({3, 3}, k.data());
    CreateDirectories(dir + "/camera");
    WriteNpz(dir + "/camera/" + ZeroPad(static_cast<long long>(i), 6) + ".npz", arrays);
  }
}

// The pose of GT frame `frame` moved by a Sim(3) and a small deterministic wobble.
inline Rigid3 NoisyPose(int frame, double wobble) {
  const Rigid3 g = GtPose(frame);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t =
      2.5 * (r * g.translation()) + Eigen::Vector3d(1, -2, 0.5) +
      wobble * Eigen::Vector3d(std::sin(7.0 * frame), std::cos(5.0 * frame), std::sin(3.0 * frame));
  const Eigen::Matrix3d jitter =
      Eigen::AngleAxisd(wobble * std::sin(2.0 * frame), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return Rigid3(r * g.rotation() * jitter, t);
}

// depth/NNNNNN.npy, float32, one map per entry.
inline void WriteDepthPrediction(const std::string& dir, const std::vector<cv::Mat>& maps) {
  CreateDirectories(dir + "/depth");
  for (std::size_t i = 0; i < maps.size(); ++i) {
    cv::Mat m = maps[i].isContinuous() ? maps[i] : maps[i].clone();
    WriteNpy(dir + "/depth/" + ZeroPad(static_cast<long long>(i), 6) + ".npy",
             MakeNpyFloat32({m.rows, m.cols}, m.ptr<float>()));
  }
}

}  // namespace rrr::testing
