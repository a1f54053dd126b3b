// rrr/reconstruct/reconstructor: the network + KV cache + streaming back-end loop, and full-context mode.
#include "rrr/reconstruct/reconstructor.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "rrr/core/error.h"
#include "rrr/core/log.h"
#include "rrr/geometry/rgbd_alignment.h"
#include "rrr/model/checkpoint_loader.h"
#include "rrr/model/da3_network.h"
#include "rrr/model/kv_cache.h"
#include "rrr/model/model_config.h"
#include "rrr/io/safetensors.h"
#include "rrr/model/pose_encoding.h"
#include "rrr/model/tensor_io.h"
#include "rrr/stream/backend_journal.h"
#include "rrr/reconstruct/metric_depth.h"
#include "rrr/reconstruct/metric_network.h"
#include "rrr/stream/metric_scale.h"
#include "rrr/stream/pose_aggregation.h"

namespace rrr {
namespace {

std::vector<float> ToVector(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kCPU, torch::kFloat32).contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

std::vector<double> ToDoubles(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kCPU, torch::kFloat64).contiguous();
  return std::vector<double>(c.data_ptr<double>(), c.data_ptr<double>() + c.numel());
}

// One edge from the head's raw outputs: t (3), q xyzw (4, unnormalised: quat_to_mat divides
// by |q|^2, i.e. uses q / |q|), rotation and translation logits.
PairEdge MakeEdge(int64_t reference, const double* t, const double* q, double conf_r, double conf_t) {
  PairEdge e;
  e.reference = reference;
  const Eigen::Quaterniond raw(q[3], q[0], q[1], q[2]);
  e.target_from_reference = Rigid3(raw.normalized().toRotationMatrix(), Eigen::Vector3d(t[0], t[1], t[2]));
  e.quaternion_norm = raw.norm();
  e.rotation_logit = conf_r;
  e.translation_logit = conf_t;
  return e;
}

PinholeIntrinsics IntrinsicsFromFov(double fov_h, double fov_w, int height, int width) {
  // The official formula in float32 (pose_encoding.h): fx = (W/2)/tan(fov_w/2), cx = W/2.
  PinholeIntrinsics k;
  const float tw = std::max(std::tan(static_cast<float>(fov_w) / 2.0f), 1e-6f);
  const float th = std::max(std::tan(static_cast<float>(fov_h) / 2.0f), 1e-6f);
  k.fx = static_cast<double>((width / 2.0f) / tw);
  k.fy = static_cast<double>((height / 2.0f) / th);
  k.cx = width / 2.0;
  k.cy = height / 2.0;
  return k;
}

torch::Tensor FrameTensor(const SourceFrame& f, const torch::Device& device) {
  RRR_CHECK(static_cast<int64_t>(f.network_input.size()) == 3LL * f.width * f.height) << "bad frame buffer";
  return torch::from_blob(const_cast<float*>(f.network_input.data()), {1, 1, 3, f.height, f.width}, torch::kFloat32)
      .clone()
      .to(device);
}

// The intrinsics a frame is unprojected with: the known ones on the network grid, else the predicted.
PinholeIntrinsics UsedIntrinsics(const SourceFrame& f, const PinholeIntrinsics& predicted,
                                 const ReconstructorOptions& o) {
  if (o.intrinsics.empty()) return predicted;
  return f.TransformIntrinsics(PinholeIntrinsics{o.intrinsics[0], o.intrinsics[1], o.intrinsics[2], o.intrinsics[3]});
}

// `fov`: the focal head's (fov_h, fov_w) of the frame, read back once by the caller.
void FillCommon(ReconstructedFrame& r, const SourceFrame& f, const torch::Tensor& depth, const torch::Tensor& conf,
                const std::vector<double>& fov, double scale, const ReconstructorOptions& o) {
  r.frame = f.index;
  r.source_index = f.source_index;
  r.name = f.name;
  r.width = f.width;
  r.height = f.height;
  r.color = f.color;
  r.fov_h = fov[0];
  r.fov_w = fov[1];
  r.predicted_intrinsics = IntrinsicsFromFov(r.fov_h, r.fov_w, f.height, f.width);
  r.intrinsics = UsedIntrinsics(f, r.predicted_intrinsics, o);
  r.depth = ToVector(depth);
  if (scale != 1.0) {
    for (float& d : r.depth) d = static_cast<float>(d * scale);
  }
  r.confidence = ToVector(conf);
}

// A saved stream state's tensor on the reconstructor's device, in its stored dtype (the KV cache
// may be half precision on a GPU).
torch::Tensor ReadTensor(const SafetensorsReader& in, const std::string& name, const torch::Device& device) {
  return LoadTensorExact(in, name).to(device);
}

// Where the metric depth of an anchoring frame comes from: a folder of maps or a metric-depth network.
struct MetricSource {
  std::unique_ptr<MetricDepthFolder> folder;
  std::unique_ptr<MetricDepthNetwork> network;
  explicit operator bool() const { return folder != nullptr || network != nullptr; }
};

MetricSource OpenMetricSource(const ReconstructorOptions& options) {
  MetricSource source;
  if (!options.metric_depth.empty()) {
    source.folder = std::make_unique<MetricDepthFolder>(options.metric_depth, options.metric_depth_png_scale);
  }
  if (!options.metric_checkpoint.empty()) {
    source.network =
        std::make_unique<MetricDepthNetwork>(options.metric_checkpoint, options.metric_model_config, options.device);
  }
  return source;
}

// One anchoring frame: its geometry, network input (for a metric network), focal length in network
// pixels (for its f / 300 rule), and the raw network depth and confidence.
struct AnchorFrame {
  const SourceFrame* geometry = nullptr;
  torch::Tensor image;
  double focal_px = 0.0;
  std::vector<float> raw_depth, confidence;
};

// The mean focal length (network pixels) the reconstruction uses for a frame: the known intrinsics
// when given, else the predicted ones.
double AnchorFocal(const SourceFrame& g, const torch::Tensor& fov_hw, const ReconstructorOptions& o) {
  PinholeIntrinsics k;
  if (o.intrinsics.empty()) {
    const std::vector<double> fov = ToDoubles(fov_hw);
    k = IntrinsicsFromFov(fov[0], fov[1], g.height, g.width);
  } else {
    k = g.TransformIntrinsics(PinholeIntrinsics{o.intrinsics[0], o.intrinsics[1], o.intrinsics[2], o.intrinsics[3]});
  }
  return 0.5 * (k.fx + k.fy);
}

// Frame `k` of a network output (depth, confidence, and for a metric network its input and focal).
AnchorFrame MakeAnchorFrame(const MetricSource& source, const SourceFrame& geometry, const torch::Tensor& image,
                            const NetworkOutput& out, int64_t k, const ReconstructorOptions& options) {
  AnchorFrame f;
  f.geometry = &geometry;
  if (source.network) {
    f.image = image;
    f.focal_px = AnchorFocal(geometry, out.relative.fov_hw.select(1, k).select(0, 0), options);
  }
  f.raw_depth = ToVector(out.depth.select(1, k).select(0, 0));
  f.confidence = ToVector(out.depth_conf.select(1, k).select(0, 0));
  return f;
}

// The scale that maps the raw depths of `frames` (network outputs, H x W each) to their metric
// depth; frames without a metric map are listed as missing and left out of the pool.
MetricAnchorEvent FitMetricAnchor(const MetricSource& source, const std::vector<AnchorFrame>& frames,
                                  const MetricScaleOptions& options) {
  MetricAnchorEvent event;
  std::vector<std::optional<std::vector<float>>> maps;
  if (source.network) {
    std::vector<torch::Tensor> images;
    std::vector<double> focal;
    for (const AnchorFrame& f : frames) {
      images.push_back(f.image);
      focal.push_back(f.focal_px);
    }
    for (std::vector<float>& m : source.network->Predict(images, focal, options.network_depth))
      maps.emplace_back(std::move(m));
  } else {
    for (const AnchorFrame& f : frames) maps.push_back(source.folder->ForFrame(*f.geometry));
  }
  std::vector<MetricDepthPair> pairs;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const AnchorFrame& f = frames[k];
    event.frames.push_back(f.geometry->index);
    if (!maps[k]) {
      event.missing.push_back(f.geometry->index);
      continue;
    }
    RRR_CHECK(maps[k]->size() == f.raw_depth.size() && f.confidence.size() == f.raw_depth.size());
    pairs.push_back({f.raw_depth.data(), f.confidence.data(), maps[k]->data(), f.raw_depth.size()});
  }
  if (pairs.empty()) {  // only a folder can lack maps: the network gives every frame one
    event.reason = "no metric depth map in " + source.folder->dir() + " for frame " +
                   std::to_string(frames.front().geometry->index) +
                   (frames.size() > 1 ? " or the other bridge frames" : "") + " ('" + frames.front().geometry->name +
                   "')";
    return event;
  }
  const MetricScaleFit fit = FitMetricScale(pairs, options);
  event.pixels = fit.pixels;
  event.used = fit.used;
  event.scale = fit.scale;
  event.reason = fit.reason;
  return event;
}

// A frame's geometry without its pixels: what reading its metric depth map needs.
SourceFrame GeometryOf(const SourceFrame& f) {
  SourceFrame g;
  g.index = f.index;
  g.source_index = f.source_index;
  g.name = f.name;
  g.width = f.width;
  g.height = f.height;
  g.scale_x = f.scale_x;
  g.scale_y = f.scale_y;
  g.crop_left = f.crop_left;
  g.crop_top = f.crop_top;
  g.original_width = f.original_width;
  g.original_height = f.original_height;
  return g;
}

nlohmann::json GeometryToJson(const SourceFrame& g) {
  return {{"index", g.index},
          {"source_index", g.source_index},
          {"name", g.name},
          {"width", g.width},
          {"height", g.height},
          {"scale_x", g.scale_x},
          {"scale_y", g.scale_y},
          {"crop_left", g.crop_left},
          {"crop_top", g.crop_top},
          {"original_width", g.original_width},
          {"original_height", g.original_height}};
}

SourceFrame GeometryFromJson(const nlohmann::json& j) {
  SourceFrame g;
  g.index = j.at("index").get<int64_t>();
  g.source_index = j.at("source_index").get<int64_t>();
  g.name = j.at("name").get<std::string>();
  g.width = j.at("width").get<int>();
  g.height = j.at("height").get<int>();
  g.scale_x = j.at("scale_x").get<double>();
  g.scale_y = j.at("scale_y").get<double>();
  g.crop_left = j.at("crop_left").get<double>();
  g.crop_top = j.at("crop_top").get<double>();
  g.original_width = j.at("original_width").get<int>();
  g.original_height = j.at("original_height").get<int>();
  return g;
}

void LogMetricAnchor(const MetricAnchorEvent& e, int segment) {
  if (e.scale) {
    RRR_LOG(kInfo) << "metric scale of segment " << segment << ": " << *e.scale << " (" << e.used << " pixels of "
                   << e.frames.size() - e.missing.size() << " frame(s))";
  } else {
    RRR_LOG(kWarning) << "segment " << segment << " is not anchored to metric depth: " << e.reason
                      << "; it keeps the scale its bridge gives it";
  }
}

}  // namespace

void ReconstructorOptions::Visit(OptionVisitor& v) {
  v.Field("device", device, "cpu, cuda or cuda:N");
  v.Field("intrinsics", intrinsics, "known fx, fy, cx, cy of the original images (empty = predicted focal)");
  v.Field("keep_pair_edges", keep_pair_edges, "record every frame's edges in the results");
  v.Field("metric_depth", metric_depth,
          "folder of per-frame metric depth maps (.npy metres / 16-bit .png); empty = none");
  v.Field("metric_depth_png_scale", metric_depth_png_scale, "metres per unit of a 16-bit depth PNG");
  v.Field("metric_checkpoint", metric_checkpoint,
          "metric-depth network (DA3-Metric safetensors) run on the anchoring frames; empty = none");
  v.Field("metric_model_config", metric_model_config,
          "its model config (empty: the file's metadata, else DA3METRIC-LARGE)");
}

void ReconstructorOptions::Check() const {
  RequireOption(device == "cpu" || device.rfind("cuda", 0) == 0, "reconstructor.device",
                "unknown device '" + device + "'", "cpu, cuda or cuda:N");
  RequireOption(intrinsics.empty() || intrinsics.size() == 4, "reconstructor.intrinsics",
                std::to_string(intrinsics.size()) + " values", "fx,fy,cx,cy");
  if (intrinsics.size() == 4) {
    PinholeIntrinsics k{intrinsics[0], intrinsics[1], intrinsics[2], intrinsics[3]};
    k.Check("--intrinsics");
  }
  RequireOption(metric_depth_png_scale > 0.0, "reconstructor.metric_depth_png_scale", "must be > 0",
                "metres per PNG unit, e.g. 0.001 for millimetres");
  RequireOption(metric_depth.empty() || metric_checkpoint.empty(), "reconstructor.metric_checkpoint",
                "given together with metric_depth", "one metric-depth source: a folder or a network");
  RequireOption(metric_model_config.empty() || !metric_checkpoint.empty(), "reconstructor.metric_model_config",
                "given without metric_checkpoint", "a metric checkpoint to go with it");
}

struct Reconstructor::Impl {
  std::shared_ptr<Da3NetworkImpl> network;
  StreamOptions stream;
  ReconstructorOptions options;
  torch::Device device{torch::kCPU};
  std::unique_ptr<StreamBackend> backend;
  FrameKVCache cache;
  // A frame as metric.align_edges measures edges against it. No intrinsics: both frames of an edge
  // take the target's (AlignEdges).
  struct AlignView {
    int64_t frame = -1;
    int width = 0, height = 0;       // the network grid
    std::vector<float> gray, depth;  // depth in metres, 0 = none
    RgbdView View(const PinholeIntrinsics& k) const { return RgbdView{width, height, gray.data(), depth.data(), k}; }
  };
  struct KeptDepth {
    std::vector<float> depth, confidence;  // raw (unscaled) network depth and its confidence
  };
  // What the reconstructor keeps of one frame. It changes only through the back-end's decisions
  // (RetentionDecision of every PushFrame and CompleteReset): the projected camera token until the
  // frame is evicted, the replay inputs until they are released.
  struct KeptFrame {
    torch::Tensor projected;              // z (1, C): the pair head's memory of a cached frame
    torch::Tensor image;                  // network input, for bridge replays (resets possible)
    std::optional<KeptDepth> depth;       // depth_ransac: raw depth kept with the image
    std::optional<SourceFrame> geometry;  // metric anchoring: the frame's geometry (no pixels)
    std::optional<AlignView> align;       // metric.align_edges: while the frame is cached
    bool Empty() const { return !projected.defined() && !image.defined() && !depth && !geometry && !align; }
  };
  std::map<int64_t, KeptFrame> kept;
  MetricSource metric;                      // metric anchoring, when a folder or network is given
  bool segment_metric = false;              // the current segment is anchored
  std::mt19937_64 random;                   // depth-RANSAC hypotheses
  BackendJournalWriter* journal = nullptr;  // resumable runs: every back-end call, in order
  bool resets_possible = false;
  bool depth_ransac = false;
  bool started = false;
  bool finished = false;
  int width = 0, height = 0;

  void Start() {
    backend = std::make_unique<StreamBackend>(stream);
    cache.Clear();
    kept.clear();
    segment_metric = false;
    random.seed(static_cast<std::uint64_t>(stream.segment.depth_ransac_seed));
    started = false;
    finished = false;
  }

  // A new frame's inputs for bridge replays (only when resets can happen).
  void KeepReplayInputs(const SourceFrame& frame, const torch::Tensor& image, const torch::Tensor& depth,
                        const torch::Tensor& conf) {
    if (!resets_possible) return;
    KeptFrame& k = kept[frame.index];
    k.image = image;
    if (depth_ransac) k.depth = KeptDepth{ToVector(depth), ToVector(conf)};
    if (metric) k.geometry = GeometryOf(frame);
  }

  // Applies the back-end's decision: evicted frames leave the KV cache (when it still holds them: an
  // accepted replay has already replaced it) with their projected tokens, released frames' replay
  // inputs go.
  void Apply(const RetentionDecision& decision) {
    for (int64_t id : decision.evict) {
      if (cache.Contains(id)) cache.Evict(id);
      const auto it = kept.find(id);
      if (it == kept.end()) continue;
      it->second.projected = torch::Tensor();
      it->second.align.reset();
      if (it->second.Empty()) kept.erase(it);
    }
    for (int64_t id : decision.release) {
      const auto it = kept.find(id);
      if (it == kept.end()) continue;
      it->second.image = torch::Tensor();
      it->second.depth.reset();
      it->second.geometry.reset();
      if (it->second.Empty()) kept.erase(it);
    }
  }

  const KeptFrame& KeptReplayInputs(int64_t id) const {
    const auto it = kept.find(id);
    RRR_CHECK(it != kept.end() && it->second.image.defined()) << "bridge frame " << id << " has no kept image";
    return it->second;
  }

  // metric.align_edges: the frame as edges are aligned to it, nullopt without a metric depth map.
  std::optional<AlignView> MakeAlignView(const SourceFrame& frame) const {
    if (!stream.metric.align_edges) return std::nullopt;
    std::optional<std::vector<float>> depth = metric.folder->ForFrame(frame);
    if (!depth) return std::nullopt;
    AlignView view;
    view.frame = frame.index;
    view.width = frame.width;
    view.height = frame.height;
    view.gray = GrayLevels(frame.color.pixels.data(), frame.width, frame.height, frame.color.channels);
    view.depth = std::move(*depth);
    return view;
  }

  // metric.align_edges: aligns each edge i -> j to the metric depth maps of i and j (dense RGB-D),
  // started from the network's edge in metres (the segment is anchored: the back-end's scale factor
  // maps its translations to metres) at several lengths and from the constant-velocity prediction.
  // Where alignments agree well enough (overlap, grey-level residual) and with the frame's best one,
  // they replace the frame's edges, back in the network's scale; else the network's edges stay.
  // `intrinsics`: the target's, as its outputs use them. Returns how many replaced them.
  int AlignEdges(std::vector<PairEdge>& edges, const std::optional<AlignView>& target,
                 const PinholeIntrinsics& intrinsics) const {
    if (!target || !segment_metric) return 0;
    const double scale = backend->scale_factor();
    const RgbdView target_view = target->View(intrinsics);
    // A second start besides the network's edge: the frame's pose predicted by the motion between the
    // two latest frames of the context (constant velocity), for a network edge that starts the descent
    // in a wrong minimum (a periodic texture on a plane has one per period).
    std::optional<Rigid3> predicted;
    const std::vector<int64_t>& context = backend->Context();
    if (context.size() >= 2) {
      std::vector<int64_t> latest(context.end() - 2, context.end());
      std::sort(latest.begin(), latest.end());
      const std::optional<Rigid3> before = backend->FramePose(latest[0]), last = backend->FramePose(latest[1]);
      if (before && last && latest[1] + 1 == target->frame && latest[0] + 1 == latest[1]) {
        predicted = (*last) * before->Inverse() * (*last);
      }
    }
    struct Aligned {
      PairEdge edge;  // the edge, its pose aligned, in the network's scale
      double overlap = 0.0;
      std::optional<Eigen::Vector3d> centre;  // the camera centre it proposes for the frame
      double length = 0.0;                    // its baseline, metres
    };
    // The edges' alignments are independent: they run on as many threads as the network's intra-op
    // pool has (--threads), and are then taken in the edges' order.
    std::vector<std::optional<Rigid3>> reference_poses(edges.size());
    std::vector<RgbdAlignmentTask> tasks;
    std::vector<std::size_t> task_edge;
    for (std::size_t k = 0; k < edges.size(); ++k) {
      const PairEdge& e = edges[k];
      reference_poses[k] = backend->FramePose(e.reference);
      const auto it = kept.find(e.reference);
      if (it == kept.end() || !it->second.align) continue;
      const Rigid3& m = e.target_from_reference;
      RgbdAlignmentTask task;
      // Both frames with the target's intrinsics: the predicted focal varies by a percent or two
      // from frame to frame, and a focal change between the two views reads as motion along the axis
      // (a few centimetres at a few metres: the size of a step).
      task.reference = it->second.align->View(intrinsics);
      task.target = target_view;
      task.starts = LengthStarts(Rigid3(m.rotation(), scale * m.translation()), RgbdAlignmentOptions());
      if (predicted && reference_poses[k]) task.starts.push_back((*predicted) * reference_poses[k]->Inverse());
      tasks.push_back(std::move(task));
      task_edge.push_back(k);
    }
    const std::vector<RgbdAlignment> results = AlignRgbdTasks(tasks, at::get_num_threads());
    std::vector<Aligned> aligned;
    for (std::size_t t = 0; t < tasks.size(); ++t) {
      const RgbdAlignment& a = results[t];
      if (a.overlap < stream.metric.align_min_overlap || a.gray_rmse > stream.metric.align_max_gray_rmse ||
          !a.target_from_reference.AllFinite()) {
        continue;
      }
      const std::size_t n = task_edge[t];
      Aligned one;
      one.edge = edges[n];
      one.edge.target_from_reference =
          Rigid3(a.target_from_reference.rotation(), a.target_from_reference.translation() / scale);
      one.overlap = a.overlap;
      one.length = a.target_from_reference.translation().norm();
      if (reference_poses[n]) one.centre = (a.target_from_reference * (*reference_poses[n])).Inverse().translation();
      aligned.push_back(std::move(one));
    }
    if (aligned.empty()) return 0;
    // An alignment can agree well and still be wrong (a repeated texture); the frame's aligned edges
    // must then agree with each other: each one's proposed camera centre within
    // align_max_disagreement of its own baseline from the one of the best-agreeing edge.
    const Aligned& best = *std::max_element(aligned.begin(), aligned.end(),
                                            [](const Aligned& a, const Aligned& b) { return a.overlap < b.overlap; });
    std::vector<PairEdge> verified;
    for (const Aligned& one : aligned) {
      const bool consistent = !one.centre || !best.centre ||
                              (*one.centre - *best.centre).norm() <= stream.metric.align_max_disagreement * one.length;
      if (consistent) verified.push_back(one.edge);
    }
    // The edges that could not be aligned would pull the fused pose with the network's lengths: once
    // one edge is aligned, the back-end gets the aligned ones only.
    const int count = static_cast<int>(verified.size());
    edges = std::move(verified);
    return count;
  }

  void JournalAnchor(double scale) {
    if (journal == nullptr) return;
    BackendCall call;
    call.kind = BackendCall::Kind::kAnchorScale;
    call.anchor_scale = scale;
    journal->Append(call);
  }

  // The metric scale of a new segment from the replayed bridge depths (bridge[0] alone, or every
  // bridge frame with metric.pool bridge), handed to the back-end before it fuses the replay.
  void AnchorBridge(const std::vector<int64_t>& bridge, const NetworkOutput& out, ReconstructedFrame& r) {
    const std::size_t pooled = stream.metric.pool == MetricPool::kBridge ? bridge.size() : 1;
    std::vector<AnchorFrame> frames;
    for (std::size_t k = 0; k < pooled; ++k) {
      const KeptFrame& f = KeptReplayInputs(bridge[k]);
      RRR_CHECK(f.geometry.has_value()) << "bridge frame " << bridge[k] << " has no kept geometry";
      frames.push_back(MakeAnchorFrame(metric, *f.geometry, f.image, out, static_cast<int64_t>(k), options));
    }
    r.metric_anchor = FitMetricAnchor(metric, frames, stream.metric);
    if (r.metric_anchor->scale) {
      JournalAnchor(*r.metric_anchor->scale);
      backend->AnchorScale(*r.metric_anchor->scale);
    }
  }

  void JournalCompleteReset(const std::vector<BridgeEdge>& edges, std::optional<double> depth_scale) {
    if (journal == nullptr) return;
    BackendCall call;
    call.kind = BackendCall::Kind::kCompleteReset;
    call.bridge_edges = edges;
    call.depth_scale = depth_scale;
    journal->Append(call);
  }

  // Completes a reset: replays the bridge frames with full attention on a fresh cache, estimates
  // the depth scale (depth_ransac) or the metric anchor, and hands the replay to the back-end's
  // CompleteReset. The fresh cache replaces the live one unless the back-end rejects the replay;
  // either way the report's decision then says what else goes.
  void CompleteReset(const std::vector<int64_t>& bridge, ReconstructedFrame& r) {
    FrameKVCache fresh;
    std::vector<torch::Tensor> frames;
    for (int64_t id : bridge) frames.push_back(KeptReplayInputs(id).image);
    NetworkForwardOptions fo;
    fo.attention = GlobalAttentionMode::kFull;  // official fallback_replay_attention full
    fo.compute_ray = false;
    fo.cache = &fresh;
    fo.frame_ids = bridge;
    fo.reference_frame = 0;  // the new reference frame is forced to the reference token
    const NetworkOutput out = network->forward(torch::cat(frames, 1), fo);
    const torch::Tensor z = out.relative.projected;  // (1, B, C)
    // Edges among the bridge frames, earlier -> later, for the new segment's scale.
    std::vector<BridgeEdge> edges;
    const int64_t n = static_cast<int64_t>(bridge.size());
    std::vector<int64_t> src, dst;
    for (int64_t i = 0; i < n; ++i) {
      for (int64_t j = i + 1; j < n; ++j) {
        src.push_back(i);
        dst.push_back(j);
      }
    }
    if (!src.empty()) {
      const auto si = torch::tensor(src, torch::kLong).to(device), di = torch::tensor(dst, torch::kLong).to(device);
      const RelativeEdges e = network->relative_decoder()->PairHead(z.index_select(1, si), z.index_select(1, di));
      const std::vector<double> t = ToDoubles(e.rel_t), q = ToDoubles(e.rel_q), cr = ToDoubles(e.conf_r),
                                ct = ToDoubles(e.conf_t);
      for (std::size_t p = 0; p < src.size(); ++p) {
        edges.push_back({bridge[dst[p]], MakeEdge(bridge[src[p]], &t[3 * p], &q[4 * p], cr[p], ct[p])});
      }
    }
    if (metric) AnchorBridge(bridge, out, r);
    const bool anchored = r.metric_anchor && r.metric_anchor->scale;

    // depth_ransac: the scale of the kept raw depths (old) against the replayed ones (new).
    std::map<int64_t, KeptDepth> replayed;
    std::optional<double> depth_scale;
    if (depth_ransac) {
      std::vector<DepthScalePair> pairs;
      for (std::size_t k = 0; k < bridge.size(); ++k) {
        KeptDepth& d = replayed[bridge[k]];
        d.depth = ToVector(out.depth.select(1, k).select(0, 0));
        d.confidence = ToVector(out.depth_conf.select(1, k).select(0, 0));
        const std::optional<KeptDepth>& old = KeptReplayInputs(bridge[k]).depth;
        if (!old) continue;
        RRR_CHECK(old->depth.size() == d.depth.size());
        pairs.push_back({old->depth.data(), d.depth.data(), d.confidence.data(), d.depth.size()});
      }
      if (!pairs.empty()) {
        r.depth_estimate = EstimateDepthScaleRansac(pairs, DepthScaleOptions(), random);
        depth_scale = r.depth_estimate.scale;
      }
    }
    JournalCompleteReset(edges, depth_scale);
    r.replay = backend->CompleteReset(edges, depth_scale);

    if (r.replay.accepted) {
      if (metric) segment_metric = anchored;
      cache = std::move(fresh);
      for (std::size_t k = 0; k < bridge.size(); ++k) kept[bridge[k]].projected = z.select(1, k);
      // depth_ransac: the kept raw depths of the bridge, old (in the new segment's raw scale) and
      // new, blended.
      for (auto& [id, d] : replayed) {
        std::optional<KeptDepth>& old = kept.at(id).depth;
        if (old) {
          KeptDepth fused;
          FuseBridgeDepth(old->depth, old->confidence, d.depth, d.confidence, r.replay.scale, fused.depth,
                          fused.confidence);
          d = std::move(fused);
        }
        old = std::move(d);
      }
    }
    Apply(r.replay.retention);
  }
};

Reconstructor::Reconstructor(std::shared_ptr<Da3NetworkImpl> network, const StreamOptions& stream,
                             const ReconstructorOptions& options)
    : impl_(std::make_unique<Impl>()) {
  RRR_CHECK(network != nullptr) << "no network";
  if (!network->config().relative()) {
    throw InputError("model", "camera.decoder", "the streaming reconstructor needs an R^3 network",
                     "a model with the relative camera decoder (family r3)");
  }
  options.Check();
  stream.Check();
  impl_->network = std::move(network);
  impl_->stream = stream;
  impl_->options = options;
  impl_->device = torch::Device(options.device);
  impl_->depth_ransac = stream.segment.scale == SegmentScale::kDepthRansac;
  impl_->metric = OpenMetricSource(options);
  if (stream.metric.align_edges && !impl_->metric.folder) {
    throw InputError("stream.metric.align_edges", "", "needs metric depth maps",
                     "a folder of them (reconstructor.metric_depth, rrr reconstruct --metric-depth DIR)");
  }
  impl_->Start();
  impl_->resets_possible = impl_->backend->ResetsPossible();
}

Reconstructor::~Reconstructor() = default;

void Reconstructor::Reset() { impl_->Start(); }

ReconstructedFrame Reconstructor::Push(const SourceFrame& frame) {
  Impl& m = *impl_;
  if (m.finished) throw Error("Reconstructor::Push after Finish(); call Reset() first");
  if (m.started && (frame.width != m.width || frame.height != m.height)) {
    throw InputError(frame.name, "size",
                     std::to_string(frame.width) + " x " + std::to_string(frame.height) +
                         " differs from the stream's " + std::to_string(m.width) + " x " + std::to_string(m.height),
                     "frames of one size (resize them with the same --size)");
  }
  torch::NoGradGuard no_grad;
  // The KV cache holds exactly this context: it changed only by the back-end's decisions.
  const std::vector<int64_t> context = m.backend->Context();
  const auto network_start = std::chrono::steady_clock::now();
  const torch::Tensor image = FrameTensor(frame, m.device);

  NetworkForwardOptions fo;
  fo.attention = GlobalAttentionMode::kCausal;
  fo.compute_ray = false;  // the official code computes the ray branch and discards it
  fo.cache = &m.cache;
  fo.frame_ids = {frame.index};
  // The reference camera token only for the stream's first frame (official frame_id == 0).
  fo.reference_frame = m.started ? -1 : 0;
  const NetworkOutput out = m.network->forward(image, fo);
  const torch::Tensor z = out.relative.projected;  // (1, 1, C)

  std::vector<PairEdge> edges;
  if (!context.empty()) {
    std::vector<torch::Tensor> memory;
    for (int64_t id : context) memory.push_back(m.kept.at(id).projected);
    const torch::Tensor mem = torch::stack(memory, 1);  // (1, M, C)
    const int64_t n = mem.size(1);
    const RelativeEdges e = m.network->relative_decoder()->PairHead(mem, z.expand({1, n, z.size(2)}));
    const std::vector<double> t = ToDoubles(e.rel_t), q = ToDoubles(e.rel_q), cr = ToDoubles(e.conf_r),
                              ct = ToDoubles(e.conf_t);
    for (int64_t k = 0; k < n; ++k) edges.push_back(MakeEdge(context[k], &t[3 * k], &q[4 * k], cr[k], ct[k]));
  }
  const std::vector<double> token = ToDoubles(out.backbone.memory_select_feat);
  const double network_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - network_start).count();
  const std::vector<double> fov = ToDoubles(out.relative.fov_hw.select(1, 0).select(0, 0));
  // metric.align_edges: the edges measured against the metric depth maps before the back-end fuses
  // them (its time counts as the back-end's in run_stats, not the network's).
  std::optional<Impl::AlignView> align_view = m.MakeAlignView(frame);
  const int aligned_edges =
      m.AlignEdges(edges, align_view, UsedIntrinsics(frame, IntrinsicsFromFov(fov[0], fov[1], frame.height, frame.width), m.options));
  if (m.journal != nullptr) {
    BackendCall call;
    call.frame = frame.index;
    call.token = token;
    call.edges = edges;
    m.journal->Append(call);
  }
  const FrameResult fr = m.backend->PushFrame(frame.index, token, edges);
  const torch::Tensor depth = out.depth.select(1, 0).select(0, 0), conf = out.depth_conf.select(1, 0).select(0, 0);
  std::optional<MetricAnchorEvent> first_anchor;
  if (m.metric && !m.started) {
    // The stream's first frame sets the first segment's scale (official: frame 0 sets scale_factor).
    first_anchor =
        FitMetricAnchor(m.metric, {MakeAnchorFrame(m.metric, frame, image, out, 0, m.options)}, m.stream.metric);
    if (first_anchor->scale) {
      m.JournalAnchor(*first_anchor->scale);
      m.backend->AnchorScale(*first_anchor->scale);
    }
    m.segment_metric = first_anchor->scale.has_value();
    LogMetricAnchor(*first_anchor, 0);
  }
  const double scale_before = m.backend->scale_factor();
  const bool metric_before = m.segment_metric;
  m.started = true;
  m.width = frame.width;
  m.height = frame.height;

  // The frame's token and replay inputs are kept, then the back-end's decision says what goes.
  m.kept[frame.index].projected = z.select(1, 0);
  if (align_view) m.kept[frame.index].align = std::move(*align_view);
  m.KeepReplayInputs(frame, image, depth, conf);
  m.Apply(fr.retention);

  ReconstructedFrame r;
  r.metric_anchor = first_anchor;
  r.reset = fr.reset;
  r.bridge = fr.bridge;
  if (fr.reset != ResetReason::kNone) {
    m.CompleteReset(fr.bridge, r);
    if (r.metric_anchor && r.replay.accepted) LogMetricAnchor(*r.metric_anchor, m.backend->segment());
  }
  // depth_ransac: the official fallback runs inside the step, before the depth is scaled.
  const double scale = m.depth_ransac ? m.backend->scale_factor() : scale_before;
  FillCommon(r, frame, depth, conf, fov, scale, m.options);
  r.accepted = fr.accepted;
  r.cam_from_world = fr.cam_from_world;
  r.world_from_cam = fr.world_from_cam;
  r.keyframe = fr.keyframe;
  r.forced_keyframe = fr.forced_keyframe;
  r.culled = fr.culled;
  r.segment = fr.segment;
  r.score = fr.score;
  r.scale_factor = scale;
  // The frame belongs to the old segment unless the reset's scale already applies to it (depth_ransac).
  r.metric = m.segment_metric;
  if (fr.reset != ResetReason::kNone && !m.depth_ransac) r.metric = metric_before;
  r.references = context;
  r.cache = m.cache.frame_ids();
  // Everything the step evicted: the push's decision and, after a reset, the replay's.
  r.evicted = fr.retention.evict;
  if (fr.reset != ResetReason::kNone)
    r.evicted.insert(r.evicted.end(), r.replay.retention.evict.begin(), r.replay.retention.evict.end());
  if (m.options.keep_pair_edges) r.edges = edges;
  r.aligned_edges = m.stream.metric.align_edges ? aligned_edges : -1;
  r.network_seconds = network_seconds;
  return r;
}

StreamSummary Reconstructor::Finish() {
  impl_->finished = true;
  return impl_->backend->Finish();
}

void Reconstructor::SetBackendJournal(BackendJournalWriter* journal) { impl_->journal = journal; }

void Reconstructor::SaveState(SafetensorsWriter& out) const {
  const Impl& m = *impl_;
  RRR_CHECK(!m.finished) << "Reconstructor::SaveState after Finish()";
  nlohmann::json meta;
  meta["started"] = m.started;
  meta["width"] = m.width;
  meta["height"] = m.height;
  meta["cache_frames"] = m.cache.frame_ids();
  meta["tokens_per_frame"] = m.cache.tokens_per_frame();
  meta["cache_blocks"] = m.cache.num_layers();
  meta["cache_capacity_tokens"] = m.cache.num_layers() > 0 ? m.cache.layer(0).capacity_tokens() : 0;
  for (int l = 0; l < m.cache.num_layers(); ++l) {
    const KVCacheLayer& layer = m.cache.layer(l);
    if (layer.held_tokens() == 0) continue;
    AddTensor(out, "reconstructor.kv." + std::to_string(l) + ".keys", layer.keys());
    AddTensor(out, "reconstructor.kv." + std::to_string(l) + ".values", layer.values());
  }
  std::vector<int64_t> projected, images, depths, aligns;
  nlohmann::json geometry = nlohmann::json::array();
  for (const auto& [id, k] : m.kept) {
    const std::string suffix = "." + std::to_string(id);
    if (k.projected.defined()) {
      projected.push_back(id);
      AddTensor(out, "reconstructor.projected" + suffix, k.projected);
    }
    if (k.image.defined()) {
      images.push_back(id);
      AddTensor(out, "reconstructor.image" + suffix, k.image);
    }
    if (k.depth) {
      depths.push_back(id);
      const Impl::KeptDepth& d = *k.depth;
      out.AddFloat32("reconstructor.depth" + suffix, {static_cast<int64_t>(d.depth.size())}, d.depth.data());
      out.AddFloat32("reconstructor.depth_conf" + suffix, {static_cast<int64_t>(d.confidence.size())},
                     d.confidence.data());
    }
    if (k.geometry) geometry.push_back(GeometryToJson(*k.geometry));
    if (k.align) {
      const Impl::AlignView& a = *k.align;
      const std::vector<int64_t> shape = {a.height, a.width};
      out.AddFloat32("reconstructor.align_gray" + suffix, shape, a.gray.data());
      out.AddFloat32("reconstructor.align_depth" + suffix, shape, a.depth.data());
      aligns.push_back(id);
    }
  }
  meta["aligns"] = aligns;
  meta["projected"] = projected;
  meta["images"] = images;
  meta["depths"] = depths;
  meta["geometry"] = geometry;
  meta["segment_metric"] = m.segment_metric;
  std::ostringstream random;
  random << m.random;
  meta["random"] = random.str();
  out.SetMetadata("reconstructor", meta.dump());
}

void Reconstructor::RestoreState(const SafetensorsReader& in, const std::vector<BackendCall>& journal) {
  Impl& m = *impl_;
  m.Start();
  ReplayBackendCalls(*m.backend, journal);
  const auto found = in.metadata().find("reconstructor");
  if (found == in.metadata().end())
    throw InputError(in.path(), "__metadata__.reconstructor", "missing", "a saved stream state");
  try {
    const nlohmann::json meta = nlohmann::json::parse(found->second);
    torch::NoGradGuard no_grad;
    const std::vector<int64_t> cache_frames = meta.at("cache_frames").get<std::vector<int64_t>>();
    if (cache_frames != m.backend->Context()) {
      throw InputError(in.path(), "cache_frames", "differ from the context of the replayed back-end journal",
                       "the state and journal of one run");
    }
    const int blocks = meta.at("cache_blocks").get<int>();
    std::vector<torch::Tensor> keys(blocks), values(blocks);
    if (!cache_frames.empty()) {
      for (int l = 0; l < blocks; ++l) {
        keys[l] = ReadTensor(in, "reconstructor.kv." + std::to_string(l) + ".keys", m.device);
        values[l] = ReadTensor(in, "reconstructor.kv." + std::to_string(l) + ".values", m.device);
      }
    }
    m.cache.Restore(cache_frames, meta.at("tokens_per_frame").get<int64_t>(),
                    meta.at("cache_capacity_tokens").get<int64_t>(), keys, values);
    for (int64_t id : meta.at("projected").get<std::vector<int64_t>>()) {
      m.kept[id].projected = ReadTensor(in, "reconstructor.projected." + std::to_string(id), m.device);
    }
    for (int64_t id : meta.at("images").get<std::vector<int64_t>>()) {
      m.kept[id].image = ReadTensor(in, "reconstructor.image." + std::to_string(id), m.device);
    }
    for (int64_t id : meta.at("depths").get<std::vector<int64_t>>()) {
      m.kept[id].depth = Impl::KeptDepth{in.ReadFloat32("reconstructor.depth." + std::to_string(id)),
                                         in.ReadFloat32("reconstructor.depth_conf." + std::to_string(id))};
    }
    for (int64_t id : cache_frames) {
      const auto k = m.kept.find(id);
      if (k == m.kept.end() || !k->second.projected.defined()) {
        throw InputError(in.path(), "projected", "no token for cached frame " + std::to_string(id),
                         "one per cached frame");
      }
    }
    if (meta.contains("geometry")) {
      for (const auto& g : meta.at("geometry")) {
        SourceFrame frame = GeometryFromJson(g);
        const int64_t id = frame.index;
        m.kept[id].geometry = std::move(frame);
      }
      m.segment_metric = meta.at("segment_metric").get<bool>();
    }
    if (meta.contains("aligns")) {
      for (const int64_t id : meta.at("aligns").get<std::vector<int64_t>>()) {
        Impl::AlignView view;
        view.frame = id;
        view.width = meta.at("width").get<int>();
        view.height = meta.at("height").get<int>();
        view.gray = in.ReadFloat32("reconstructor.align_gray." + std::to_string(id));
        view.depth = in.ReadFloat32("reconstructor.align_depth." + std::to_string(id));
        const std::size_t pixels = static_cast<std::size_t>(view.width) * view.height;
        if (view.gray.size() != pixels || view.depth.size() != pixels) {
          throw InputError(in.path(), "reconstructor.align_gray." + std::to_string(id),
                           "not " + std::to_string(view.width) + " x " + std::to_string(view.height),
                           "the stream's network grid");
        }
        m.kept[id].align = std::move(view);
      }
    }
    std::istringstream random(meta.at("random").get<std::string>());
    random >> m.random;
    if (random.fail()) throw InputError(in.path(), "random", "unreadable", "a saved mt19937_64 state");
    m.started = meta.at("started").get<bool>();
    m.width = meta.at("width").get<int>();
    m.height = meta.at("height").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(in.path(), "__metadata__.reconstructor", e.what(), "the saved stream state rrr writes");
  }
}

std::vector<int64_t> Reconstructor::CacheFrameIds() const { return impl_->cache.frame_ids(); }
int64_t Reconstructor::KvCacheBytes() const { return static_cast<int64_t>(impl_->cache.bytes()); }
std::vector<int64_t> Reconstructor::KeyframeIds() const { return impl_->backend->KeyframeIds(); }
const StreamOptions& Reconstructor::stream_options() const { return impl_->stream; }
std::string Reconstructor::DeviceName() const { return impl_->device.str(); }

FullContextResult ReconstructFullContext(std::shared_ptr<Da3NetworkImpl> network,
                                         const std::vector<SourceFrame>& frames, const StreamOptions& stream,
                                         const ReconstructorOptions& options) {
  RRR_CHECK(network != nullptr) << "no network";
  if (!network->config().relative()) {
    throw InputError("model", "camera.decoder", "full-context mode needs an R^3 network",
                     "a model with the relative camera decoder (family r3)");
  }
  if (frames.empty()) throw InputError("full-context mode", "", "no frames", "at least one frame");
  if (stream.metric.align_edges) {
    throw InputError("stream.metric.align_edges", "", "not done in full-context mode (its pairs are not aligned)",
                     "stream mode, or align_edges off");
  }
  options.Check();
  torch::NoGradGuard no_grad;
  const torch::Device device(options.device);
  std::vector<torch::Tensor> images;
  for (const SourceFrame& f : frames) {
    if (f.width != frames[0].width || f.height != frames[0].height) {
      throw InputError(f.name, "size", "differs from the first frame's", "frames of one size");
    }
    images.push_back(FrameTensor(f, device));
  }
  NetworkForwardOptions fo;
  fo.attention = GlobalAttentionMode::kFull;  // no causal restriction at test time
  fo.compute_ray = false;
  fo.pairs = RelativePairSet::kAll;
  fo.reference_frame = 0;
  const NetworkOutput out = network->forward(torch::cat(images, 1), fo);
  const RelativeCameraOutput& rel = out.relative;
  const int64_t s = static_cast<int64_t>(frames.size());
  const std::vector<double> t = ToDoubles(rel.rel_t), q = ToDoubles(rel.rel_q), cr = ToDoubles(rel.rel_conf_r),
                            ct = ToDoubles(rel.rel_conf_t);
  auto edge = [&](int64_t i, int64_t j) {
    const int64_t p = i * s + j;
    return MakeEdge(i, &t[3 * p], &q[4 * p], cr[p], ct[p]);
  };

  // Greedy initialisation: frame j fused from every earlier frame, as the stream does.
  FullContextResult result;
  result.initial_cam_from_world.push_back(Rigid3::Identity());
  for (int64_t j = 1; j < s; ++j) {
    std::vector<PoseCandidate> candidates;
    for (int64_t i = 0; i < j; ++i) candidates.push_back({edge(i, j), result.initial_cam_from_world[i]});
    result.initial_cam_from_world.push_back(AggregatePose(candidates, 1.0, stream.aggregation).cam_from_world);
  }
  // Pose graph over all ordered pairs.
  PoseGraph graph;
  graph.cam_from_world = result.initial_cam_from_world;
  for (int64_t i = 0; i < s; ++i) {
    for (int64_t j = 0; j < s; ++j) {
      if (i == j) continue;
      const PairEdge e = edge(i, j);
      PoseGraphEdge g;
      g.reference = static_cast<int>(i);
      g.target = static_cast<int>(j);
      g.target_from_reference = e.target_from_reference;
      g.rotation_weight = PoseGraphEdgeWeight(e.rotation_logit, stream.refine);
      g.translation_weight = PoseGraphEdgeWeight(e.translation_logit, stream.refine);
      graph.edges.push_back(g);
    }
  }
  if (s >= 2) result.refine_report = RefinePoseGraph(graph, stream.refine);

  for (int64_t j = 0; j < s; ++j) {
    ReconstructedFrame r;
    FillCommon(r, frames[j], out.depth.select(1, j).select(0, 0), out.depth_conf.select(1, j).select(0, 0),
               ToDoubles(rel.fov_hw.select(1, j).select(0, 0)), 1.0, options);
    r.accepted = true;
    r.cam_from_world = graph.cam_from_world[j];
    r.world_from_cam = r.cam_from_world.Inverse();
    for (int64_t i = 0; i < s; ++i) {
      if (i != j) r.references.push_back(i);
    }
    if (options.keep_pair_edges) {
      for (int64_t i = 0; i < s; ++i) {
        if (i != j) r.edges.push_back(edge(i, j));
      }
    }
    result.frames.push_back(std::move(r));
  }
  const MetricSource metric = OpenMetricSource(options);
  if (metric) {
    // One clip, one segment: frame 0 (the world origin) anchors it, so scaling every translation
    // and depth by the same factor puts the whole reconstruction in metres.
    const MetricAnchorEvent event =
        FitMetricAnchor(metric, {MakeAnchorFrame(metric, frames[0], images[0], out, 0, options)}, stream.metric);
    LogMetricAnchor(event, 0);
    if (event.scale) {
      const double k = *event.scale;
      for (ReconstructedFrame& r : result.frames) {
        r.cam_from_world = Rigid3(r.cam_from_world.rotation(), k * r.cam_from_world.translation());
        r.world_from_cam = r.cam_from_world.Inverse();
        for (float& d : r.depth) d = static_cast<float>(d * k);
        r.scale_factor = k;
        r.metric = true;
      }
      for (Rigid3& p : result.initial_cam_from_world) p = Rigid3(p.rotation(), k * p.translation());
    }
    result.frames.front().metric_anchor = event;
  }
  return result;
}

std::shared_ptr<Da3NetworkImpl> LoadReconstructionNetwork(const std::string& checkpoint,
                                                          const std::string& model_config, const std::string& device) {
  const ModelConfig config = ResolveCheckpointModelConfig(checkpoint, model_config);
  if (!config.relative()) {
    throw InputError(model_config.empty() ? checkpoint : model_config, "camera.decoder",
                     "not an R^3 model (absolute camera decoder)", "a model config with camera.decoder: relative");
  }
  auto impl = std::make_shared<Da3NetworkImpl>(config, torch::TensorOptions().device(torch::Device(device)));
  Da3Network network(impl);
  const CheckpointLoadReport report = LoadCheckpoint(network, checkpoint);
  RRR_LOG(kInfo) << checkpoint << ": " << report.loaded << " tensors loaded (prefix '" << report.prefix << "')";
  network->eval();
  return impl;
}

}  // namespace rrr
