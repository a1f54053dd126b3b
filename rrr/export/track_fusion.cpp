// rrr/export/track_fusion: see track_fusion.h.
#include "rrr/export/track_fusion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "rrr/core/error.h"
#include "rrr/export/frame_points.h"

namespace rrr {

void TrackFusionOptions::Visit(OptionVisitor& v) {
  v.Field("stride", stride, "one observation per stride x stride pixels of a frame");
  v.Field("window", window, "frames after a track was last seen in which it can be continued");
  v.Field("depth_tolerance", depth_tolerance, "relative depth difference within which a track is continued");
  v.Field("confidence_quantile", confidence_quantile, "per frame, pixels below this confidence quantile are not used");
  v.Field("max_reprojection_error", max_reprojection_error,
          "pixels; observations farther from their point are dropped");
  v.Field("min_track_length", min_track_length, "observations a kept point needs");
  v.Field("max_points", max_points, "point budget: the longest tracks are kept");
}

void TrackFusionOptions::Check(const std::string& prefix) const {
  RequireOption(stride >= 1, prefix + "stride", "must be at least 1", "an integer >= 1");
  RequireOption(window >= 1, prefix + "window", "must be at least 1", "an integer >= 1");
  RequireOption(depth_tolerance > 0.0 && std::isfinite(depth_tolerance), prefix + "depth_tolerance", "must be positive",
                "a relative tolerance > 0, e.g. 0.02");
  RequireOption(confidence_quantile >= 0.0 && confidence_quantile < 1.0, prefix + "confidence_quantile", "out of range",
                "a value in [0, 1)");
  RequireOption(max_reprojection_error > 0.0 && std::isfinite(max_reprojection_error),
                prefix + "max_reprojection_error", "must be positive", "pixels > 0");
  RequireOption(min_track_length >= 1, prefix + "min_track_length", "must be at least 1", "an integer >= 1");
  RequireOption(max_points >= 1, prefix + "max_points", "must be at least 1", "an integer >= 1");
}

namespace {

struct Observation {
  int32_t frame;
  int32_t u, v;   // the integer pixel (rrr's convention)
  float x, y, z;  // its unprojection, world coordinates
  uint8_t rgb[3];
};

struct Track {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();  // of the observations' unprojections
  int32_t last_frame = 0;
  std::vector<Observation> observations;
  Eigen::Vector3d Point() const { return sum / static_cast<double>(observations.size()); }
};

Eigen::Vector3d MeanPoint(const std::vector<Observation>& observations) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Observation& o : observations) sum += Eigen::Vector3d(o.x, o.y, o.z);
  return sum / static_cast<double>(observations.size());
}

struct FrameCamera {
  Rigid3 cam_from_world;
  PinholeIntrinsics intrinsics;
  int width, height;
};

}  // namespace

struct TrackFusion::Impl {
  TrackFusionOptions options;
  std::vector<FrameCamera> cameras;
  std::vector<Track> active;  // can still be continued
  std::vector<Track> kept;    // retired with enough observations, in retirement order
  int64_t dropped_short = 0;

  void Retire(Track&& t) {
    if (static_cast<int>(t.observations.size()) >= options.min_track_length) {
      kept.push_back(std::move(t));
    } else {
      ++dropped_short;
    }
  }
};

TrackFusion::TrackFusion(const TrackFusionOptions& options) : impl_(std::make_unique<Impl>()) {
  options.Check();
  impl_->options = options;
}

TrackFusion::~TrackFusion() = default;

void TrackFusion::AddFrame(const TrackFusionFrame& f) {
  Impl& m = *impl_;
  const TrackFusionOptions& o = m.options;
  RRR_CHECK(f.width > 0 && f.height > 0 && f.depth != nullptr && f.confidence != nullptr)
      << "TrackFusion::AddFrame needs a depth map and confidences";
  const int32_t frame = static_cast<int32_t>(m.cameras.size());
  const Rigid3 cam_from_world = f.world_from_cam.Inverse();
  m.cameras.push_back({cam_from_world, f.intrinsics, f.width, f.height});
  const int64_t n = static_cast<int64_t>(f.width) * f.height;

  const float threshold = ConfidenceThreshold(f.confidence, n, o.confidence_quantile);
  auto usable = [&](int u, int v) {
    const int64_t p = static_cast<int64_t>(v) * f.width + u;
    return UsablePixel(f.depth[p], f.confidence[p], threshold);
  };
  auto observe = [&](Track& t, int u, int v) {
    const int64_t p = static_cast<int64_t>(v) * f.width + u;
    const Eigen::Vector3d x = f.world_from_cam * (static_cast<double>(f.depth[p]) * f.intrinsics.Ray(u, v));
    t.sum += x;
    Observation obs{
        frame, u, v, static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z()), {128, 128, 128}};
    if (f.rgb != nullptr) std::copy(f.rgb + p * 3, f.rgb + p * 3 + 3, obs.rgb);
    t.observations.push_back(obs);
    t.last_frame = frame;
  };

  // Continue the active tracks: the one with the closest depth claims a cell.
  const int cells_x = (f.width + o.stride - 1) / o.stride, cells_y = (f.height + o.stride - 1) / o.stride;
  struct Claim {
    int64_t track = -1;
    double error = 0.0;
    int u = 0, v = 0;
  };
  std::vector<Claim> claims(static_cast<size_t>(cells_x) * cells_y);
  for (size_t t = 0; t < m.active.size(); ++t) {
    const Eigen::Vector3d x = cam_from_world * m.active[t].Point();
    if (!(x.z() > 0.0)) continue;
    const Eigen::Vector2d uv = f.intrinsics.Project(x);
    if (!uv.allFinite()) continue;
    const double ur = std::round(uv.x()), vr = std::round(uv.y());
    if (ur < 0 || vr < 0 || ur >= f.width || vr >= f.height) continue;
    const int u = static_cast<int>(ur), v = static_cast<int>(vr);
    if (!usable(u, v)) continue;
    const double error = std::abs(f.depth[static_cast<int64_t>(v) * f.width + u] - x.z()) / x.z();
    if (error > o.depth_tolerance) continue;
    Claim& c = claims[static_cast<size_t>(v / o.stride) * cells_x + u / o.stride];
    if (c.track >= 0 && c.error <= error) continue;
    c = {static_cast<int64_t>(t), error, u, v};
  }
  for (const Claim& c : claims) {
    if (c.track >= 0) observe(m.active[static_cast<size_t>(c.track)], c.u, c.v);
  }
  // Seed new tracks in the cells no track reached.
  for (int cy = 0; cy < cells_y; ++cy) {
    for (int cx = 0; cx < cells_x; ++cx) {
      if (claims[static_cast<size_t>(cy) * cells_x + cx].track >= 0) continue;
      const int u = std::min(cx * o.stride + o.stride / 2, f.width - 1);
      const int v = std::min(cy * o.stride + o.stride / 2, f.height - 1);
      if (!usable(u, v)) continue;
      Track t;
      observe(t, u, v);
      m.active.push_back(std::move(t));
    }
  }
  // Retire the tracks the next frame can no longer continue.
  std::vector<Track> still;
  still.reserve(m.active.size());
  for (Track& t : m.active) {
    if (frame + 1 - t.last_frame > o.window) {
      m.Retire(std::move(t));
    } else {
      still.push_back(std::move(t));
    }
  }
  m.active.swap(still);
}

ColmapModel TrackFusion::Finish(const std::vector<std::string>& names, TrackFusionSummary* summary) {
  Impl& m = *impl_;
  const TrackFusionOptions& o = m.options;
  RRR_CHECK(names.size() == m.cameras.size()) << names.size() << " image names for " << m.cameras.size() << " frames";
  for (Track& t : m.active) m.Retire(std::move(t));
  m.active.clear();

  auto reprojection = [&](const Eigen::Vector3d& point, const Observation& obs) {
    const FrameCamera& cam = m.cameras[static_cast<size_t>(obs.frame)];
    const Eigen::Vector3d x = cam.cam_from_world * point;
    if (!(x.z() > 0.0)) return std::numeric_limits<double>::infinity();
    return (cam.intrinsics.Project(x) - Eigen::Vector2d(obs.u, obs.v)).norm();
  };
  // Drop the observations too far from their final point; the point is then the mean of the rest
  // (a second pass catches what the first one's move uncovers).
  int64_t dropped_observations = 0, dropped_short = m.dropped_short;
  std::vector<Track> tracks;
  tracks.reserve(m.kept.size());
  for (Track& t : m.kept) {
    for (int pass = 0; pass < 2 && !t.observations.empty(); ++pass) {
      const Eigen::Vector3d point = MeanPoint(t.observations);
      std::vector<Observation> good;
      for (const Observation& obs : t.observations) {
        if (reprojection(point, obs) <= o.max_reprojection_error) good.push_back(obs);
      }
      if (good.size() == t.observations.size()) break;
      dropped_observations += static_cast<int64_t>(t.observations.size() - good.size());
      t.observations.swap(good);
    }
    if (static_cast<int>(t.observations.size()) >= o.min_track_length) {
      tracks.push_back(std::move(t));
    } else {
      ++dropped_short;
    }
  }
  m.kept.clear();
  // The point budget: the longest tracks (ties: the earlier retired), then in their first frame's order.
  std::vector<size_t> order(tracks.size());
  std::iota(order.begin(), order.end(), size_t{0});
  int64_t dropped_budget = 0;
  if (static_cast<int64_t>(order.size()) > o.max_points) {
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return tracks[a].observations.size() > tracks[b].observations.size(); });
    dropped_budget = static_cast<int64_t>(order.size()) - o.max_points;
    order.resize(static_cast<size_t>(o.max_points));
  }
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const Observation& fa = tracks[a].observations.front();
    const Observation& fb = tracks[b].observations.front();
    return std::tie(fa.frame, fa.v, fa.u, a) < std::tie(fb.frame, fb.v, fb.u, b);
  });

  ColmapModel model;
  for (size_t k = 0; k < m.cameras.size(); ++k) {
    const FrameCamera& c = m.cameras[k];
    const int id = static_cast<int>(k) + 1;
    ColmapCamera camera;
    camera.camera_id = id;
    camera.model = "PINHOLE";
    camera.width = c.width;
    camera.height = c.height;
    camera.params = {c.intrinsics.fx, c.intrinsics.fy, c.intrinsics.cx + 0.5, c.intrinsics.cy + 0.5};
    model.cameras[id] = camera;
    ColmapImage image;
    image.image_id = id;
    image.camera_id = id;
    image.name = names[k];
    image.SetCamFromWorld(c.cam_from_world);
    model.images[id] = image;
  }
  TrackFusionSummary s;
  s.frames = static_cast<int64_t>(m.cameras.size());
  double error_sum = 0.0;
  int64_t point_id = 0;
  for (size_t k : order) {
    const Track& t = tracks[k];
    ColmapPoint3D point;
    point.point3D_id = ++point_id;
    point.xyz = MeanPoint(t.observations);
    const double count = static_cast<double>(t.observations.size());
    for (int c = 0; c < 3; ++c) {
      double sum = 0.0;
      for (const Observation& obs : t.observations) sum += obs.rgb[c];
      point.rgb[static_cast<size_t>(c)] = static_cast<uint8_t>(std::lround(sum / count));
    }
    double error = 0.0;
    for (const Observation& obs : t.observations) {
      ColmapImage& image = model.images.at(obs.frame + 1);
      point.track.emplace_back(obs.frame + 1, static_cast<int>(image.points2D.size()));
      image.points2D.push_back({obs.u + 0.5, obs.v + 0.5, point.point3D_id});
      error += reprojection(point.xyz, obs);
    }
    point.error = error / count;
    error_sum += error;
    s.observations += static_cast<int64_t>(t.observations.size());
    model.points3D[point.point3D_id] = std::move(point);
  }
  s.points = point_id;
  s.mean_track_length = s.points > 0 ? static_cast<double>(s.observations) / s.points : 0.0;
  s.mean_reprojection_error = s.observations > 0 ? error_sum / s.observations : 0.0;
  s.dropped_short = dropped_short;
  s.dropped_budget = dropped_budget;
  s.dropped_observations = dropped_observations;
  if (summary != nullptr) *summary = s;
  return model;
}

}  // namespace rrr
