// rrr/geometry/rgbd_alignment: dense RGB-D alignment (see the header).
#include "rrr/geometry/rgbd_alignment.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include <Eigen/Cholesky>

#include "rrr/core/error.h"
#include "rrr/geometry/rotation.h"

namespace rrr {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// One pyramid level of a frame: grey levels, depth (NaN = none) and their central-difference
// gradients (NaN where a neighbour has no depth), per pixel of the index grid.
struct Level {
  int width = 0, height = 0;
  PinholeIntrinsics k;
  std::vector<float> gray, depth, gray_dx, gray_dy, depth_dx, depth_dy;
};

// Central differences; with `edge_ratio` > 0 (depth) none across a step of more than edge_ratio of
// the pixel's value: a depth edge has no useful derivative.
void Gradients(const std::vector<float>& map, int w, int h, float edge_ratio, std::vector<float>& dx,
               std::vector<float>& dy) {
  dx.assign(map.size(), kNaN);
  dy.assign(map.size(), kNaN);
  for (int y = 1; y + 1 < h; ++y) {
    for (int x = 1; x + 1 < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const float gx = 0.5f * (map[i + 1] - map[i - 1]), gy = 0.5f * (map[i + w] - map[i - w]);  // NaN from a hole
      const float limit = edge_ratio * map[i];
      dx[i] = edge_ratio > 0.0f && !(std::abs(gx) <= limit) ? kNaN : gx;
      dy[i] = edge_ratio > 0.0f && !(std::abs(gy) <= limit) ? kNaN : gy;
    }
  }
}

// Halves a level: grey levels by 2x2 means; depth by the mean of a 2x2 block that has depth in all
// four pixels within 10 % of each other (a block across a depth edge gets none).
Level Downsample(const Level& in) {
  Level out;
  out.width = in.width / 2;
  out.height = in.height / 2;
  // Pixel (u, v) is the point (u, v): a 2x2 block's centre 2x + 0.5 becomes x.
  out.k = PinholeIntrinsics{0.5 * in.k.fx, 0.5 * in.k.fy, 0.5 * (in.k.cx - 0.5), 0.5 * (in.k.cy - 0.5)};
  const std::size_t n = static_cast<std::size_t>(out.width) * out.height;
  out.gray.resize(n);
  out.depth.resize(n);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      const std::size_t a = static_cast<std::size_t>(2 * y) * in.width + 2 * x, b = a + in.width;
      const std::size_t o = static_cast<std::size_t>(y) * out.width + x;
      out.gray[o] = 0.25f * (in.gray[a] + in.gray[a + 1] + in.gray[b] + in.gray[b + 1]);
      const float d[4] = {in.depth[a], in.depth[a + 1], in.depth[b], in.depth[b + 1]};
      const float lo = std::min({d[0], d[1], d[2], d[3]}), hi = std::max({d[0], d[1], d[2], d[3]});
      out.depth[o] = std::isfinite(lo) && std::isfinite(hi) && hi <= 1.1f * lo ? 0.25f * (d[0] + d[1] + d[2] + d[3]) : kNaN;
    }
  }
  return out;
}

std::vector<Level> Pyramid(const RgbdView& view, int levels, double min_depth) {
  std::vector<Level> pyramid(1);
  Level& base = pyramid[0];
  base.width = view.width;
  base.height = view.height;
  base.k = view.intrinsics;
  const std::size_t n = static_cast<std::size_t>(view.width) * view.height;
  base.gray.assign(view.gray, view.gray + n);
  base.depth.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float d = view.depth[i];
    base.depth[i] = std::isfinite(d) && d >= min_depth ? d : kNaN;
  }
  while (static_cast<int>(pyramid.size()) < levels && pyramid.back().width >= 16 && pyramid.back().height >= 16) {
    pyramid.push_back(Downsample(pyramid.back()));
  }
  for (Level& l : pyramid) {
    Gradients(l.gray, l.width, l.height, 0.0f, l.gray_dx, l.gray_dy);
    Gradients(l.depth, l.width, l.height, 0.05f, l.depth_dx, l.depth_dy);
  }
  return pyramid;
}

// Bilinear sample of `map` at index-grid position (x, y) with 0 <= x < w - 1, 0 <= y < h - 1;
// NaN when a corner is NaN.
inline float Sample(const std::vector<float>& map, int w, double x, double y) {
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const float* p = map.data() + static_cast<std::size_t>(y0) * w + x0;
  return (1 - fy) * ((1 - fx) * p[0] + fx * p[1]) + fy * ((1 - fx) * p[w] + fx * p[w + 1]);
}

// Depth at (x, y) as Sample, NaN when the four corners differ by more than 10 % (a depth edge:
// interpolating across it gives a depth on no surface).
inline float SampleDepth(const std::vector<float>& map, int w, double x, double y) {
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float* p = map.data() + static_cast<std::size_t>(y0) * w + x0;
  const float lo = std::min({p[0], p[1], p[w], p[w + 1]}), hi = std::max({p[0], p[1], p[w], p[w + 1]});
  if (!(hi <= 1.1f * lo)) return kNaN;  // also NaN corners
  return Sample(map, w, x, y);
}

inline double Huber(double r, double delta) {
  const double a = std::abs(r);
  return a <= delta ? 1.0 : delta / a;
}

void CheckView(const RgbdView& v, const char* which) {
  RRR_CHECK(v.width > 2 && v.height > 2 && v.gray != nullptr && v.depth != nullptr)
      << "AlignRgbd: the " << which << " view is empty";
  RRR_CHECK(v.intrinsics.fx > 0 && v.intrinsics.fy > 0) << "AlignRgbd: the " << which << " view's focal length";
}

}  // namespace

std::vector<float> GrayLevels(const unsigned char* pixels, int width, int height, int channels) {
  RRR_CHECK(channels == 1 || channels == 3) << "GrayLevels: " << channels << " channels";
  const std::size_t n = static_cast<std::size_t>(width) * height;
  std::vector<float> gray(n);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char* p = pixels + i * channels;
    gray[i] = channels == 1 ? p[0] / 255.0f : (0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2]) / 255.0f;
  }
  return gray;
}

namespace {

// Gauss-Newton passes from `initial` over the pyramid levels `passes` (in order); returns the pose
// and adds the iterations made to `iterations`. The prior is centred on the pose a pass starts from,
// so its pull on the result shrinks pass by pass.
Rigid3 Descend(const std::vector<Level>& ref, const std::vector<Level>& tgt, const Rigid3& initial,
               const std::vector<int>& passes, const RgbdAlignmentOptions& options, int& iterations) {
  Eigen::Matrix3d rotation = initial.rotation();
  Eigen::Vector3d translation = initial.translation();
  for (const int level : passes) {
    const Level& r = ref[level];
    const Level& t = tgt[level];
    const Rigid3 centre(rotation, translation);
    // Bound the work on large grids: about 40k reference pixels per iteration.
    const int stride = std::max(1, static_cast<int>(std::sqrt(r.width * r.height / 40000.0)));
    const double gate = options.depth_gate * std::pow(2.0, level);
    for (int it = 0; it < options.iterations; ++it) {
      Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
      long long terms = 0;
      for (int v = 0; v < r.height; v += stride) {
        for (int u = 0; u < r.width; u += stride) {
          const std::size_t i = static_cast<std::size_t>(v) * r.width + u;
          const double d = r.depth[i];
          if (!std::isfinite(d)) continue;
          const Eigen::Vector3d x = d * r.k.Ray(u, v);
          const Eigen::Vector3d y = rotation * x + translation;
          if (y.z() < options.min_depth) continue;
          const double iz = 1.0 / y.z();
          const double px = t.k.fx * y.x() * iz + t.k.cx, py = t.k.fy * y.y() * iz + t.k.cy;
          if (!(px >= 0.0 && py >= 0.0 && px < t.width - 1 && py < t.height - 1)) continue;
          // d(pixel)/d(point) times d(point)/d(twist), twist (v, w): y' = y + v + w x y.
          Eigen::Matrix<double, 2, 3> dpi;
          dpi << t.k.fx * iz, 0.0, -t.k.fx * y.x() * iz * iz, 0.0, t.k.fy * iz, -t.k.fy * y.y() * iz * iz;
          Eigen::Matrix<double, 3, 6> dy;
          dy.leftCols<3>().setIdentity();
          dy.rightCols<3>() << 0.0, y.z(), -y.y(), -y.z(), 0.0, y.x(), y.y(), -y.x(), 0.0;
          const Eigen::Matrix<double, 2, 6> jp = dpi * dy;

          // A pixel whose depth disagrees by more than the level's gate is occluded or not yet aligned:
          // it takes no part (a robust weight would still pull at occlusion edges).
          const double dt = SampleDepth(t.depth, t.width, px, py);
          if (!std::isfinite(dt) || std::abs(dt - y.z()) > gate * y.z()) continue;
          const double gray = Sample(t.gray, t.width, px, py), gx = Sample(t.gray_dx, t.width, px, py),
                       gy = Sample(t.gray_dy, t.width, px, py);
          if (std::isfinite(gx) && std::isfinite(gy) && (level == 0 || options.coarse_gray_weight > 0.0)) {
            const double res = gray - r.gray[i];
            const Eigen::Matrix<double, 1, 6> j = gx * jp.row(0) + gy * jp.row(1);
            const double w = (level > 0 ? options.coarse_gray_weight : 1.0) * Huber(res, options.huber_gray);
            h.noalias() += w * j.transpose() * j;
            g.noalias() += w * res * j.transpose();
            ++terms;
          }
          const double dx = Sample(t.depth_dx, t.width, px, py), ddy = Sample(t.depth_dy, t.width, px, py);
          if (std::isfinite(dx) && std::isfinite(ddy)) {
            const double res = (dt - y.z()) * iz;
            Eigen::Matrix<double, 1, 6> j = (dx * jp.row(0) + ddy * jp.row(1) - dy.row(2)) * iz;
            const double w = options.depth_weight * Huber(res, options.huber_depth);
            h.noalias() += w * j.transpose() * j;
            g.noalias() += w * res * j.transpose();
            ++terms;
          }
        }
      }
      if (terms < 12) break;
      // A weak pull towards the start, prior_weight per term on the pose's departure from it (metres,
      // radians): where the images do not constrain a direction (a plane with stripes along it) the
      // start's value stays instead of drifting off; elsewhere the data outweigh it by far.
      const double prior = options.prior_weight * static_cast<double>(terms);
      Eigen::Matrix<double, 6, 1> departure;
      departure.head<3>() = translation - (rotation * centre.rotation().transpose()) * centre.translation();
      departure.tail<3>() = AxisAngleFromMatrix(rotation * centre.rotation().transpose());
      h.diagonal().array() += prior;
      g += prior * departure;
      const Eigen::Matrix<double, 6, 1> step = -h.ldlt().solve(g);
      if (!step.allFinite()) break;
      const Eigen::Matrix3d dr = MatrixFromAxisAngle(step.tail<3>());
      rotation = dr * rotation;
      translation = dr * translation + step.head<3>();
      ++iterations;
      if (step.norm() < options.stop_step) break;
    }
  }
  return Rigid3(rotation, translation);
}

// How well a pose agrees at full resolution (RgbdAlignment::overlap and gray_rmse).
RgbdAlignment Agreement(const std::vector<Level>& ref, const std::vector<Level>& tgt, const Rigid3& pose,
                        const RgbdAlignmentOptions& options) {
  RgbdAlignment result;
  result.target_from_reference = pose;
  const Eigen::Matrix3d& rotation = pose.rotation();
  const Eigen::Vector3d& translation = pose.translation();
  const Level& r = ref[0];
  const Level& t = tgt[0];
  long long valid = 0, agree = 0;
  double sq = 0.0;
  for (int v = 0; v < r.height; ++v) {
    for (int u = 0; u < r.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * r.width + u;
      const double d = r.depth[i];
      if (!std::isfinite(d)) continue;
      ++valid;
      const Eigen::Vector3d y = rotation * (d * r.k.Ray(u, v)) + translation;
      if (y.z() < options.min_depth) continue;
      const double px = t.k.fx * y.x() / y.z() + t.k.cx, py = t.k.fy * y.y() / y.z() + t.k.cy;
      if (!(px >= 0.0 && py >= 0.0 && px < t.width - 1 && py < t.height - 1)) continue;
      const double dt = SampleDepth(t.depth, t.width, px, py);
      if (!std::isfinite(dt) || std::abs(dt - y.z()) > options.inlier_depth * y.z()) continue;
      const double res = Sample(t.gray, t.width, px, py) - r.gray[i];
      if (std::abs(res) > options.inlier_gray) continue;
      ++agree;
      sq += res * res;
    }
  }
  result.overlap = valid > 0 ? static_cast<double>(agree) / valid : 0.0;
  result.gray_rmse = agree > 0 ? std::sqrt(sq / agree) : 0.0;
  return result;
}

}  // namespace

std::vector<Rigid3> LengthStarts(const Rigid3& initial, const RgbdAlignmentOptions& options) {
  std::vector<Rigid3> starts;
  for (const double factor : options.length_starts) starts.emplace_back(initial.rotation(), factor * initial.translation());
  return starts;
}

RgbdAlignment AlignRgbd(const RgbdView& reference, const RgbdView& target, const Rigid3& initial,
                        const RgbdAlignmentOptions& options) {
  return AlignRgbd(reference, target, LengthStarts(initial, options), options);
}

RgbdAlignment AlignRgbd(const RgbdView& reference, const RgbdView& target, const std::vector<Rigid3>& starts,
                        const RgbdAlignmentOptions& options) {
  CheckView(reference, "reference");
  CheckView(target, "target");
  RRR_CHECK(!starts.empty()) << "AlignRgbd: no start";
  const std::vector<Level> ref = Pyramid(reference, options.levels, options.min_depth);
  const std::vector<Level> tgt = Pyramid(target, options.levels, options.min_depth);
  const int levels = static_cast<int>(std::min(ref.size(), tgt.size()));
  std::vector<int> coarse, fine = {0};
  for (int level = levels - 1; level > 0; --level) coarse.push_back(level);
  for (int k = 0; k < options.final_passes; ++k) fine.push_back(0);
  // A descent only finds the minimum nearest its start, and a wrong translation length can start it
  // in another one: every start is descended over the coarse levels (cheap), the two that agree best
  // at full resolution go on to the full-resolution passes, and the better of those wins (ties: the
  // earlier start).
  int iterations = 0;
  std::vector<RgbdAlignment> candidates;
  for (const Rigid3& start : starts) {
    candidates.push_back(Agreement(ref, tgt, Descend(ref, tgt, start, coarse, options, iterations), options));
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const RgbdAlignment& a, const RgbdAlignment& b) { return a.overlap > b.overlap; });
  candidates.resize(std::min<std::size_t>(candidates.size(), 2));
  RgbdAlignment best;
  bool have = false;
  for (const RgbdAlignment& c : candidates) {
    const RgbdAlignment r =
        Agreement(ref, tgt, Descend(ref, tgt, c.target_from_reference, fine, options, iterations), options);
    if (!have || r.overlap > best.overlap + 1e-9) {
      best = r;
      have = true;
    }
  }
  best.iterations = iterations;
  return best;
}

std::vector<RgbdAlignment> AlignRgbdTasks(const std::vector<RgbdAlignmentTask>& tasks, int threads,
                                          const RgbdAlignmentOptions& options) {
  if (tasks.empty()) return {};
  std::vector<RgbdAlignment> results(tasks.size());
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto work = [&] {
    for (std::size_t k = next++; k < tasks.size(); k = next++) {
      try {
        results[k] = AlignRgbd(tasks[k].reference, tasks[k].target, tasks[k].starts, options);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
      }
    }
  };
  const std::size_t helpers = std::min<std::size_t>(tasks.size(), static_cast<std::size_t>(std::max(1, threads))) - 1;
  std::vector<std::thread> pool;
  for (std::size_t k = 0; k < helpers; ++k) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  return results;
}

}  // namespace rrr
