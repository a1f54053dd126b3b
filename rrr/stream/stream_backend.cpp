#include "rrr/stream/stream_backend.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <unordered_map>

#include "rrr/core/error.h"
#include "rrr/stream/context_policy.h"
#include "rrr/stream/fallback_fusion.h"
#include "rrr/stream/pose_aggregation.h"

namespace rrr {
namespace {

bool Contains(const std::vector<int64_t>& v, int64_t x) { return std::find(v.begin(), v.end(), x) != v.end(); }

// Official sentinel score of a segment's first frame (it has no incoming edges).
constexpr double kFirstFrameScore = 100.0;

}  // namespace

struct StreamBackend::Snapshot {
  KeyframeBank bank;
  OutlierGate gate;
  SegmentManager segments;
  std::vector<int64_t> cache, anchors;
  std::deque<int64_t> recent;
  std::map<int64_t, FrameState> frames;
  std::map<std::pair<int64_t, int64_t>, BlendMotion> edge_log;
};

StreamBackend::StreamBackend(const StreamOptions& options)
    : options_(options), bank_(options.keyframes), gate_(options.gate), segments_(options.segment) {
  options_.Check();
}

double StreamBackend::EdgeScore(const PairEdge& edge) const {
  return options_.gate.score == FrameScore::kSoftplusMeanLogit ? Softplus(AveragedLogit(edge)) : AveragedConfidence(edge);
}

FrameResult StreamBackend::PushFrame(int64_t frame, const std::vector<double>& token,
                                     const std::vector<PairEdge>& edges) {
  const std::string source = "frame " + std::to_string(frame);
  if (frame <= last_frame_) {
    throw InputError(source, "frame id", "not increasing (last was " + std::to_string(last_frame_) + ")",
                     "frame ids in increasing order");
  }
  NormalizeToken(token);  // validates
  std::set<int64_t> seen;
  for (const PairEdge& e : edges) {
    if (!Contains(cache_, e.reference)) {
      throw InputError(source, "edge from frame " + std::to_string(e.reference), "reference not in the context",
                       "edges from frames of Context()");
    }
    if (!seen.insert(e.reference).second) {
      throw InputError(source, "edge from frame " + std::to_string(e.reference), "duplicate edge", "one edge per reference");
    }
  }
  if (!cache_.empty() && edges.empty()) {
    throw InputError(source, "edges", "no edges for a non-empty context", "an edge from at least one context frame");
  }
  last_frame_ = frame;
  ++summary_.frames;
  // A reset whose replay was never reported keeps its new segment (and the scale in force).
  pending_bridge_.clear();
  before_reset_.reset();

  FrameResult r;
  r.frame = frame;
  r.segment = segments_.segment();
  r.num_references = static_cast<int>(edges.size());
  summary_.peak_context = std::max(summary_.peak_context, r.num_references);
  const bool first = cache_.empty();
  bool loss_of_track = false;
  double score = kFirstFrameScore;
  if (!first) {
    score = 0.0;
    for (const PairEdge& e : edges) score += EdgeScore(e);
    score /= edges.size();
    const GateVerdict v = gate_.Evaluate(score);
    r.gate_threshold = v.threshold;
    r.accepted = !v.rejected;
    loss_of_track = v.loss_of_track;
  } else {
    r.accepted = true;
  }
  r.score = score;

  if (r.accepted) {
    if (first) {
      r.cam_from_world = Rigid3::Identity();
    } else {
      std::vector<PoseCandidate> candidates;
      // Candidates in cache order (the sign reference is the first kept one).
      for (int64_t ref : cache_) {
        for (const PairEdge& e : edges) {
          if (e.reference == ref) candidates.push_back({e, frames_.at(ref).cam_from_world});
        }
      }
      r.cam_from_world = AggregatePose(candidates, scale_factor_, options_.aggregation).cam_from_world;
    }
    r.world_from_cam = r.cam_from_world.Inverse();
    frames_[frame] = FrameState{r.cam_from_world, token, score};
    std::vector<std::pair<int64_t, double>> confidences;
    for (const PairEdge& e : edges) {
      confidences.emplace_back(e.reference, AveragedConfidence(e));
      bank_.UpdateScore(e.reference, EdgeScore(e));
    }
    if (options_.keyframes.enabled) {
      const AdmissionDecision a = bank_.Offer(frame, token, confidences, score);
      r.keyframe = a.admitted;
      r.forced_keyframe = a.forced;
      r.culled = a.culled;
      summary_.keyframe_admissions += a.admitted ? 1 : 0;
    }
    if (static_cast<int>(anchors_.size()) < options_.context.anchor_frames) anchors_.push_back(frame);
    recent_.push_back(frame);
    const std::size_t keep_recent =
        std::max<std::size_t>(options_.segment.num_bridge_frames, options_.context.recent_frames);
    while (recent_.size() > keep_recent) recent_.pop_front();
    std::vector<int64_t> with_new = cache_;
    with_new.push_back(frame);
    const std::vector<int64_t> recent(recent_.begin(), recent_.end());
    cache_ = ApplyContextPolicy(options_.context, with_new, anchors_, bank_.Frames(), recent);
    for (int64_t f : with_new) {
      if (!Contains(cache_, f)) r.evicted.push_back(f);
    }
    if (options_.segment.scale == SegmentScale::kDepthRansac) {
      for (const PairEdge& e : edges) {
        const Rigid3& m = e.target_from_reference;
        edge_log_[{e.reference, frame}] = BlendMotion{Rigid3(m.rotation(), scale_factor_ * m.translation()), e.quaternion_norm};
      }
    }
    if (options_.refine_at_end) {
      log_frames_.push_back(frame);
      log_poses_.push_back(r.cam_from_world);
      for (const PairEdge& e : edges) log_edges_.push_back({e.reference, frame, e, scale_factor_});
    }
    ++summary_.accepted;
  } else {
    r.evicted.push_back(frame);
    ++summary_.rejected;
  }

  r.reset = segments_.AfterFrame(r.accepted, !first, score, loss_of_track);
  r.cache_before_reset = cache_;
  if (r.reset == ResetReason::kDrought && options_.segment.scale == SegmentScale::kDepthRansac) {
    before_reset_ = std::make_shared<const Snapshot>(
        Snapshot{bank_, gate_, segments_, cache_, anchors_, recent_, frames_, edge_log_});
  }
  if (r.reset != ResetReason::kNone) {
    const std::vector<int64_t> recent(recent_.begin(), recent_.end());
    r.bridge = segments_.SelectBridge(recent, cache_);
    for (int64_t f : cache_) {
      if (!Contains(r.bridge, f) && !Contains(r.evicted, f)) r.evicted.push_back(f);
    }
    StartSegmentFromBridge(r.bridge);
    pending_reason_ = r.reset;
    ++summary_.resets;
  }
  ForgetUnusedFrames();
  r.cache = cache_;
  return r;
}

void StreamBackend::StartSegmentFromBridge(const std::vector<int64_t>& bridge) {
  RRR_CHECK(!bridge.empty());
  segments_.BeginSegment();
  gate_.ClearRejections();
  bank_.Clear();
  cache_ = bridge;
  anchors_.clear();
  for (std::size_t k = 0; k < bridge.size() && static_cast<int>(k) < options_.context.anchor_frames; ++k) {
    anchors_.push_back(bridge[k]);
  }
  // The bridge frames keep the absolute poses of the previous segment (pose continuity by
  // composition through them) and pass through admission again, oldest first.
  if (options_.keyframes.enabled) {
    for (int64_t f : bridge) bank_.Offer(f, frames_.at(f).token, {}, frames_.at(f).score);
  }
  recent_.assign(bridge.begin(), bridge.end());
  pending_bridge_ = bridge;
}

bool StreamBackend::MayReplay(int64_t frame) const {
  return Contains(cache_, frame) || std::find(recent_.begin(), recent_.end(), frame) != recent_.end();
}

void StreamBackend::ForgetUnusedFrames() {
  for (auto it = frames_.begin(); it != frames_.end();) it = MayReplay(it->first) ? std::next(it) : frames_.erase(it);
  for (auto it = edge_log_.begin(); it != edge_log_.end();) {
    const bool used = frames_.count(it->first.first) > 0 && frames_.count(it->first.second) > 0;
    it = used ? std::next(it) : edge_log_.erase(it);
  }
}

void StreamBackend::CheckReplayEdges(const std::vector<BridgeEdge>& edges) const {
  if (pending_bridge_.empty()) {
    throw InputError("bridge replay", "", "no segment reset is pending", "a call right after a reset");
  }
  for (const BridgeEdge& b : edges) {
    const int64_t i = b.edge.reference, j = b.target;
    if (!Contains(pending_bridge_, i) || !Contains(pending_bridge_, j) || i == j) {
      throw InputError("bridge replay", "edge " + std::to_string(i) + " -> " + std::to_string(j),
                       "frame not in the bridge", "edges between two different bridge frames");
    }
  }
}

double StreamBackend::ReplayBridge(const std::vector<BridgeEdge>& edges) {
  if (options_.segment.scale == SegmentScale::kDepthRansac) return FuseBridgeReplay(edges, std::nullopt).scale;
  CheckReplayEdges(edges);
  std::vector<std::pair<double, double>> ratios;  // (ratio, weight)
  for (const BridgeEdge& b : edges) {
    const int64_t i = b.edge.reference, j = b.target;
    const Rigid3 old = frames_.at(j).cam_from_world * frames_.at(i).cam_from_world.Inverse();
    const double t_new = b.edge.target_from_reference.translation().norm();
    const double t_old = old.translation().norm();
    if (t_new > 1e-12 && std::isfinite(t_new) && t_old > 0.0) ratios.emplace_back(t_old / t_new, AveragedConfidence(b.edge));
  }
  if (options_.segment.scale == SegmentScale::kBridge && !ratios.empty()) scale_factor_ = WeightedMedian(std::move(ratios));
  if (pending_anchor_) scale_factor_ = *pending_anchor_;
  pending_anchor_.reset();
  pending_bridge_.clear();
  return scale_factor_;
}

BridgeReplayReport StreamBackend::FuseBridgeReplay(const std::vector<BridgeEdge>& edges,
                                                   std::optional<double> depth_scale) {
  BridgeReplayReport report;
  report.bridge = pending_bridge_;
  report.reason = pending_reason_;
  report.depth_scale = depth_scale;
  if (options_.segment.scale != SegmentScale::kDepthRansac) {
    report.scale = ReplayBridge(edges);
    report.cache = cache_;
    return report;
  }
  CheckReplayEdges(edges);
  const std::vector<int64_t> bridge = pending_bridge_;
  const int64_t ref = bridge.front();
  auto replay_edge = [&](int64_t reference, int64_t target) -> const PairEdge* {
    for (const BridgeEdge& b : edges) {
      if (b.target == target && b.edge.reference == reference) return &b.edge;
    }
    return nullptr;
  };
  // Poses inside the replay: bridge[0] is the identity, each later frame the aggregation of its
  // edges from the earlier ones (a frame without edges keeps the previous pose, score 0).
  std::map<int64_t, Rigid3> replay_pose;
  for (std::size_t k = 0; k < bridge.size(); ++k) {
    if (k == 0) {
      replay_pose[ref] = Rigid3::Identity();
      report.new_scores.push_back(kFirstFrameScore);
      continue;
    }
    std::vector<PoseCandidate> candidates;
    double score = 0.0;
    for (std::size_t i = 0; i < k; ++i) {
      if (const PairEdge* e = replay_edge(bridge[i], bridge[k])) {
        candidates.push_back({*e, replay_pose.at(bridge[i])});
        score += EdgeScore(*e);
      }
    }
    replay_pose[bridge[k]] = candidates.empty() ? replay_pose.at(bridge[k - 1])
                                                : AggregatePose(candidates, 1.0, options_.aggregation).cam_from_world;
    report.new_scores.push_back(candidates.empty() ? 0.0 : score / candidates.size());
  }
  for (int64_t f : bridge) report.old_scores.push_back(frames_.at(f).score);

  if (pending_reason_ == ResetReason::kDrought && before_reset_ &&
      !FallbackImprovesBridgeScores(report.old_scores, report.new_scores)) {
    // Rejected: back to the state before the reset; the segment goes on with its length count
    // restarted. In keyframes mode the segment is re-anchored on bridge[0] (official dynamic cut).
    const Snapshot& s = *before_reset_;
    bank_ = s.bank;
    gate_ = s.gate;
    segments_ = s.segments;
    cache_ = s.cache;
    anchors_ = s.anchors;
    recent_ = s.recent;
    frames_ = s.frames;
    edge_log_ = s.edge_log;
    segments_.RestartCount();
    if (options_.context.mode == ContextMode::kKeyframes) {
      anchors_.assign(bridge.begin(), bridge.begin() + std::min<std::size_t>(bridge.size(), options_.context.anchor_frames));
      const std::vector<int64_t> recent(recent_.begin(), recent_.end());
      cache_ = ApplyContextPolicy(options_.context, cache_, anchors_, bank_.Frames(), recent);
    }
    ForgetUnusedFrames();
    --summary_.resets;
    ++summary_.rejected_replays;
    pending_bridge_.clear();
    pending_anchor_.reset();
    before_reset_.reset();
    report.accepted = false;
    report.scale = scale_factor_;
    report.cache = cache_;
    return report;
  }

  std::vector<Eigen::Vector3d> old_t, new_t;
  std::vector<double> weights;
  for (std::size_t k = 0; k < bridge.size(); ++k) {
    old_t.push_back(frames_.at(bridge[k]).cam_from_world.translation());
    new_t.push_back(replay_pose.at(bridge[k]).translation());
    weights.push_back(std::max(report.new_scores[k], 1e-4));
  }
  report.pose_scale = PoseDistanceScale(old_t, new_t, weights);
  // A metric anchor replaces the official depth / pose-distance scale (as the official code's metric
  // scale over ref + bridge does).
  const double scale = pending_anchor_ ? *pending_anchor_ : ResolveFallbackScale(report.pose_scale, depth_scale);
  pending_anchor_.reset();

  // Bridge poses: old and replayed motion from bridge[0], blended, on bridge[0]'s old pose.
  const Rigid3 old_ref = frames_.at(ref).cam_from_world;
  std::map<int64_t, Rigid3> fused;
  for (std::size_t k = 0; k < bridge.size(); ++k) {
    const int64_t f = bridge[k];
    if (f == ref) {
      fused[f] = old_ref;
      continue;
    }
    const PairEdge* replayed = replay_edge(ref, f);
    if (replayed == nullptr) continue;  // no replayed motion (only possible for a caller's partial replay): keep
    const Rigid3& m = replayed->target_from_reference;
    const auto old_edge = edge_log_.find({ref, f});
    fused[f] = old_edge == edge_log_.end()
                   ? Rigid3(m.rotation(), scale * m.translation()) * old_ref  // no old edge: the replayed motion alone
                   : FuseBridgePose(old_ref, old_edge->second, BlendMotion{m, replayed->quaternion_norm},
                                    report.old_scores[k], report.new_scores[k], scale);
  }
  for (std::size_t k = 0; k < bridge.size(); ++k) {
    FrameState& state = frames_.at(bridge[k]);
    if (fused.count(bridge[k]) > 0) state.cam_from_world = fused.at(bridge[k]);
    state.score = report.new_scores[k];
  }
  // The log now holds the replay's edges, unscaled (the official replay logs them at scale 1).
  edge_log_.clear();
  for (const BridgeEdge& b : edges) {
    edge_log_[{b.edge.reference, b.target}] = BlendMotion{b.edge.target_from_reference, b.edge.quaternion_norm};
  }
  scale_factor_ = scale;
  pending_bridge_.clear();
  before_reset_.reset();
  report.scale = scale;
  report.cache = cache_;
  return report;
}

void StreamBackend::AnchorScale(double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw InputError("metric scale", "", "not a positive finite number", "a scale > 0");
  }
  if (pending_bridge_.empty()) {
    scale_factor_ = scale;
  } else {
    pending_anchor_ = scale;
  }
}

StreamSummary StreamBackend::Finish() {
  if (options_.refine_at_end && log_frames_.size() >= 2) {
    PoseGraph graph;
    std::unordered_map<int64_t, int> node;
    for (std::size_t k = 0; k < log_frames_.size(); ++k) {
      node[log_frames_[k]] = static_cast<int>(k);
      graph.cam_from_world.push_back(log_poses_[k]);
    }
    for (const LoggedEdge& e : log_edges_) {
      PoseGraphEdge g;
      g.reference = node.at(e.reference);
      g.target = node.at(e.target);
      const Rigid3& m = e.edge.target_from_reference;
      g.target_from_reference = Rigid3(m.rotation(), e.scale * m.translation());
      g.rotation_weight = PoseGraphEdgeWeight(e.edge.rotation_logit, options_.refine);
      g.translation_weight = PoseGraphEdgeWeight(e.edge.translation_logit, options_.refine);
      graph.edges.push_back(g);
    }
    summary_.refine_report = RefinePoseGraph(graph, options_.refine);
    summary_.refined = true;
    summary_.refined_frames = log_frames_;
    summary_.refined_cam_from_world = graph.cam_from_world;
  }
  return summary_;
}

std::size_t StreamBackend::MemoryBytes() const {
  std::size_t bytes = sizeof(*this) + bank_.MemoryBytes();
  bytes += (cache_.capacity() + anchors_.capacity() + recent_.size() + pending_bridge_.capacity()) * sizeof(int64_t);
  bytes += edge_log_.size() * (sizeof(std::pair<int64_t, int64_t>) + sizeof(BlendMotion) + 32);
  for (const auto& [id, state] : frames_) bytes += sizeof(id) + sizeof(state) + state.token.capacity() * sizeof(double) + 32;
  return bytes;
}

}  // namespace rrr
