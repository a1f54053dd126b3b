// data_loaders/synthetic_scene: analytic ray casting of a procedural room with objects.
#include "data_loaders/synthetic_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include <Eigen/Geometry>

#include "data_loaders/frame_folder.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRoomHeight = 3.0;
constexpr double kEyeHeight = 1.5;

// Uniform [0, 1) from the top 53 bits: the same numbers on every platform and standard library.
class Random {
 public:
  explicit Random(uint64_t seed) : engine_(seed) {}
  double Uniform() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

 private:
  std::mt19937_64 engine_;
};

struct Texture {
  Eigen::Vector3d base;   // RGB in [0, 1]
  Eigen::Vector3d other;  // second checker colour
  double frequency;       // checker cells per metre
  double stripe;          // stripe frequency
};

Texture RandomTexture(Random& rng) {
  Texture t;
  t.base = Eigen::Vector3d(rng.Uniform(0.2, 1.0), rng.Uniform(0.2, 1.0), rng.Uniform(0.2, 1.0));
  t.other = Eigen::Vector3d(rng.Uniform(0.0, 0.6), rng.Uniform(0.0, 0.6), rng.Uniform(0.0, 0.6));
  t.frequency = rng.Uniform(1.5, 4.0);
  t.stripe = rng.Uniform(5.0, 15.0);
  return t;
}

struct Sphere {
  Eigen::Vector3d centre;
  double radius;
  bool moving;
  double orbit_radius, orbit_angle, orbit_speed;  // moving spheres circle the room centre
  Texture texture;
  Eigen::Vector3d CentreAt(int frame) const {
    if (!moving) return centre;
    const double a = orbit_angle + orbit_speed * frame;
    return Eigen::Vector3d(orbit_radius * std::cos(a), orbit_radius * std::sin(a), centre.z());
  }
};

struct Box {
  Eigen::Vector3d centre, half_size;
  Eigen::Matrix3d world_from_box;  // rotation about z
  Texture texture;
};

}  // namespace

struct SyntheticScene::Geometry {
  double half = 4.0;
  Texture walls[6];  // -x, +x, -y, +y, floor, ceiling
  std::vector<Sphere> spheres;
  std::vector<Box> boxes;

  struct Hit {
    double t = kInf;
    const Texture* texture = nullptr;
    bool moving = false;
  };

  Hit Cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, int frame) const {
    Hit hit;
    // Room interior: the ray leaves the box through the nearest face ahead.
    const double lo[3] = {-half, -half, 0.0}, hi[3] = {half, half, kRoomHeight};
    for (int a = 0; a < 3; ++a) {
      if (d[a] == 0.0) continue;
      const double t = ((d[a] > 0 ? hi[a] : lo[a]) - o[a]) / d[a];
      if (t > 0 && t < hit.t) {
        hit.t = t;
        hit.texture = &walls[2 * a + (d[a] > 0 ? 1 : 0)];
      }
    }
    for (const Sphere& s : spheres) {
      const Eigen::Vector3d oc = o - s.CentreAt(frame);
      const double a = d.squaredNorm(), b = oc.dot(d), c = oc.squaredNorm() - s.radius * s.radius;
      const double disc = b * b - a * c;
      if (disc < 0) continue;
      const double t = (-b - std::sqrt(disc)) / a;  // entry point (cameras are never inside)
      if (t > 0 && t < hit.t) {
        hit.t = t;
        hit.texture = &s.texture;
        hit.moving = s.moving;
      }
    }
    for (const Box& box : boxes) {
      const Eigen::Vector3d lo_o = box.world_from_box.transpose() * (o - box.centre);
      const Eigen::Vector3d lo_d = box.world_from_box.transpose() * d;
      double t_near = -kInf, t_far = kInf;
      bool miss = false;
      for (int a = 0; a < 3 && !miss; ++a) {
        if (lo_d[a] == 0.0) {
          miss = std::abs(lo_o[a]) > box.half_size[a];
          continue;
        }
        double t0 = (-box.half_size[a] - lo_o[a]) / lo_d[a], t1 = (box.half_size[a] - lo_o[a]) / lo_d[a];
        if (t0 > t1) std::swap(t0, t1);
        t_near = std::max(t_near, t0);
        t_far = std::min(t_far, t1);
        miss = t_near > t_far;
      }
      if (!miss && t_near > 0 && t_near < hit.t) {
        hit.t = t_near;
        hit.texture = &box.texture;
        hit.moving = false;
      }
    }
    return hit;
  }

  static Eigen::Vector3d Shade(const Texture& tex, const Eigen::Vector3d& p) {
    const long cell = static_cast<long>(std::floor(p.x() * tex.frequency)) +
                      static_cast<long>(std::floor(p.y() * tex.frequency)) +
                      static_cast<long>(std::floor(p.z() * tex.frequency));
    const Eigen::Vector3d checker = (cell & 1) ? tex.base : tex.other;
    const double stripes = 0.85 + 0.15 * std::sin(tex.stripe * (p.x() + 0.7 * p.y() + 0.3 * p.z()));
    return checker * stripes;
  }
};

// ---- Options --------------------------------------------------------------------------------

void SyntheticSceneOptions::Visit(OptionVisitor& v) {
  v.Field("width", width, "image width in pixels");
  v.Field("height", height, "image height in pixels");
  v.Field("frames", frames, "number of frames along the camera path");
  v.Field("seed", seed, "seed of the scene layout, textures and path");
  v.Field("fov_degrees", fov_degrees, "horizontal field of view in degrees");
  v.Field("static_objects", static_objects, "spheres and boxes standing in the room");
  v.Field("moving_objects", moving_objects, "spheres that move between frames");
  v.Field("distractor_every", distractor_every, "every k-th frame shows another room (0 = none)");
  v.Field("path_radius", path_radius, "radius of the camera path in metres");
  v.Field("path_step_degrees", path_step_degrees, "advance along the circular path per frame, degrees");
  v.Field("room_half_size", room_half_size, "half the room's side length in metres");
  v.Field("reverse", reverse, "play the sequence backwards (the camera circles the other way round)");
}

void SyntheticSceneOptions::Check() const {
  RequireOption(width >= 8 && width <= 8192, "width", "out of range", "8..8192");
  RequireOption(height >= 8 && height <= 8192, "height", "out of range", "8..8192");
  RequireOption(frames >= 1 && frames <= 1000000, "frames", "out of range", "1..1000000");
  RequireOption(fov_degrees > 10 && fov_degrees < 150, "fov_degrees", "out of range", "10..150");
  RequireOption(static_objects >= 0 && static_objects <= 256, "static_objects", "out of range", "0..256");
  RequireOption(moving_objects >= 0 && moving_objects <= 64, "moving_objects", "out of range", "0..64");
  RequireOption(distractor_every >= 0, "distractor_every", "is negative", ">= 0");
  RequireOption(path_radius >= 0 && path_radius <= 10, "path_radius", "out of range", "0..10 m");
  RequireOption(path_step_degrees >= 0 && path_step_degrees <= 90, "path_step_degrees", "out of range", "0..90");
  RequireOption(room_half_size >= path_radius + 2.2 && room_half_size <= 100, "room_half_size",
                "too small for the camera path and the objects", ">= path_radius + 2.2 and <= 100");
}

// ---- Scene ----------------------------------------------------------------------------------

namespace {

std::unique_ptr<SyntheticScene::Geometry> MakeGeometry(const SyntheticSceneOptions& o, uint64_t seed) {
  Random rng(seed * 0x9E3779B97F4A7C15ull + 0x1234567ull);
  auto g = std::make_unique<SyntheticScene::Geometry>();
  g->half = o.room_half_size;
  for (Texture& wall : g->walls) wall = RandomTexture(rng);
  // Objects stand in a ring between the camera path and the walls, so no camera is ever inside
  // one and every object stays inside the room.
  const double ring_lo = o.path_radius + 1.2, ring_hi = o.room_half_size - 0.9;
  for (int i = 0; i < o.static_objects; ++i) {
    const double rho = rng.Uniform(ring_lo, ring_hi), angle = rng.Uniform(0, 2 * kPi);
    if (i % 2 == 0) {
      Sphere s;
      s.radius = rng.Uniform(0.3, 0.6);
      s.centre = Eigen::Vector3d(rho * std::cos(angle), rho * std::sin(angle), rng.Uniform(s.radius, 2.4));
      s.moving = false;
      s.orbit_radius = s.orbit_angle = s.orbit_speed = 0;
      s.texture = RandomTexture(rng);
      g->spheres.push_back(s);
    } else {
      Box b;
      b.half_size = Eigen::Vector3d(rng.Uniform(0.25, 0.6), rng.Uniform(0.25, 0.6), rng.Uniform(0.3, 1.0));
      b.centre = Eigen::Vector3d(rho * std::cos(angle), rho * std::sin(angle), b.half_size.z());
      b.world_from_box = Eigen::AngleAxisd(rng.Uniform(0, kPi), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      b.texture = RandomTexture(rng);
      g->boxes.push_back(b);
    }
  }
  for (int i = 0; i < o.moving_objects; ++i) {
    Sphere s;
    s.radius = rng.Uniform(0.3, 0.5);
    s.moving = true;
    s.orbit_radius = rng.Uniform(ring_lo, ring_hi);
    s.orbit_angle = rng.Uniform(0, 2 * kPi);
    s.orbit_speed = (rng.Uniform() < 0.5 ? -1 : 1) * rng.Uniform(0.05, 0.15);
    s.centre = Eigen::Vector3d(0, 0, rng.Uniform(s.radius, 2.4));
    s.texture = RandomTexture(rng);
    g->spheres.push_back(s);
  }
  return g;
}

}  // namespace

SyntheticScene::SyntheticScene(const SyntheticSceneOptions& options) : options_(options) {
  options_.Check();
  const uint64_t seed = static_cast<uint64_t>(options_.seed);
  geometry_ = MakeGeometry(options_, seed);
  if (options_.distractor_every > 0) {
    // Another room: larger, furnished differently, other textures.
    SyntheticSceneOptions other = options_;
    other.room_half_size += 1.5;
    other.static_objects = std::max(options_.static_objects, 6);
    distractor_geometry_ = MakeGeometry(other, ~seed);
  }
}

SyntheticScene::~SyntheticScene() = default;
SyntheticScene::SyntheticScene(SyntheticScene&&) noexcept = default;
SyntheticScene& SyntheticScene::operator=(SyntheticScene&&) noexcept = default;

PinholeIntrinsics SyntheticScene::Intrinsics() const {
  PinholeIntrinsics k;
  k.fx = k.fy = 0.5 * options_.width / std::tan(0.5 * options_.fov_degrees * kPi / 180.0);
  k.cx = 0.5 * (options_.width - 1);
  k.cy = 0.5 * (options_.height - 1);
  return k;
}

Rigid3 SyntheticScene::Pose(int frame) const {
  RRR_CHECK(frame >= 0 && frame < options_.frames) << "frame " << frame;
  // Phase and sway amplitudes depend on the seed so that scenes differ in motion too.
  Random rng(static_cast<uint64_t>(options_.seed) * 0x2545F4914F6CDD1Dull + 77);
  const double phase = rng.Uniform(0, 2 * kPi), sway = rng.Uniform(0.3, 0.7);
  const double t = phase + options_.path_step_degrees * kPi / 180.0 * ForwardFrame(frame);
  const Eigen::Vector3d position(options_.path_radius * std::cos(t), options_.path_radius * std::sin(t),
                                 kEyeHeight + 0.25 * std::sin(2.0 * t));
  // Look roughly along the path's tangent and outwards, with yaw sway, pitch and roll.
  const double yaw = t + 0.5 * kPi - 0.4 + sway * std::sin(1.3 * t);
  const double pitch = 0.2 * std::sin(0.7 * t + phase);
  const double roll = 0.12 * std::sin(1.1 * t);
  const Eigen::Vector3d forward(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
  const Eigen::Vector3d right0 = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down0 = forward.cross(right0);
  const Eigen::Vector3d right = std::cos(roll) * right0 + std::sin(roll) * down0;
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d r;
  r.col(0) = right;
  r.col(1) = down;
  r.col(2) = forward;
  return Rigid3(r, position);
}

bool SyntheticScene::IsDistractor(int frame) const {
  const int forward = ForwardFrame(frame);
  return options_.distractor_every > 0 && forward % options_.distractor_every == options_.distractor_every - 1;
}

double SyntheticScene::CastRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, int frame) const {
  return geometry_->Cast(origin, direction, ForwardFrame(frame)).t;
}

Frame SyntheticScene::Render(int frame) const {
  const Geometry& g = IsDistractor(frame) ? *distractor_geometry_ : *geometry_;
  const PinholeIntrinsics k = Intrinsics();
  const Rigid3 pose = Pose(frame);
  const Eigen::Matrix3d& r = pose.rotation();
  const Eigen::Vector3d& o = pose.translation();
  Frame f;
  f.image = cv::Mat(options_.height, options_.width, CV_8UC3);
  f.depth = cv::Mat(options_.height, options_.width, CV_32FC1);
  f.dynamic_mask = cv::Mat(options_.height, options_.width, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < options_.height; ++v) {
    cv::Vec3b* rgb = f.image.ptr<cv::Vec3b>(v);
    float* depth = f.depth.ptr<float>(v);
    uint8_t* moving = f.dynamic_mask.ptr<uint8_t>(v);
    for (int u = 0; u < options_.width; ++u) {
      // Camera ray with z = 1, so the hit's ray parameter is its z-depth.
      const Eigen::Vector3d d = r * k.Ray(u, v);
      const Geometry::Hit hit = g.Cast(o, d, ForwardFrame(frame));
      RRR_CHECK(std::isfinite(hit.t)) << "ray left the closed room";
      depth[u] = static_cast<float>(hit.t);
      moving[u] = hit.moving ? 255 : 0;
      const Eigen::Vector3d c = Geometry::Shade(*hit.texture, o + hit.t * d);
      for (int ch = 0; ch < 3; ++ch)
        rgb[u][ch] = static_cast<uint8_t>(std::lround(255.0 * std::clamp(c[ch], 0.0, 1.0)));
    }
  }
  f.intrinsics = k;
  f.world_from_cam = pose;
  f.has_pose = true;
  f.timestamp = frame / 10.0;
  f.index = frame;
  f.name = std::to_string(frame);
  f.metric = true;
  f.dynamic = options_.moving_objects > 0;
  f.distractor = IsDistractor(frame);
  FinalizeFrame(f, "synthetic scene seed " + std::to_string(options_.seed));
  return f;
}

// ---- As a sequence and a dataset ------------------------------------------------------------

SequencePtr MakeSyntheticSequence(const SyntheticSceneOptions& options, const std::string& name) {
  auto scene = std::make_shared<const SyntheticScene>(options);
  std::vector<FrameRecord> records(options.frames);
  const PinholeIntrinsics k = scene->Intrinsics();
  for (int i = 0; i < options.frames; ++i) {
    FrameRecord& rec = records[i];
    rec.name = std::to_string(i);
    rec.timestamp = i / 10.0;
    rec.has_pose = true;
    rec.world_from_cam = scene->Pose(i);
    rec.has_intrinsics = true;
    rec.intrinsics = k;
    rec.width = options.width;
    rec.height = options.height;
    rec.distractor = scene->IsDistractor(i);
  }
  SequenceInfo info;
  info.dataset = "synthetic";
  info.name = name;
  info.metric = true;
  info.dynamic = options.moving_objects > 0;
  return std::make_shared<Sequence>(
      info, std::move(records), [scene](const FrameRecord& rec) { return scene->Render(static_cast<int>(rec.index)); });
}

int WriteSyntheticSequence(const SyntheticSceneOptions& options, const std::string& out_dir) {
  const SyntheticScene scene(options);
  std::vector<double> timestamps;
  std::vector<Rigid3> poses;
  for (int i = 0; i < scene.num_frames(); ++i) {
    const Frame f = scene.Render(i);
    WriteFrameToFolder(out_dir, i, f);
    timestamps.push_back(f.timestamp);
    poses.push_back(f.world_from_cam);
  }
  WriteFolderTrajectory(out_dir, timestamps, poses);
  return scene.num_frames();
}

namespace {

class SyntheticDataset : public Dataset {
 public:
  explicit SyntheticDataset(const DatasetOptions& o) {
    o.RequireKnownParams(
        {"scenes", "frames", "width", "height", "seed", "moving_objects", "distractor_every", "reverse"});
    auto get = [&](const char* key, int64_t fallback) -> int64_t {
      const std::string v = o.Param(key);
      if (v.empty()) return fallback;
      try {
        std::size_t used = 0;
        const long long x = std::stoll(v, &used);
        if (used != v.size()) throw std::invalid_argument(v);
        return x;
      } catch (const std::exception&) {
        throw InputError("option", std::string("params.") + key, "'" + v + "' is not an integer", "an integer");
      }
    };
    const int64_t scenes = get("scenes", 4);
    if (scenes < 1 || scenes > 100000) throw InputError("option", "params.scenes", "out of range", "1..100000");
    base_.frames = static_cast<int>(get("frames", base_.frames));
    base_.width = static_cast<int>(get("width", base_.width));
    base_.height = static_cast<int>(get("height", base_.height));
    base_.seed = get("seed", 0);
    base_.moving_objects = static_cast<int>(get("moving_objects", 0));
    base_.distractor_every = static_cast<int>(get("distractor_every", 0));
    const int64_t reverse = get("reverse", 0);
    if (reverse != 0 && reverse != 1) throw InputError("option", "params.reverse", "out of range", "0 or 1");
    base_.reverse = reverse == 1;
    base_.Check();
    std::vector<std::string> all;
    for (int64_t i = 0; i < scenes; ++i) all.push_back(SceneName(i));
    names_ = FilterSequences(all, o);
  }
  DatasetInfo Info() const override {
    return {"synthetic", "procedural rooms rendered exactly on the CPU (data_loaders/synthetic_scene.h)",
            true,        base_.moving_objects > 0,
            true,        true};
  }
  std::vector<std::string> ListSequences() const override { return names_; }
  SequencePtr OpenSequence(const std::string& name) const override {
    if (std::find(names_.begin(), names_.end(), name) != names_.end()) {
      SyntheticSceneOptions o = base_;
      o.seed = base_.seed + std::stoll(name.substr(6));  // "scene_NNN"
      return MakeSyntheticSequence(o, name);
    }
    throw InputError("synthetic", name, "no such sequence", "scene_NNN from ListSequences()");
  }

 private:
  static std::string SceneName(int64_t i) {
    char buffer[32];
    std::snprintf(buffer, sizeof(buffer), "scene_%03lld", static_cast<long long>(i));
    return buffer;
  }
  SyntheticSceneOptions base_;
  std::vector<std::string> names_;
};

}  // namespace

void RegisterSyntheticDataset(DatasetRegistry& registry) {
  registry.Register("synthetic",
                    "procedural rooms with exact depth and poses (params: scenes, frames, width, "
                    "height, seed, moving_objects, distractor_every, reverse)",
                    [](const DatasetOptions& o) { return std::make_unique<SyntheticDataset>(o); });
}

}  // namespace rrr
