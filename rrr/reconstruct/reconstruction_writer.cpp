// rrr/reconstruct/reconstruction_writer: incremental per-frame and aggregate outputs of a reconstruction.
#include "rrr/reconstruct/reconstruction_writer.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <tuple>
#include <unordered_map>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/core/log.h"
#include "rrr/export/exporters.h"
#include "rrr/export/frame_points.h"
#include "rrr/export/pictures.h"
#include "rrr/io/image_io.h"
#include "rrr/geometry/rotation.h"
#include "rrr/io/npy.h"
#include "rrr/io/ply.h"
#include "rrr/io/safetensors.h"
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
  bool operator<(const VoxelKey& o) const { return std::tie(x, y, z) < std::tie(o.x, o.y, o.z); }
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
  v.Field("colmap", colmap, "write the colmap/ model with tracks (needs output.depth and output.cameras)");
  v.Field("nerfstudio", nerfstudio, "write transforms.json (needs output.cameras and output.color)");
  v.Field("pictures", pictures, "write depth_vis/ and conf_vis/NNNNNN.png (viridis) and trajectory.png");
  v.Field("glb", glb, "write scene.glb (glTF: points.ply's points, camera frustums, trajectory)");
  hand_off.Visit(v);
  v.Field("voxel_size", voxel_size, "average the points per voxel of this size (0 = off)");
  v.Field("stats_every", stats_every, "a run_stats.jsonl line every N frames (0 = none)");
  v.Field("progress", progress, "progress bar on a terminal");
  v.Field("resume_interval_s", resume_interval_s,
          "seconds of run time between resume snapshots (0 = after every frame, negative = none: no --resume)");
}

void WriterOptions::Check() const {
  hand_off.Check("output.");
  RequireOption(voxel_size >= 0.0 && std::isfinite(voxel_size), "output.voxel_size", "must not be negative",
                "0 (off) or a positive size");
  RequireOption(stats_every >= 0, "output.stats_every", "must not be negative", "an integer >= 0");
  RequireOption(std::isfinite(resume_interval_s), "output.resume_interval_s", "not a number",
                "seconds (0 = every frame, negative = no resume state)");
  RequireOption(!colmap || (depth && cameras), "output.colmap", "needs output.depth and output.cameras",
                "output.colmap=false, or the depth maps and cameras its tracks are made from");
  RequireOption(!nerfstudio || (cameras && color), "output.nerfstudio", "needs output.cameras and output.color",
                "output.nerfstudio=false, or the cameras and images transforms.json points to");
  RequireOption(!glb || cameras, "output.glb", "needs output.cameras", "output.glb=false, or the cameras it draws");
}

std::string ResumeDirectory(const std::string& out_dir) { return (fs::path(out_dir) / "resume").string(); }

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
  std::unique_ptr<AtomicFileWriter> tum, keyframes, stats;
  std::unique_ptr<PlyStreamWriter> ply;
  std::unordered_map<VoxelKey, VoxelAccumulator, VoxelKeyHash> voxels;
  bool first_event = true;
  std::vector<WrittenSegment> segments;
  bool tty = false;
  bool resumable = false;
  fs::path resume_dir;

  // An aggregate file: a pid-named temporary, or (resumable) resume/<part>.part, fresh or cut back to
  // `resume_at` bytes.
  std::unique_ptr<AtomicFileWriter> Open(const fs::path& destination, const std::string& part, int64_t resume_at) {
    if (!resumable) return std::make_unique<AtomicFileWriter>(destination.string());
    return std::make_unique<AtomicFileWriter>(destination.string(), (resume_dir / (part + ".part")).string(),
                                              resume_at);
  }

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
    EmitPointTo(ply.get(), p, c, conf);
  }

  void EmitPointTo(PlyStreamWriter* ply_out, const Eigen::Vector3d& p, const std::array<uint8_t, 3>& c, float conf) {
    if (ply_out) ply_out->Add(p, c, conf);
    ++summary.points;
  }

  std::chrono::steady_clock::time_point progress_start = std::chrono::steady_clock::now();
  int64_t progress_first_frames = 0;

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
    // Frames per second of this process (a resumed run counts from its resume).
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - progress_start).count();
    const double fps = seconds > 0 ? static_cast<double>(frames_seen - progress_first_frames) / seconds : 0.0;
    std::fprintf(
        stderr, "\r%s  %.2f frames/s  %lld accepted  %lld rejected  segment %d  keyframes+cache %zu  %.0f MB   ",
        bar.c_str(), fps, static_cast<long long>(summary.frames_written), static_cast<long long>(summary.rejected),
        f.segment, f.cache.size(), static_cast<double>(CurrentResidentBytes()) / (1 << 20));
    std::fflush(stderr);
  }
};

namespace {

// The working files of a resumable writer, by part name.
constexpr const char* kParts[] = {"trajectory.tum", "keyframes.json", "run_stats.jsonl", "points.ply"};

int64_t PartLength(const nlohmann::json& state, const std::string& part) {
  const auto& lengths = state.at("part_bytes");
  return lengths.contains(part) ? lengths.at(part).get<int64_t>() : -1;
}

}  // namespace

ReconstructionWriter::ReconstructionWriter(const std::string& out_dir, const WriterOptions& options,
                                           const std::string& options_yaml, int64_t expected_frames,
                                           const SafetensorsReader* resume)
    : impl_(std::make_unique<Impl>()), out_dir_(out_dir) {
  options.Check();
  Impl& m = *impl_;
  m.options = options;
  m.dir = out_dir;
  m.expected = expected_frames;
  m.tty = options.progress && isatty(fileno(stderr));
  m.resumable = resume != nullptr || options.resume_interval_s >= 0.0;
  m.resume_dir = ResumeDirectory(out_dir);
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
  if (options.pictures) {
    CreateDirectories((m.dir / "depth_vis").string());
    CreateDirectories((m.dir / "conf_vis").string());
  }
  WriteFileAtomic((m.dir / "options.yaml").string(), options_yaml);
  if (m.resumable) CreateDirectories(m.resume_dir.string());

  nlohmann::json state;
  if (resume != nullptr) {
    const auto found = resume->metadata().find("writer");
    if (found == resume->metadata().end())
      throw InputError(resume->path(), "__metadata__.writer", "missing", "a saved writer state");
    try {
      state = nlohmann::json::parse(found->second);
      m.next_output = state.at("next_output").get<int64_t>();
      m.frames_seen = state.at("frames_seen").get<int64_t>();
      m.progress_first_frames = m.frames_seen;
      m.summary.frames_written = state.at("frames_written").get<int64_t>();
      m.summary.rejected = state.at("rejected").get<int64_t>();
      m.summary.skipped = state.at("skipped").get<int64_t>();
      m.summary.points = state.at("points").get<int64_t>();
      m.first_event = state.at("first_event").get<bool>();
      for (const auto& seg : state.at("segments")) {
        m.segments.push_back({seg.at(0).get<int>(), seg.at(1).get<int64_t>(), seg.at(2).get<int64_t>(),
                              seg.at(3).get<int64_t>(), seg.size() > 4 ? seg.at(4).get<double>() : 1.0,
                              seg.size() > 5 && seg.at(5).get<bool>()});
      }
      for (const char* part : kParts) PartLength(state, part);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(resume->path(), "__metadata__.writer", e.what(), "the saved writer state rrr writes");
    }
    if (options.voxel_size > 0.0 && m.summary.frames_written > 0) {
      const SafetensorsTensorInfo* keys = resume->Find("writer.voxel_keys");
      const SafetensorsTensorInfo* sums = resume->Find("writer.voxel_sums");
      const SafetensorsTensorInfo* counts = resume->Find("writer.voxel_counts");
      if (keys == nullptr || sums == nullptr || counts == nullptr || keys->dtype != "I64" || sums->dtype != "F64" ||
          counts->dtype != "I64" || keys->shape.size() != 2 || keys->shape[1] != 3 || sums->shape.size() != 2 ||
          sums->shape[1] != 7 || counts->shape.size() != 1 || keys->shape[0] != sums->shape[0] ||
          keys->shape[0] != counts->shape[0]) {
        throw InputError(resume->path(), "writer.voxel_*", "missing or malformed",
                         "voxel keys (n, 3) I64, sums (n, 7) F64, counts (n) I64");
      }
      const auto* k = reinterpret_cast<const int64_t*>(resume->Data(*keys));
      const auto* a = reinterpret_cast<const double*>(resume->Data(*sums));
      const auto* c = reinterpret_cast<const int64_t*>(resume->Data(*counts));
      for (int64_t i = 0; i < keys->shape[0]; ++i) {
        VoxelAccumulator& v = m.voxels[VoxelKey{k[3 * i], k[3 * i + 1], k[3 * i + 2]}];
        v.sum = Eigen::Vector3d(a[7 * i], a[7 * i + 1], a[7 * i + 2]);
        v.r = a[7 * i + 3];
        v.g = a[7 * i + 4];
        v.b = a[7 * i + 5];
        v.confidence = a[7 * i + 6];
        v.count = c[i];
      }
    }
  }
  const bool fresh = resume == nullptr;
  auto at = [&](const std::string& part) { return fresh ? int64_t{-1} : PartLength(state, part); };
  if (options.live) {
    // In place (its own working file; the commit's rename is then a no-op), flushed after every frame.
    const std::string tum = (m.dir / "trajectory.tum").string();
    m.tum = std::make_unique<AtomicFileWriter>(tum, tum, -1);
  } else {
    m.tum = m.Open(m.dir / "trajectory.tum", "trajectory.tum", at("trajectory.tum"));
  }
  if (fresh) m.tum->Write(kTumHeader);
  m.keyframes = m.Open(m.dir / "keyframes.json", "keyframes.json", at("keyframes.json"));
  if (fresh) m.keyframes->Write("{\n  \"events\": [");
  m.stats = m.Open(m.dir / "run_stats.jsonl", "run_stats.jsonl", at("run_stats.jsonl"));
  if (options.points) {
    const std::string ply = (m.dir / "points.ply").string();
    if (!m.resumable) {
      m.ply = std::make_unique<PlyStreamWriter>(ply, true, true);
    } else {
      const int64_t count = fresh ? 0 : state.at("ply_points").get<int64_t>();
      m.ply = std::make_unique<PlyStreamWriter>(ply, (m.resume_dir / "points.ply.part").string(), at("points.ply"),
                                                count, true, true);
    }
  }
}

void ReconstructionWriter::SaveState(SafetensorsWriter& out) const {
  const Impl& m = *impl_;
  RRR_CHECK(m.resumable) << "ReconstructionWriter::SaveState on a writer that is not resumable";
  nlohmann::json state;
  state["next_output"] = m.next_output;
  state["frames_seen"] = m.frames_seen;
  state["frames_written"] = m.summary.frames_written;
  state["rejected"] = m.summary.rejected;
  state["skipped"] = m.summary.skipped;
  state["points"] = m.summary.points;
  state["first_event"] = m.first_event;
  nlohmann::json segments = nlohmann::json::array();
  for (const auto& seg : m.segments)
    segments.push_back({seg.id, seg.first, seg.last, seg.frames, seg.scale, seg.metric});
  state["segments"] = segments;
  nlohmann::json& bytes = state["part_bytes"];
  bytes["trajectory.tum"] = m.tum->Flush();
  bytes["keyframes.json"] = m.keyframes->Flush();
  bytes["run_stats.jsonl"] = m.stats->Flush();
  if (m.ply) {
    bytes["points.ply"] = m.ply->Flush();
    state["ply_points"] = m.ply->count();
  }
  out.SetMetadata("writer", state.dump());
  if (!m.voxels.empty()) {
    std::vector<int64_t> keys, counts;
    std::vector<double> sums;
    for (const auto& [key, a] : m.voxels) {
      keys.insert(keys.end(), {key.x, key.y, key.z});
      sums.insert(sums.end(), {a.sum.x(), a.sum.y(), a.sum.z(), a.r, a.g, a.b, a.confidence});
      counts.push_back(a.count);
    }
    const int64_t n = static_cast<int64_t>(counts.size());
    out.Add("writer.voxel_keys", "I64", {n, 3}, keys.data(), keys.size() * sizeof(int64_t));
    out.Add("writer.voxel_sums", "F64", {n, 7}, sums.data(), sums.size() * sizeof(double));
    out.Add("writer.voxel_counts", "I64", {n}, counts.data(), counts.size() * sizeof(int64_t));
  }
}

const WriterSummary& ReconstructionWriter::summary() const { return impl_->summary; }

ReconstructionWriter::~ReconstructionWriter() = default;

void ReconstructionWriter::Write(const ReconstructedFrame& f) {
  Impl& m = *impl_;
  ++m.frames_seen;
  if (m.segments.empty() || m.segments.back().id != f.segment) {
    m.segments.push_back({f.segment, f.frame, f.frame, 0});
  }
  m.segments.back().last = f.frame;
  if (f.metric_anchor) {
    const MetricAnchorEvent& a = *f.metric_anchor;
    nlohmann::json event = {{"frame", f.frame},     {"type", "metric_anchor"}, {"frames", a.frames},
                            {"missing", a.missing}, {"pixels", a.pixels},      {"used", a.used}};
    event["scale"] = a.scale ? nlohmann::json(*a.scale) : nlohmann::json(nullptr);
    if (!a.scale) event["reason"] = a.reason;
    m.Event(event);
  }
  for (int64_t id : f.evicted) {
    if (id != f.frame || f.accepted)
      m.Event({{"frame", f.frame}, {"type", "eviction"}, {"evicted", id}, {"reason", "context"}});
  }
  auto reset_event = [&] {
    if (f.reset == ResetReason::kNone) return;
    m.Event({{"frame", f.frame},
             {"type", "reset"},
             {"reason", ResetName(f.reset)},
             {"bridge", f.bridge},
             {"accepted", f.replay.accepted},
             {"scale", f.replay.scale}});
  };
  if (!f.accepted) {
    m.Event({{"frame", f.frame}, {"type", "rejection"}, {"name", f.name}, {"score", f.score}});
    // A loss-of-track reset happens on the rejection that ends the track.
    reset_event();
    ++m.summary.rejected;
    m.Progress(f);
    return;
  }
  const int64_t out = m.next_output++;
  ++m.segments.back().frames;
  // A reset frame's depth may already carry the next segment's scale (depth_ransac): it speaks for
  // its segment only when it is the segment's first accepted frame.
  if (f.reset == ResetReason::kNone || m.segments.back().frames == 1) {
    m.segments.back().scale = f.scale_factor;
    m.segments.back().metric = f.metric;
  }
  const std::string stem = OutputIndexName(out);
  nlohmann::json frame_event = {
      {"frame", f.frame}, {"type", "frame"},      {"output", out},    {"source_index", f.source_index},
      {"name", f.name},   {"segment", f.segment}, {"score", f.score}, {"cache", f.cache}};
  if (f.aligned_edges >= 0) frame_event["aligned_edges"] = f.aligned_edges;
  m.Event(frame_event);
  if (f.keyframe) m.Event({{"frame", f.frame}, {"type", "admission"}, {"forced", f.forced_keyframe}});
  if (f.culled) m.Event({{"frame", f.frame}, {"type", "eviction"}, {"evicted", *f.culled}, {"reason", "culled"}});
  reset_event();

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
  if (m.options.pictures) {
    WriteImage8((m.dir / "depth_vis" / (stem + ".png")).string(), DepthPicture(f.depth.data(), f.width, f.height));
    WriteImage8((m.dir / "conf_vis" / (stem + ".png")).string(),
                ConfidencePicture(f.confidence.data(), f.width, f.height));
  }
  if (m.options.cameras) WriteCameraFile((m.dir / "camera" / (stem + ".npz")).string(), f.world_from_cam, f.intrinsics);
  m.tum->Write(TumLine(static_cast<double>(f.frame), f.world_from_cam));
  if (m.options.live) std::fflush(m.tum->file());
  if (m.ply) {
    ForEachConfidentPoint(
        f.depth.data(), f.confidence.data(), f.color.pixels.data(), f.width, f.height, f.intrinsics, f.world_from_cam,
        m.options.hand_off.point_confidence_quantile, m.options.hand_off.point_stride,
        [&](const Eigen::Vector3d& x, const std::array<uint8_t, 3>& rgb, float c) { m.AddPoint(x, rgb, c); });
  }
  ++m.summary.frames_written;
  m.Progress(f);
}

void ReconstructionWriter::RecordSkipped(const SkippedFrame& s) {
  impl_->Event({{"type", "skipped"}, {"source_index", s.source_index}, {"name", s.name}, {"reason", s.reason}});
  ++impl_->summary.skipped;
}

void ReconstructionWriter::WriteStats(const RunStatsSample& sample) { impl_->stats->Write(sample.ToJson() + "\n"); }

WriterSummary ReconstructionWriter::Finish(const std::vector<int64_t>& final_keyframes, const StreamSummary* refined,
                                           bool keep_working_files) {
  Impl& m = *impl_;
  RRR_CHECK(!keep_working_files || m.resumable) << "only a resumable writer keeps working files";
  if (m.tty) std::fprintf(stderr, "\n");
  // Voxels in key order: the same points.ply whatever order the voxels were filled in (a resumed
  // run refills them from its saved state). With voxels every point waits for this moment, so a run
  // that keeps its working files (which then hold no points) writes its committed point files anew.
  const std::map<VoxelKey, VoxelAccumulator> voxels(m.voxels.begin(), m.voxels.end());
  std::unique_ptr<PlyStreamWriter> voxel_ply;
  PlyStreamWriter* ply_out = m.ply.get();
  if (keep_working_files && !voxels.empty() && m.ply) {
    ply_out = (voxel_ply = std::make_unique<PlyStreamWriter>((m.dir / "points.ply").string(), true, true)).get();
  }
  for (const auto& [key, a] : voxels) {
    const double n = static_cast<double>(a.count);
    m.EmitPointTo(ply_out, a.sum / n,
                  {static_cast<uint8_t>(std::lround(a.r / n)), static_cast<uint8_t>(std::lround(a.g / n)),
                   static_cast<uint8_t>(std::lround(a.b / n))},
                  static_cast<float>(a.confidence));
  }
  if (!keep_working_files) m.voxels.clear();
  nlohmann::json segments = nlohmann::json::array();
  int metric_segments = 0;
  for (const auto& s : m.segments) {
    segments.push_back({{"segment", s.id},
                        {"first_frame", s.first},
                        {"last_frame", s.last},
                        {"frames", s.frames},
                        {"scale", s.scale},
                        {"units", s.metric ? "metres" : "model"}});
    metric_segments += s.metric ? 1 : 0;
  }
  // "metres" only when every segment is anchored; "mixed" says some are not (their warnings name them).
  const char* units = metric_segments == 0                                     ? "model"
                      : metric_segments == static_cast<int>(m.segments.size()) ? "metres"
                                                                               : "mixed";
  m.summary.units = units;
  m.summary.segments = m.segments;
  const std::string keyframes_end = "\n  ],\n  \"segments\": " + segments.dump() + ",\n  \"units\": \"" + units + "\"" +
                                    ",\n  \"final_keyframes\": " + nlohmann::json(final_keyframes).dump() + "\n}\n";
  if (!keep_working_files) {
    m.keyframes->Write(keyframes_end);
    m.keyframes->Commit();
    m.tum->Commit();
    m.stats->Commit();
    if (m.ply) m.ply->Finish();
  } else {
    std::unique_ptr<AtomicFileWriter> keyframes = m.keyframes->CopyForCommit();
    keyframes->Write(keyframes_end);
    keyframes->Commit();
    m.tum->CopyForCommit()->Commit();
    m.stats->CopyForCommit()->Commit();
    if (voxel_ply) {
      voxel_ply->Finish();
    } else if (m.ply) {
      m.ply->FinishCopy();
    }
  }
  // The hand-offs are made from the per-frame files now on disk (rrr/export): the COLMAP model's
  // tracks need every frame's depth, which the writer does not hold.
  if ((m.options.colmap || m.options.nerfstudio || m.options.glb) && m.summary.frames_written > 0) {
    const OutputFolder folder(m.dir.string(), m.summary.frames_written);
    if (m.options.colmap) {
      const TrackFusionSummary tracks = ExportColmap(
          folder, (m.dir / "colmap").string(), m.options.hand_off.colmap_tracks, m.options.hand_off.colmap_format);
      RRR_LOG(kInfo) << "colmap/: " << tracks.points << " points with tracks, mean track length "
                     << tracks.mean_track_length << ", mean reprojection error " << tracks.mean_reprojection_error
                     << " px";
    }
    if (m.options.nerfstudio) ExportNerfstudio(folder, (m.dir / "transforms.json").string());
    if (m.options.glb) ExportGltfScene(folder, (m.dir / "scene.glb").string(), m.options.hand_off.glb_scene);
  }
  if (m.options.pictures && m.summary.frames_written > 0) {
    ExportTrajectoryPicture(m.dir.string(), (m.dir / "trajectory.png").string());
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
