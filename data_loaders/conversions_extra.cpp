#include "data_loaders/conversions_extra.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "rrr/core/error.h"
#include "rrr/geometry/rotation.h"

namespace rrr {
namespace {

constexpr int kNewtonIterations = 50;  // projectaria_tools CameraNewtonsMethod::kMaxIterations
constexpr double kNewtonTolerance = 1e-12;

// The radial polynomial theta_d(theta) and its derivative.
void RadialTerm(const Fisheye624& c, double theta, double* theta_d, double* derivative) {
  const double theta_sq = theta * theta;
  double radial = 1.0, d_radial = 1.0, power = theta_sq;
  for (int i = 0; i < 6; ++i) {
    radial += c.k[i] * power;
    d_radial += (2 * i + 3) * c.k[i] * power;
    power *= theta_sq;
  }
  *theta_d = radial * theta;
  *derivative = d_radial;
}

// Tangential + thin-prism distortion of the radially distorted point xr.
Eigen::Vector2d DistortTangentialPrism(const Fisheye624& c, const Eigen::Vector2d& xr) {
  const Eigen::Vector2d p(c.p[0], c.p[1]);
  const double r2 = xr.squaredNorm();
  Eigen::Vector2d out = xr + 2.0 * xr.dot(p) * xr + r2 * p;
  out.x() += c.s[0] * r2 + c.s[1] * r2 * r2;
  out.y() += c.s[2] * r2 + c.s[3] * r2 * r2;
  return out;
}

Eigen::Matrix2d DistortTangentialPrismJacobian(const Fisheye624& c, const Eigen::Vector2d& xr) {
  const double x = xr.x(), y = xr.y(), r2 = xr.squaredNorm();
  const double p0 = c.p[0], p1 = c.p[1];
  Eigen::Matrix2d j;
  // d/dx of [x + 2x(x p0 + y p1) + r2 p0] and [y + 2y(x p0 + y p1) + r2 p1] plus thin prism.
  j(0, 0) = 1.0 + 6.0 * x * p0 + 2.0 * y * p1;
  j(0, 1) = 2.0 * x * p1 + 2.0 * y * p0;
  j(1, 0) = 2.0 * y * p0 + 2.0 * x * p1;
  j(1, 1) = 1.0 + 6.0 * y * p1 + 2.0 * x * p0;
  const double dprism0 = c.s[0] + 2.0 * c.s[1] * r2;  // d(s0 r2 + s1 r2^2)/d(r2)
  const double dprism1 = c.s[2] + 2.0 * c.s[3] * r2;
  j(0, 0) += dprism0 * 2.0 * x;
  j(0, 1) += dprism0 * 2.0 * y;
  j(1, 0) += dprism1 * 2.0 * x;
  j(1, 1) += dprism1 * 2.0 * y;
  return j;
}

}  // namespace

Eigen::Vector2d Fisheye624::Project(const Eigen::Vector3d& point) const {
  RRR_CHECK(point.z() > 0.0) << "Fisheye624::Project needs z > 0, got " << point.z();
  const Eigen::Vector2d ab = point.head<2>() / point.z();
  const double r = ab.norm();
  const double theta = std::atan(r);
  double theta_d = 0.0, unused = 0.0;
  RadialTerm(*this, theta, &theta_d, &unused);
  const double scale = r < 1e-15 ? 1.0 : theta_d / r;
  const Eigen::Vector2d distorted = DistortTangentialPrism(*this, scale * ab);
  return Eigen::Vector2d(f * distorted.x() + cx, f * distorted.y() + cy);
}

Eigen::Vector3d Fisheye624::Unproject(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d distorted((pixel.x() - cx) / f, (pixel.y() - cy) / f);
  // Invert tangential + thin prism by Newton's method, starting at the distorted point.
  Eigen::Vector2d xr = distorted;
  for (int i = 0; i < kNewtonIterations; ++i) {
    const Eigen::Vector2d residual = distorted - DistortTangentialPrism(*this, xr);
    const Eigen::Vector2d step = DistortTangentialPrismJacobian(*this, xr).inverse() * residual;
    xr += step;
    if (step.norm() < kNewtonTolerance) break;
  }
  const double target = xr.norm();
  if (target == 0.0) return Eigen::Vector3d::UnitZ();
  // Invert the radial polynomial for theta, kept below 90 degrees.
  double theta = target;
  for (int i = 0; i < kNewtonIterations; ++i) {
    double theta_d = 0.0, derivative = 0.0;
    RadialTerm(*this, theta, &theta_d, &derivative);
    const double step = std::abs(derivative) > 1e-15 ? (target - theta_d) / derivative : 0.0;
    theta += step;
    if (std::abs(theta) >= M_PI / 2.0) theta = 0.999 * M_PI / 2.0;
    if (std::abs(step) < kNewtonTolerance) break;
  }
  const Eigen::Vector2d ab = std::tan(theta) / target * xr;
  return Eigen::Vector3d(ab.x(), ab.y(), 1.0);
}

Fisheye624 Fisheye624::Scaled(double scale) const {
  Fisheye624 out = *this;
  out.f = f * scale;
  out.cx = scale * (cx + 0.5) - 0.5;
  out.cy = scale * (cy + 0.5) - 0.5;
  return out;
}

Fisheye624 AseRgbCalibration(int image_size) {
  if (image_size != 704 && image_size != 1408) {
    throw InputError("ASE RGB calibration", "image size", "unsupported size " + std::to_string(image_size),
                     "704 or 1408");
  }
  Fisheye624 c;
  c.f = 297.6375381033778;
  c.cx = 357.6599197217746;
  c.cy = 349.1922497127481;
  c.k = {0.3650890375644368, -0.1738082418112771, -0.7534945484033189,
         2.434788882752295,  -2.57786220300886,   0.8788483538598834};
  c.p = {0.0008005198595407136, -0.000294237814554143};
  c.s = {0.0, 0.0, 0.0, 0.0};
  return image_size == 704 ? c : c.Scaled(2.0);
}

double AseRgbValidRadius(int image_size) {
  AseRgbCalibration(image_size);  // validates the size
  return 1415.0 / 4.0 * (image_size / 704.0);
}

Rigid3 AseDeviceFromRgbCamera() {
  const Eigen::Quaterniond q =
      QuaternionFromWxyz(0.9441858687689326, 0.326409343828490850, 0.029274992008313648, 0.033361059956531547);
  return Rigid3(q, Eigen::Vector3d(-0.007530096566173914, -0.010908549841580260, -0.003598063315542823));
}

FisheyeToPinholeMaps MakeFisheyeToPinholeMaps(const Fisheye624& fisheye, double valid_radius,
                                              const PinholeIntrinsics& pinhole, int width, int height) {
  RRR_CHECK(width > 0 && height > 0) << "map size " << width << "x" << height;
  FisheyeToPinholeMaps maps;
  maps.width = width;
  maps.height = height;
  const std::size_t n = static_cast<std::size_t>(width) * height;
  maps.map_x.assign(n, -1.0f);
  maps.map_y.assign(n, -1.0f);
  maps.ray_norm.assign(n, 0.0f);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * width + u;
      const Eigen::Vector3d ray = pinhole.Ray(u, v);
      maps.ray_norm[i] = static_cast<float>(ray.norm());
      // theta < 90 degrees always holds for a pinhole ray; the valid radius bounds the rest.
      const Eigen::Vector2d source = fisheye.Project(ray);
      if (!source.allFinite()) continue;
      if ((source - Eigen::Vector2d(fisheye.cx, fisheye.cy)).norm() > valid_radius) continue;
      maps.map_x[i] = static_cast<float>(source.x());
      maps.map_y[i] = static_cast<float>(source.y());
    }
  }
  return maps;
}

double OmniWorldDepthFromPng(uint16_t value) {
  constexpr double kNear = 1.0, kFar = 1000.0;
  const double d = value / 65535.0;
  if (d < 0.0015 || d > 65500.0 / 65535.0) return 0.0;
  return d / (kFar - d * (kFar - kNear)) / 0.004;
}

cv::Mat OmniWorldDepthFromPng(const cv::Mat& raw, const std::string& source) {
  if (raw.type() != CV_16UC1) {
    throw InputError(source, "depth", "not a single-channel 16-bit image", "uint16 PNG (OmniWorld depth)");
  }
  cv::Mat depth(raw.rows, raw.cols, CV_32FC1);
  for (int r = 0; r < raw.rows; ++r) {
    const uint16_t* in = raw.ptr<uint16_t>(r);
    float* out = depth.ptr<float>(r);
    for (int c = 0; c < raw.cols; ++c) out[c] = static_cast<float>(OmniWorldDepthFromPng(in[c]));
  }
  return depth;
}

PinholeIntrinsics HyperSimIntrinsicsFromProjection(const Eigen::Matrix4d& m, int width, int height, double* skew) {
  RRR_CHECK(width > 0 && height > 0) << "image size " << width << "x" << height;
  PinholeIntrinsics k;
  k.fx = m(0, 0) * width / 2.0;
  k.fy = m(1, 1) * height / 2.0;
  k.cx = (1.0 - m(0, 2)) * width / 2.0 - 0.5;
  k.cy = (1.0 + m(1, 2)) * height / 2.0 - 0.5;
  if (skew) *skew = -m(0, 1) * width / 2.0;
  return k;
}

cv::Mat TonemapHyperSimColor(const cv::Mat& hdr, const cv::Mat& valid) {
  RRR_CHECK(hdr.type() == CV_32FC3) << "TonemapHyperSimColor needs CV_32FC3";
  RRR_CHECK(valid.empty() || (valid.type() == CV_8UC1 && valid.size() == hdr.size())) << "valid mask";
  std::vector<double> brightness;
  brightness.reserve(hdr.total());
  for (int r = 0; r < hdr.rows; ++r) {
    const cv::Vec3f* px = hdr.ptr<cv::Vec3f>(r);
    for (int c = 0; c < hdr.cols; ++c) {
      if (!valid.empty() && valid.at<uint8_t>(r, c) == 0) continue;
      const double b = 0.3 * px[c][0] + 0.59 * px[c][1] + 0.11 * px[c][2];
      if (std::isfinite(b)) brightness.push_back(b);
    }
  }
  double scale = 0.0;
  if (!brightness.empty()) {
    std::sort(brightness.begin(), brightness.end());
    const double position = 0.9 * (brightness.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(position));
    const std::size_t hi = std::min(lo + 1, brightness.size() - 1);
    const double p90 = brightness[lo] + (position - lo) * (brightness[hi] - brightness[lo]);
    if (p90 >= 1e-4) scale = std::pow(0.8, 2.2) / p90;
  }
  cv::Mat out(hdr.size(), CV_8UC3);
  for (int r = 0; r < hdr.rows; ++r) {
    const cv::Vec3f* in = hdr.ptr<cv::Vec3f>(r);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(r);
    for (int c = 0; c < hdr.cols; ++c) {
      for (int k = 0; k < 3; ++k) {
        const double v = std::isfinite(in[c][k]) ? std::pow(std::max(scale * in[c][k], 0.0), 1.0 / 2.2) : 0.0;
        o[c][k] = static_cast<uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
      }
    }
  }
  return out;
}

Rigid3 InterpolatePose(double t0, const Rigid3& a, double t1, const Rigid3& b, double t) {
  RRR_CHECK(t0 < t1 && t >= t0 && t <= t1) << "interpolation time " << t << " outside [" << t0 << ", " << t1 << "]";
  const double w = (t - t0) / (t1 - t0);
  const Eigen::Quaterniond qa = a.quaternion(), qb = b.quaternion();
  const Eigen::Quaterniond q = qa.slerp(w, qb);  // Eigen's slerp takes the shorter arc
  return Rigid3(MatrixFromQuaternion(q), (1.0 - w) * a.translation() + w * b.translation());
}

}  // namespace rrr
