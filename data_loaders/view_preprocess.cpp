// data_loaders/view_preprocess: resize/crop to multiples of 14, augmentation, normalisation.
#include "data_loaders/view_preprocess.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "rrr/core/error.h"
#include "rrr/io/image_preprocess.h"
#include "rrr/io/pil_resize.h"

namespace rrr {
namespace {

constexpr float kMean[3] = {0.485f, 0.456f, 0.406f};
constexpr float kStd[3] = {0.229f, 0.224f, 0.225f};

double UniformIn(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

// Brightness, contrast and saturation jitter on an RGB image in [0, 1] (CV_32FC3), in place.
void ColourJitter(cv::Mat& rgb, const ViewPreprocessOptions& o, std::mt19937_64& rng) {
  const double b = UniformIn(rng, 1 - o.brightness, 1 + o.brightness);
  const double c = UniformIn(rng, 1 - o.contrast, 1 + o.contrast);
  const double s = UniformIn(rng, 1 - o.saturation, 1 + o.saturation);
  double mean_gray = 0;
  for (int r = 0; r < rgb.rows; ++r) {
    const cv::Vec3f* p = rgb.ptr<cv::Vec3f>(r);
    for (int x = 0; x < rgb.cols; ++x) mean_gray += 0.299 * p[x][0] + 0.587 * p[x][1] + 0.114 * p[x][2];
  }
  mean_gray = b * mean_gray / std::max<std::size_t>(1, rgb.total());
  for (int r = 0; r < rgb.rows; ++r) {
    cv::Vec3f* p = rgb.ptr<cv::Vec3f>(r);
    for (int x = 0; x < rgb.cols; ++x) {
      cv::Vec3f v = p[x] * static_cast<float>(b);
      const float gray = 0.299f * v[0] + 0.587f * v[1] + 0.114f * v[2];
      for (int ch = 0; ch < 3; ++ch) {
        float y = gray + static_cast<float>(s) * (v[ch] - gray);                                          // saturation
        y = static_cast<float>(mean_gray) + static_cast<float>(c) * (y - static_cast<float>(mean_gray));  // contrast
        p[x][ch] = std::clamp(y, 0.0f, 1.0f);
      }
    }
  }
}

std::vector<float> NormaliseImageNet(const cv::Mat& rgb01) {
  const int h = rgb01.rows, w = rgb01.cols;
  std::vector<float> out(static_cast<std::size_t>(3) * h * w);
  for (int r = 0; r < h; ++r) {
    const cv::Vec3f* p = rgb01.ptr<cv::Vec3f>(r);
    for (int x = 0; x < w; ++x)
      for (int ch = 0; ch < 3; ++ch)
        out[(static_cast<std::size_t>(ch) * h + r) * w + x] = (p[x][ch] - kMean[ch]) / kStd[ch];
  }
  return out;
}

}  // namespace

void ViewPreprocessOptions::Visit(OptionVisitor& v) {
  v.Field("resize", resize, "r3 (official long side 504 + centre crop to multiples of 14) or da3 (nearest multiple)");
  v.Field("long_side", long_side, "target long side in pixels");
  v.Field("patch", patch, "image sides become multiples of this");
  v.Field("target_width", target_width,
          "with target_height: resize to cover this size, then centre-crop to it (0 = off)");
  v.Field("target_height", target_height, "see target_width");
  v.Field("augment", augment, "colour augmentation (training only)");
  v.Field("brightness", brightness, "brightness jitter b: factor in [1-b, 1+b]");
  v.Field("contrast", contrast, "contrast jitter");
  v.Field("saturation", saturation, "saturation jitter");
}

void ViewPreprocessOptions::Check() const {
  RequireOneOf(resize, {"r3", "da3"}, "resize");
  RequireOption(patch >= 1 && long_side >= patch && long_side <= 8192, "long_side", "out of range", "patch..8192");
  RequireOption((target_width == 0) == (target_height == 0), "target_width",
                "set without target_height (or the reverse)", "both 0, or both positive");
  RequireOption(target_width >= 0 && target_width <= 8192 && target_height >= 0 && target_height <= 8192,
                "target_width", "out of range", "0..8192");
  for (double x : {brightness, contrast, saturation}) {
    RequireOption(x >= 0 && x < 1, "brightness", "jitter out of range", "0 <= jitter < 1");
  }
}

void Da3TargetSize(int width, int height, int long_side, int patch, int* out_width, int* out_height) {
  const double scale = static_cast<double>(long_side) / std::max(width, height);
  auto snap = [&](double side) { return std::max(patch, static_cast<int>(std::lround(side / patch)) * patch); };
  *out_width = width >= height ? snap(long_side) : snap(width * scale);
  *out_height = width >= height ? snap(height * scale) : snap(long_side);
}

NetworkView PreprocessView(const Frame& frame, const ViewPreprocessOptions& o, std::mt19937_64* rng) {
  RRR_CHECK(!frame.image.empty() && frame.image.type() == CV_8UC3) << "PreprocessView needs an RGB image";
  RRR_CHECK(!o.augment || rng != nullptr) << "augmentation needs a random generator";
  NetworkView view;
  const int w0 = frame.image.cols, h0 = frame.image.rows;
  cv::Mat rgb8;
  int resized_w, resized_h, left = 0, top = 0;
  if (o.target_width > 0 && o.target_height > 0) {
    // Cover the target, then centre-crop to it.
    const double scale = std::max(static_cast<double>(o.target_width) / w0, static_cast<double>(o.target_height) / h0);
    resized_w = std::max(o.target_width, static_cast<int>(std::lround(w0 * scale)));
    resized_h = std::max(o.target_height, static_cast<int>(std::lround(h0 * scale)));
    left = (resized_w - o.target_width) / 2;
    top = (resized_h - o.target_height) / 2;
    Image8 in(w0, h0, 3);
    for (int r = 0; r < h0; ++r)
      std::copy(frame.image.ptr<uint8_t>(r), frame.image.ptr<uint8_t>(r) + 3 * w0, in.Row(r));
    const Image8 resized = PilResize(in, resized_w, resized_h, scale < 1 ? PilFilter::kLanczos : PilFilter::kBicubic);
    const Image8 cropped = PilCrop(resized, left, top, o.target_width, o.target_height);
    rgb8 = cv::Mat(cropped.height, cropped.width, CV_8UC3);
    for (int r = 0; r < cropped.height; ++r) {
      std::copy(cropped.Row(r), cropped.Row(r) + 3 * cropped.width, rgb8.ptr<uint8_t>(r));
    }
  } else if (o.resize == "r3") {
    Image8 in(w0, h0, 3);
    for (int r = 0; r < h0; ++r)
      std::copy(frame.image.ptr<uint8_t>(r), frame.image.ptr<uint8_t>(r) + 3 * w0, in.Row(r));
    const PreprocessedImage p = PreprocessLikeR3(in, o.long_side, o.patch);
    resized_w = p.resized_width;
    resized_h = p.resized_height;
    left = p.crop_left;
    top = p.crop_top;
    rgb8 = cv::Mat(p.rgb.height, p.rgb.width, CV_8UC3);
    for (int r = 0; r < p.rgb.height; ++r)
      std::copy(p.rgb.Row(r), p.rgb.Row(r) + 3 * p.rgb.width, rgb8.ptr<uint8_t>(r));
  } else {
    Da3TargetSize(w0, h0, o.long_side, o.patch, &resized_w, &resized_h);
    cv::resize(frame.image, rgb8, cv::Size(resized_w, resized_h), 0, 0,
               resized_w < w0 ? cv::INTER_AREA : cv::INTER_CUBIC);
  }
  view.width = rgb8.cols;
  view.height = rgb8.rows;
  const cv::Rect crop(left, top, view.width, view.height);
  if (!frame.depth.empty()) {
    cv::Mat d, m;
    cv::resize(frame.depth, d, cv::Size(resized_w, resized_h), 0, 0, cv::INTER_NEAREST);
    cv::resize(frame.valid_mask, m, cv::Size(resized_w, resized_h), 0, 0, cv::INTER_NEAREST);
    view.depth = d(crop).clone();
    view.valid_mask = m(crop).clone();
  }
  view.intrinsics = frame.intrinsics.Scaled(static_cast<double>(resized_w) / w0, static_cast<double>(resized_h) / h0)
                        .Cropped(left, top);
  view.has_intrinsics = frame.has_intrinsics;
  view.world_from_cam = frame.world_from_cam;
  view.has_pose = frame.has_pose;
  view.metric = frame.metric;
  cv::Mat rgb01;
  rgb8.convertTo(rgb01, CV_32FC3, 1.0 / 255.0);
  if (o.augment) ColourJitter(rgb01, o, *rng);
  view.image = NormaliseImageNet(rgb01);
  return view;
}

double NormalizeClipScene(std::vector<NetworkView>& views) {
  if (views.empty()) return 1.0;
  for (const NetworkView& v : views) RRR_CHECK(v.has_pose) << "scene normalisation needs poses";
  const Rigid3 first_from_world = views[0].world_from_cam.Inverse();
  double sum = 0;
  std::size_t count = 0;
  for (NetworkView& v : views) {
    v.world_from_cam = first_from_world * v.world_from_cam;  // world := first camera
    if (v.depth.empty()) continue;
    for (int r = 0; r < v.depth.rows; ++r) {
      const float* d = v.depth.ptr<float>(r);
      for (int c = 0; c < v.depth.cols; ++c) {
        if (!(d[c] > 0)) continue;
        sum += (v.world_from_cam * (d[c] * v.intrinsics.Ray(c, r))).norm();
        ++count;
      }
    }
  }
  if (count == 0 || !(sum > 0)) return 1.0;
  const double scale = sum / count;
  for (NetworkView& v : views) {
    v.world_from_cam.translation() /= scale;
    if (!v.depth.empty()) v.depth /= scale;
  }
  return scale;
}

}  // namespace rrr
