// rrr/stream/reconstruction_writer: incremental per-frame and aggregate outputs of a reconstruction.
#include "rrr/stream/reconstruction_writer.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <unordered_map>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/core/log.h"
#include "rrr/geometry/rotation.h"
#include "rrr/io/npy.h"
#include "rrr/io/npz.h"
#include "rrr/io/ply.h"
#include "rrr/io/text_format.h"

namespace rrr {
namespace fs = std::filesystem;

namespace {

const char* ResetName(ResetReason r) {
  switch (r) {
    case ResetReason::kNone: return "none";
    case ResetReason::kLossOfTrack: return "loss_of_track";
    case ResetReason::kLengthCap: return "length_cap";
    case ResetReason::kDrought: return "drought";
  }
  return "unknown";
}

std::string TumLine(double stamp, const Rigid3& world_from_cam) {
  const Eigen::Vector4d q = QuaternionToXyzw(world_from_cam.quaternion());
  const Eigen::Vector3d& t = world_from_cam.translation();
  std::string out = FormatDouble(stamp);
  for (int k = 0; k < 3; ++k) out += " " + FormatDouble(t[k]);
  for (int k = 0; k < 4; ++k) out += " " + FormatDouble(q[k]);
  return out + "\n";
}

constexpr const char* kTumHeader = "# timestamp tx ty tz qx qy qz qw (camera-to-world, OpenCV camera axes)\n";

struct VoxelKey {
  int64_t x, y, z;
  bool operator==(const VoxelKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct VoxelKeyHash {
  size_t operator()(const VoxelKey& k) const {
    return static_cast<size_t>(k.x * 73856093LL ^ k.y * 19349663LL ^ k.z * 83492791LL);
  }
};
struct VoxelAccumulator {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double r = 0, g = 0, b = 0, confidence = 0;
  int64_t count = 0;
};

}  // namespace

void WriterOptions::Visit(OptionVisitor& v) {
  v.Field("color", color, "write color/NNNNNN.png");
  v.Field("depth", depth, "write depth/ and conf/NNNNNN.npy");
  v.Field("cameras", cameras, "write camera/NNNNNN.npz");
  v.Field("points", points, "write points.ply");
  v.Field("colmap", colmap, "write the colmap/ text model");
  v.Field("point_confidence_quantile", point_confidence_quantile,
          "per frame, keep pixels whose confidence is at least this quantile (0 keeps all)");
  v.Field("point_stride", point_stride, "unproject every N-th pixel in x and y");
  v.Field("voxel_size", voxel_size, "average the points per voxel of this size (0 = off)");
  v.Field("stats_every", stats_every, "a run_stats.jsonl line every N frames (0 = none)");
  v.Field("progress", progress, "progress bar on a terminal");
}

void WriterOptions::Check() const {
  RequireOption(point_confidence_quantile >= 0.0 && point_confidence_quantile < 1.0, "output.point_confidence_quantile",
                "out of range", "a value in [0, 1)");
  RequireOption(point_stride >= 1, "output.point_stride", "must be at least 1", "an integer >= 1");
  RequireOption(voxel_size >= 0.0 && std::isfinite(voxel_size), "output.voxel_size", "must not be negative",
                "0 (off) or a positive size");
  RequireOption(stats_every >= 0, "output.stats_every", "must not be negative", "an integer >= 0");
}

std::string OutputIndexName(int64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06lld", static_cast<long long>(index));
  return buf;
}

struct ReconstructionWriter::Impl {
  WriterOptions options;
  fs::path dir;
  int64_t expected = -1;
  int64_t next_output = 0;
  int64_t frames_seen = 0;
  WriterSummary summary;
  std::unique_ptr<AtomicFileWriter> tum, keyframes, stats, cameras_txt, images_txt, points_txt;
  std::unique_ptr<PlyStreamWriter> ply;
  std::unordered_map<VoxelKey, VoxelAccumulator, VoxelKeyHash> voxels;
  bool first_event = true;
  int64_t next_point_id = 1;
  // Segments: id, first / last stream frame, accepted frames.
  struct Segment {
    int id;
    int64_t first, last, frames;
  };
  std::vector<Segment> segments;
  bool tty = false;

  void Event(const nlohmann::json& e) {
    keyframes->Write(std::string(first_event ? "\n    " : ",\n    ") + e.dump());
    first_event = false;
  }

  void AddPoint(const Eigen::Vector3d& p, const std::array<uint8_t, 3>& c, float conf) {
    if (options.voxel_size > 0.0) {
      const VoxelKey key{static_cast<int64_t>(std::floor(p.x() / options.voxel_size)),
                         static_cast<int64_t>(std::floor(p.y() / options.voxel_size)),
                         static_cast<int64_t>(std::floor(p.z() / options.voxel_size))};
      VoxelAccumulator& a = voxels[key];
      a.sum += p;
      a.r += c[0];
      a.g += c[1];
      a.b += c[2];
      a.confidence = std::max<double>(a.confidence, conf);
      ++a.count;
      return;
    }
    EmitPoint(p, c, conf);
  }

  void EmitPoint(const Eigen::Vector3d& p, const std::array<uint8_t, 3>& c, float conf) {
    if (ply) ply->Add(p, c, conf);
    if (points_txt) {
      // POINT3D_ID X Y Z R G B ERROR (empty track: the points come from depth maps, not matches)
      points_txt->Write(std::to_string(next_point_id++) + " " + FormatDouble(p.x()) + " " + FormatDouble(p.y()) + " " +
                        FormatDouble(p.z()) + " " + std::to_string(c[0]) + " " + std::to_string(c[1]) + " " +
                        std::to_string(c[2]) + " 0\n");
    }
    ++summary.points;
  }

  void Progress(const ReconstructedFrame& f) {
    if (!tty) return;
    const int width = 30;
    std::string bar;
    if (expected > 0) {
      const int filled = static_cast<int>(width * std::min<double>(1.0, double(frames_seen) / expected));
      bar = "[" + std::string(filled, '=') + std::string(width - filled, ' ') + "] " + std::to_string(frames_seen) +
            "/" + std::to_string(expected);
    } else {
      bar = std::to_string(frames_seen) + " frames";
    }
    std::fprintf(stderr, "\r%s  segment %d  keyframes+cache %zu   ", bar.c_str(), f.segment, f.cache.size());
    std::fflush(stderr);
  }
};

ReconstructionWriter::ReconstructionWriter(const std::string& out_dir, const WriterOptions& options,
                                           const std::string& options_yaml, int64_t expected_frames)
    : impl_(std::make_unique<Impl>()), out_dir_(out_dir) {
  options.Check();
  Impl& m = *impl_;
  m.options = options;
  m.dir = out_dir;
  m.expected = expected_frames;
  m.tty = options.progress && isatty(fileno(stderr));
  CreateDirectories(out_dir);
  // Temporaries of an earlier run into this folder that was killed (SIGKILL) mid-write.
  if (const int stale = RemoveStaleTemporaries(out_dir)) {
    RRR_LOG(kInfo) << out_dir << ": removed " << stale << " temporary file(s) of an interrupted earlier run";
  }
  if (options.color) CreateDirectories((m.dir / "color").string());
  if (options.depth) {
    CreateDirectories((m.dir / "depth").string());
    CreateDirectories((m.dir / "conf").string());
  }
  if (options.cameras) CreateDirectories((m.dir / "camera").string());
  WriteFileAtomic((m.dir / "options.yaml").string(), options_yaml);
  m.tum = std::make_unique<AtomicFileWriter>((m.dir / "trajectory.tum").string());
  m.tum->Write(kTumHeader);
  m.keyframes = std::make_unique<AtomicFileWriter>((m.dir / "keyframes.json").string());
  m.keyframes->Write("{\n  \"events\": [");
  m.stats = std::make_unique<AtomicFileWriter>((m.dir / "run_stats.jsonl").string());
  if (options.points) m.ply = std::make_unique<PlyStreamWriter>((m.dir / "points.ply").string(), true, true);
  if (options.colmap) {
    CreateDirectories((m.dir / "colmap").string());
    m.cameras_txt = std::make_unique<AtomicFileWriter>((m.dir / "colmap" / "cameras.txt").string());
    m.cameras_txt->Write("# Camera list with one line of data per camera:\n"
                         "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n");
    m.images_txt = std::make_unique<AtomicFileWriter>((m.dir / "colmap" / "images.txt").string());
    m.images_txt->Write("# Image list with two lines of data per image:\n"
                        "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
                        "#   POINTS2D[] as (X, Y, POINT3D_ID)\n");
    m.points_txt = std::make_unique<AtomicFileWriter>((m.dir / "colmap" / "points3D.txt").string());
    m.points_txt->Write("# 3D point list with one line of data per point:\n"
                        "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n");
  }
}

ReconstructionWriter::~ReconstructionWriter() = default;

void ReconstructionWriter::Write(const ReconstructedFrame& f) {
  Impl& m = *impl_;
  ++m.frames_seen;
  if (m.segments.empty() || m.segments.back().id != f.segment) {
    m.segments.push_back({f.segment, f.frame, f.frame, 0});
  }
  m.segments.back().last = f.frame;
  for (int64_t id : f.evicted) {
    if (id != f.frame || f.accepted) m.Event({{"frame", f.frame}, {"type", "eviction"}, {"evicted", id}, {"reason", "context"}});
  }
  if (!f.accepted) {
    m.Event({{"frame", f.frame}, {"type", "rejection"}, {"name", f.name}, {"score", f.score}});
    ++m.summary.rejected;
    m.Progress(f);
    return;
  }
  const int64_t out = m.next_output++;
  ++m.segments.back().frames;
  const std::string stem = OutputIndexName(out);
  nlohmann::json frame_event = {{"frame", f.frame},        {"type", "frame"},     {"output", out},
                                {"source_index", f.source_index}, {"name", f.name}, {"segment", f.segment},
                                {"score", f.score},        {"cache", f.cache}};
  m.Event(frame_event);
  if (f.keyframe) m.Event({{"frame", f.frame}, {"type", "admission"}, {"forced", f.forced_keyframe}});
  if (f.culled) m.Event({{"frame", f.frame}, {"type", "eviction"}, {"evicted", *f.culled}, {"reason", "culled"}});
  if (f.reset != ResetReason::kNone) {
    m.Event({{"frame", f.frame},
             {"type", "reset"},
             {"reason", ResetName(f.reset)},
             {"bridge", f.bridge},
             {"accepted", f.replay.accepted},
             {"scale", f.replay.scale}});
  }

  const int64_t n = static_cast<int64_t>(f.width) * f.height;
  RRR_CHECK(static_cast<int64_t>(f.depth.size()) == n && static_cast<int64_t>(f.confidence.size()) == n)
      << "depth / confidence of frame " << f.frame << " do not match its size";
  if (m.options.color) {
    cv::Mat rgb(f.height, f.width, CV_8UC3, const_cast<uint8_t*>(f.color.pixels.data())), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    std::vector<uint8_t> png;
    RRR_CHECK(cv::imencode(".png", bgr, png)) << "PNG encoding failed";
    WriteFileAtomic((m.dir / "color" / (stem + ".png")).string(), std::string(png.begin(), png.end()));
  }
  if (m.options.depth) {
    WriteNpy((m.dir / "depth" / (stem + ".npy")).string(), MakeNpyFloat32({f.height, f.width}, f.depth.data()));
    WriteNpy((m.dir / "conf" / (stem + ".npy")).string(), MakeNpyFloat32({f.height, f.width}, f.confidence.data()));
  }
  if (m.options.cameras) {
    const Eigen::Matrix4d pose = f.world_from_cam.Matrix();
    const Eigen::Matrix3d k = f.intrinsics.Matrix();
    float pose_f[16], k_f[9];
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) pose_f[r * 4 + c] = static_cast<float>(pose(r, c));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) k_f[r * 3 + c] = static_cast<float>(k(r, c));
    WriteNpz((m.dir / "camera" / (stem + ".npz")).string(),
             {{"pose", MakeNpyFloat32({4, 4}, pose_f)}, {"intrinsics", MakeNpyFloat32({3, 3}, k_f)}});
  }
  m.tum->Write(TumLine(static_cast<double>(f.frame), f.world_from_cam));
  if (m.cameras_txt) {
    const PinholeIntrinsics& k = f.intrinsics;
    m.cameras_txt->Write(std::to_string(out + 1) + " PINHOLE " + std::to_string(f.width) + " " +
                         std::to_string(f.height) + " " + FormatDouble(k.fx) + " " + FormatDouble(k.fy) + " " +
                         FormatDouble(k.cx) + " " + FormatDouble(k.cy) + "\n");
    const Eigen::Quaterniond q = f.cam_from_world.quaternion();
    const Eigen::Vector3d& t = f.cam_from_world.translation();
    m.images_txt->Write(std::to_string(out + 1) + " " + FormatDouble(q.w()) + " " + FormatDouble(q.x()) + " " +
                        FormatDouble(q.y()) + " " + FormatDouble(q.z()) + " " + FormatDouble(t.x()) + " " +
                        FormatDouble(t.y()) + " " + FormatDouble(t.z()) + " " + std::to_string(out + 1) + " " + stem +
                        ".png\n\n");
  }
  if (m.ply || m.points_txt) {
    float threshold = -std::numeric_limits<float>::infinity();
    if (m.options.point_confidence_quantile > 0.0) {
      std::vector<float> sorted = f.confidence;
      const size_t at = static_cast<size_t>(m.options.point_confidence_quantile * (sorted.size() - 1));
      std::nth_element(sorted.begin(), sorted.begin() + at, sorted.end());
      threshold = sorted[at];
    }
    const PinholeIntrinsics& k = f.intrinsics;
    for (int v = 0; v < f.height; v += m.options.point_stride) {
      for (int u = 0; u < f.width; u += m.options.point_stride) {
        const int64_t p = static_cast<int64_t>(v) * f.width + u;
        const float d = f.depth[p], c = f.confidence[p];
        if (!(d > 0.0f) || !std::isfinite(d) || !(c >= threshold)) continue;
        const Eigen::Vector3d cam = d * k.Ray(u, v);
        const uint8_t* rgb = f.color.pixels.data() + p * 3;
        m.AddPoint(f.world_from_cam * cam, {rgb[0], rgb[1], rgb[2]}, c);
      }
    }
  }
  ++m.summary.frames_written;
  m.Progress(f);
}

void ReconstructionWriter::RecordSkipped(const SkippedFrame& s) {
  impl_->Event({{"type", "skipped"}, {"source_index", s.source_index}, {"name", s.name}, {"reason", s.reason}});
  ++impl_->summary.skipped;
}

void ReconstructionWriter::WriteStats(const RunStatsSample& sample) { impl_->stats->Write(sample.ToJson() + "\n"); }

WriterSummary ReconstructionWriter::Finish(const std::vector<int64_t>& final_keyframes, const StreamSummary* refined) {
  Impl& m = *impl_;
  if (m.tty) std::fprintf(stderr, "\n");
  for (const auto& [key, a] : m.voxels) {
    const double n = static_cast<double>(a.count);
    m.EmitPoint(a.sum / n,
                {static_cast<uint8_t>(std::lround(a.r / n)), static_cast<uint8_t>(std::lround(a.g / n)),
                 static_cast<uint8_t>(std::lround(a.b / n))},
                static_cast<float>(a.confidence));
  }
  m.voxels.clear();
  nlohmann::json segments = nlohmann::json::array();
  for (const auto& s : m.segments) {
    segments.push_back({{"segment", s.id}, {"first_frame", s.first}, {"last_frame", s.last}, {"frames", s.frames}});
  }
  m.keyframes->Write("\n  ],\n  \"segments\": " + segments.dump() +
                     ",\n  \"final_keyframes\": " + nlohmann::json(final_keyframes).dump() + "\n}\n");
  m.keyframes->Commit();
  m.tum->Commit();
  m.stats->Commit();
  if (m.ply) m.ply->Finish();
  if (m.cameras_txt) {
    m.cameras_txt->Commit();
    m.images_txt->Commit();
    m.points_txt->Commit();
  }
  if (refined != nullptr && refined->refined) {
    std::string text = kTumHeader;
    for (size_t k = 0; k < refined->refined_frames.size(); ++k) {
      text += TumLine(static_cast<double>(refined->refined_frames[k]), refined->refined_cam_from_world[k].Inverse());
    }
    WriteFileAtomic((m.dir / "trajectory_refined.tum").string(), text);
  }
  return m.summary;
}

}  // namespace rrr
