// rrr/export/pictures: see pictures.h.
#include "rrr/export/pictures.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/export/output_folder.h"
#include "rrr/geometry/alignment.h"
#include "rrr/io/image_io.h"
#include "rrr/io/trajectory_io.h"

namespace rrr {
namespace fs = std::filesystem;

namespace {

// The value at quantile q of `values` (not empty).
float Quantile(std::vector<float> values, double q) {
  const size_t at = static_cast<size_t>(q * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(at), values.end());
  return values[at];
}

// `values` mapped linearly from [lo, hi] onto viridis; NaN is black.
Image8 Viridis(const std::vector<float>& values, int width, int height, float lo, float hi) {
  cv::Mat grey(height, width, CV_8UC1), bgr, rgb;
  const float span = hi > lo ? hi - lo : 1.0f;
  cv::Mat invalid(height, width, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const float x = values[static_cast<size_t>(v) * width + u];
      if (!std::isfinite(x)) {
        invalid.at<uint8_t>(v, u) = 255;
        grey.at<uint8_t>(v, u) = 0;
        continue;
      }
      grey.at<uint8_t>(v, u) = static_cast<uint8_t>(std::lround(255.0f * std::clamp((x - lo) / span, 0.0f, 1.0f)));
    }
  }
  cv::applyColorMap(grey, bgr, cv::COLORMAP_VIRIDIS);
  bgr.setTo(cv::Scalar(0, 0, 0), invalid);
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  Image8 out(width, height, 3);
  for (int v = 0; v < height; ++v) std::copy_n(rgb.ptr<uint8_t>(v), static_cast<size_t>(width) * 3, out.Row(v));
  return out;
}

}  // namespace

Image8 DepthPicture(const float* depth, int width, int height) {
  const size_t n = static_cast<size_t>(width) * height;
  std::vector<float> inverse(n, std::nanf(""));
  std::vector<float> valid;
  for (size_t p = 0; p < n; ++p) {
    if (depth[p] > 0.0f && std::isfinite(depth[p])) valid.push_back(inverse[p] = 1.0f / depth[p]);
  }
  if (valid.empty()) return Viridis(inverse, width, height, 0.0f, 1.0f);
  return Viridis(inverse, width, height, Quantile(valid, 0.02), Quantile(valid, 0.98));
}

Image8 ConfidencePicture(const float* confidence, int width, int height) {
  const size_t n = static_cast<size_t>(width) * height;
  std::vector<float> log_conf(n, std::nanf(""));
  std::vector<float> valid;
  for (size_t p = 0; p < n; ++p) {
    if (confidence[p] > 0.0f && std::isfinite(confidence[p])) valid.push_back(log_conf[p] = std::log(confidence[p]));
  }
  if (valid.empty()) return Viridis(log_conf, width, height, 0.0f, 1.0f);
  return Viridis(log_conf, width, height, 0.0f, std::max(Quantile(valid, 0.98), 1e-6f));
}

Image8 TrajectoryPicture(const TrajectoryPictureInput& in) {
  const int panel = 640, margin = 48, title_height = 60;
  cv::Mat canvas(panel + title_height, 2 * panel, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar estimate(180, 90, 20), truth(150, 150, 150), keyframe(40, 160, 40), rejected(30, 30, 220),
      ink(30, 30, 30);  // BGR
  cv::putText(canvas, in.title, {12, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, ink, 1, cv::LINE_AA);
  // Two views: (x, z) from above (y points down in OpenCV axes) and (z, -y) from the side.
  struct View {
    const char* name;
    std::function<Eigen::Vector2d(const Eigen::Vector3d&)> project;
  };
  const View views[2] = {
      {"top: x right, z up", [](const Eigen::Vector3d& p) { return Eigen::Vector2d(p.x(), p.z()); }},
      {"side: z right, -y up", [](const Eigen::Vector3d& p) { return Eigen::Vector2d(p.z(), -p.y()); }}};
  for (int k = 0; k < 2; ++k) {
    const View& view = views[k];
    const int left = k * panel;
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const auto* set : {&in.centres, &in.ground_truth}) {
      for (const Eigen::Vector3d& p : *set) {
        const Eigen::Vector2d q = view.project(p);
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
      }
    }
    if (in.centres.empty()) lo = hi = Eigen::Vector2d::Zero();
    const double extent = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1e-9});
    const double scale = (panel - 2 * margin) / extent;
    const Eigen::Vector2d centre = 0.5 * (lo + hi);
    auto pixel = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector2d q = (view.project(p) - centre) * scale;
      return cv::Point(left + panel / 2 + static_cast<int>(std::lround(q.x())),
                       title_height + panel / 2 - static_cast<int>(std::lround(q.y())));
    };
    cv::rectangle(canvas, {left + 8, title_height + 4}, {left + panel - 8, title_height + panel - 8}, ink, 1);
    cv::putText(canvas, view.name, {left + 16, title_height + 24}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
    char bar[64];
    std::snprintf(bar, sizeof(bar), "%.3g units", 0.25 * extent);
    const int bar_pixels = static_cast<int>(std::lround(0.25 * extent * scale));
    cv::line(canvas, {left + 16, title_height + panel - 24}, {left + 16 + bar_pixels, title_height + panel - 24}, ink,
             2);
    cv::putText(canvas, bar, {left + 24 + bar_pixels, title_height + panel - 19}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink,
                1, cv::LINE_AA);
    for (size_t i = 1; i < in.ground_truth.size(); ++i) {
      cv::line(canvas, pixel(in.ground_truth[i - 1]), pixel(in.ground_truth[i]), truth, 2, cv::LINE_AA);
    }
    for (size_t i = 1; i < in.centres.size(); ++i) {
      cv::line(canvas, pixel(in.centres[i - 1]), pixel(in.centres[i]), estimate, 2, cv::LINE_AA);
    }
    for (size_t i : in.keyframes) {
      if (i < in.centres.size()) cv::circle(canvas, pixel(in.centres[i]), 4, keyframe, cv::FILLED, cv::LINE_AA);
    }
    for (size_t i : in.rejected_after) {
      if (i >= in.centres.size()) continue;
      const cv::Point p = pixel(in.centres[i]);
      cv::line(canvas, p + cv::Point(-5, -5), p + cv::Point(5, 5), rejected, 2, cv::LINE_AA);
      cv::line(canvas, p + cv::Point(-5, 5), p + cv::Point(5, -5), rejected, 2, cv::LINE_AA);
    }
    if (!in.centres.empty()) {
      const cv::Point start = pixel(in.centres.front());
      cv::rectangle(canvas, start - cv::Point(5, 5), start + cv::Point(5, 5), ink, cv::FILLED);
    }
  }
  // Legend.
  int x = 12;
  auto legend = [&](const cv::Scalar& colour, const char* text) {
    cv::rectangle(canvas, {x, 36}, {x + 14, 50}, colour, cv::FILLED);
    cv::putText(canvas, text, {x + 20, 48}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
    x += 20 + static_cast<int>(std::strlen(text)) * 9;
  };
  legend(estimate, "estimate");
  if (!in.ground_truth.empty()) legend(truth, "ground truth");
  legend(keyframe, "keyframe");
  legend(rejected, "rejected");
  legend(ink, "start");
  cv::Mat rgb;
  cv::cvtColor(canvas, rgb, cv::COLOR_BGR2RGB);
  Image8 out(rgb.cols, rgb.rows, 3);
  for (int v = 0; v < rgb.rows; ++v) std::copy_n(rgb.ptr<uint8_t>(v), static_cast<size_t>(rgb.cols) * 3, out.Row(v));
  return out;
}

void ExportTrajectoryPicture(const std::string& out_dir, const std::string& path, const Trajectory* ground_truth) {
  const fs::path dir(out_dir);
  const Trajectory est = ReadTumTrajectory((dir / "trajectory.tum").string());
  TrajectoryPictureInput in;
  for (const Rigid3& pose : est.world_from_cam) in.centres.push_back(pose.translation());
  // trajectory.tum has one line per accepted frame, in output order.
  const RunEvents events = ReadRunEvents(out_dir);
  for (int64_t output : events.keyframes) {
    if (output < static_cast<int64_t>(est.size())) in.keyframes.push_back(static_cast<size_t>(output));
  }
  for (int64_t output : events.rejected_after)
    in.rejected_after.push_back(static_cast<size_t>(std::max<int64_t>(output, 0)));
  const int64_t rejections = static_cast<int64_t>(events.rejected_after.size());
  std::string aligned;
  if (ground_truth != nullptr && !ground_truth->world_from_cam.empty() && est.size() >= 3) {
    std::vector<Eigen::Vector3d> gt_points, est_points;
    for (size_t i = 0; i < est.size(); ++i) {
      for (size_t j = 0; j < ground_truth->size(); ++j) {
        if (std::abs(ground_truth->timestamps[j] - est.timestamps[i]) <= 0.01) {
          gt_points.push_back(ground_truth->world_from_cam[j].translation());
          est_points.push_back(est.world_from_cam[i].translation());
          break;
        }
      }
    }
    if (gt_points.size() >= 3) {
      const Sim3 gt_to_est = UmeyamaAlignment(gt_points, est_points, true);
      for (const Eigen::Vector3d& p : gt_points) in.ground_truth.push_back(gt_to_est * p);
      aligned = ", ground truth Sim(3)-aligned";
    }
  }
  in.title = std::to_string(est.size()) + " frames, " + std::to_string(in.keyframes.size()) + " keyframe admissions, " +
             std::to_string(rejections) + " rejected" + aligned;
  WriteImage8(path, TrajectoryPicture(in));
}

}  // namespace rrr
