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

// The frames of `from` in neither `keep` nor `also_keep`, in the order of `from`.
std::vector<int64_t> NotKept(const std::vector<int64_t>& from, const std::vector<int64_t>& keep,
                             const std::vector<int64_t>& also_keep) {
  std::vector<int64_t> out;
  for (int64_t f : from) {
    if (!Contains(keep, f) && !Contains(also_keep, f)) out.push_back(f);
  }
  return out;
}

// The frames of `from` that are not in `dropped`, in the order of `from`.
std::vector<int64_t> Remaining(const std::vector<int64_t>& from, const std::vector<int64_t>& dropped) {
  return NotKept(from, dropped, {});
}

template <typename Map>
std::vector<int64_t> KeysOf(const Map& map) {
  std::vector<int64_t> keys;
  for (const auto& entry : map) keys.push_back(entry.first);
  return keys;
}

// Official sentinel score of a segment's first frame (it has no incoming edges).
constexpr double kFirstFrameScore = 100.0;

}  // namespace

StreamBackend::StreamBackend(const StreamOptions& options)
    : options_(options), state_{KeyframeBank(options.keyframes),
                                OutlierGate(options.gate),
                                SegmentManager(options.segment),
                                {},
                                {},
                                {},
                                {},
                                {}} {
  options_.Check();
}

double StreamBackend::EdgeScore(const PairEdge& edge) const {
  return options_.gate.score == FrameScore::kSoftplusMeanLogit ? Softplus(AveragedLogit(edge))
                                                               : AveragedConfidence(edge);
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
    if (!Contains(state_.cache, e.reference)) {
      throw InputError(source, "edge from frame " + std::to_string(e.reference), "reference not in the context",
                       "edges from frames of Context()");
    }
    if (!seen.insert(e.reference).second) {
      throw InputError(source, "edge from frame " + std::to_string(e.reference), "duplicate edge",
                       "one edge per reference");
    }
  }
  if (!state_.cache.empty() && edges.empty()) {
    throw InputError(source, "edges", "no edges for a non-empty context", "an edge from at least one context frame");
  }
  last_frame_ = frame;
  ++summary_.frames;
  // A reset whose replay was never reported keeps its new segment (and the scale in force).
  pending_bridge_.clear();
  before_reset_.reset();

  FrameResult r;
  r.frame = frame;
  r.segment = state_.segments.segment();
  r.num_references = static_cast<int>(edges.size());
  summary_.peak_context = std::max(summary_.peak_context, r.num_references);
  const bool first = state_.cache.empty();
  const std::vector<int64_t> context_at_step = state_.cache;
  // What the caller holds during this step: the context's KV entries and the frame's own, and the
  // replay inputs of every frame the back-end keeps state for, and of this frame.
  std::vector<int64_t> held_cache = state_.cache, held_frames = KeysOf(state_.frames);
  held_cache.push_back(frame);
  held_frames.push_back(frame);
  bool loss_of_track = false;
  double score = kFirstFrameScore;
  if (!first) {
    score = 0.0;
    for (const PairEdge& e : edges) score += EdgeScore(e);
    score /= edges.size();
    const GateVerdict v = state_.gate.Evaluate(score);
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
      for (int64_t ref : state_.cache) {
        for (const PairEdge& e : edges) {
          if (e.reference == ref) candidates.push_back({e, state_.frames.at(ref).cam_from_world});
        }
      }
      r.cam_from_world = AggregatePose(candidates, scale_factor_, options_.aggregation).cam_from_world;
    }
    r.world_from_cam = r.cam_from_world.Inverse();
    state_.frames[frame] = FrameState{r.cam_from_world, token, score};
    std::vector<std::pair<int64_t, double>> confidences;
    for (const PairEdge& e : edges) {
      confidences.emplace_back(e.reference, AveragedConfidence(e));
      state_.bank.UpdateScore(e.reference, EdgeScore(e));
    }
    if (options_.keyframes.enabled) {
      const AdmissionDecision a = state_.bank.Offer(frame, token, confidences, score);
      r.keyframe = a.admitted;
      r.forced_keyframe = a.forced;
      r.culled = a.culled;
      summary_.keyframe_admissions += a.admitted ? 1 : 0;
    }
    if (static_cast<int>(state_.anchors.size()) < options_.context.anchor_frames) state_.anchors.push_back(frame);
    state_.recent.push_back(frame);
    const std::size_t keep_recent =
        std::max<std::size_t>(options_.segment.num_bridge_frames, options_.context.recent_frames);
    while (state_.recent.size() > keep_recent) state_.recent.pop_front();
    std::vector<int64_t> with_new = state_.cache;
    with_new.push_back(frame);
    const std::vector<int64_t> recent(state_.recent.begin(), state_.recent.end());
    state_.cache = ApplyContextPolicy(options_.context, with_new, state_.anchors, state_.bank.Frames(), recent);
    if (options_.segment.scale == SegmentScale::kDepthRansac) {
      for (const PairEdge& e : edges) {
        const Rigid3& m = e.target_from_reference;
        state_.edge_log[{e.reference, frame}] =
            BlendMotion{Rigid3(m.rotation(), scale_factor_ * m.translation()), e.quaternion_norm};
      }
    }
    if (options_.refine_at_end) {
      log_frames_.push_back(frame);
      log_poses_.push_back(r.cam_from_world);
      for (const PairEdge& e : edges) log_edges_.push_back({e.reference, frame, e, scale_factor_});
    }
    ++summary_.accepted;
  } else {
    ++summary_.rejected;
  }

  r.reset = state_.segments.AfterFrame(r.accepted, !first, score, loss_of_track);
  if (r.reset == ResetReason::kDrought && options_.segment.scale == SegmentScale::kDepthRansac) {
    before_reset_ = state_;
  }
  if (r.reset != ResetReason::kNone) {
    const std::vector<int64_t> recent(state_.recent.begin(), state_.recent.end());
    r.bridge = state_.segments.SelectBridge(recent, state_.cache);
    StartSegmentFromBridge(r.bridge);
    pending_reason_ = r.reset;
    ++summary_.resets;
  }
  ForgetUnusedFrames();
  r.cache = state_.cache;
  r.retention = Retain(held_cache, held_frames);
  if (r.reset != ResetReason::kNone) {
    pending_held_cache_ = Remaining(held_cache, r.retention.evict);
    pending_held_frames_ = Remaining(held_frames, r.retention.release);
  }
  return r;
}

RetentionDecision StreamBackend::Retain(const std::vector<int64_t>& held_cache,
                                        const std::vector<int64_t>& held_frames) const {
  std::vector<int64_t> restorable_cache, restorable_frames;
  if (before_reset_) {
    restorable_cache = before_reset_->cache;
    restorable_frames = KeysOf(before_reset_->frames);
  }
  return {NotKept(held_cache, state_.cache, restorable_cache),
          NotKept(held_frames, KeysOf(state_.frames), restorable_frames)};
}

void StreamBackend::StartSegmentFromBridge(const std::vector<int64_t>& bridge) {
  RRR_CHECK(!bridge.empty());
  state_.segments.BeginSegment();
  state_.gate.ClearRejections();
  state_.bank.Clear();
  state_.cache = bridge;
  state_.anchors.clear();
  for (std::size_t k = 0; k < bridge.size() && static_cast<int>(k) < options_.context.anchor_frames; ++k) {
    state_.anchors.push_back(bridge[k]);
  }
  // The bridge frames keep the absolute poses of the previous segment (pose continuity by
  // composition through them) and pass through admission again, oldest first.
  if (options_.keyframes.enabled) {
    for (int64_t f : bridge) state_.bank.Offer(f, state_.frames.at(f).token, {}, state_.frames.at(f).score);
  }
  state_.recent.assign(bridge.begin(), bridge.end());
  pending_bridge_ = bridge;
}

bool StreamBackend::MayReplay(int64_t frame) const {
  return Contains(state_.cache, frame) ||
         std::find(state_.recent.begin(), state_.recent.end(), frame) != state_.recent.end();
}

bool StreamBackend::ResetsPossible() const {
  const SegmentOptions& s = options_.segment;
  return s.max_segment_frames > 0 || s.drought_enabled || (options_.gate.enabled && s.reset_on_loss_of_track);
}

void StreamBackend::ForgetUnusedFrames() {
  for (auto it = state_.frames.begin(); it != state_.frames.end();)
    it = MayReplay(it->first) ? std::next(it) : state_.frames.erase(it);
  for (auto it = state_.edge_log.begin(); it != state_.edge_log.end();) {
    const bool used = state_.frames.count(it->first.first) > 0 && state_.frames.count(it->first.second) > 0;
    it = used ? std::next(it) : state_.edge_log.erase(it);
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

BridgeReplayReport StreamBackend::CompleteReset(const std::vector<BridgeEdge>& edges,
                                                std::optional<double> depth_scale) {
  CheckReplayEdges(edges);
  if (options_.segment.scale == SegmentScale::kDepthRansac) return FuseDepthRansacReplay(edges, depth_scale);
  BridgeReplayReport report;
  report.bridge = pending_bridge_;
  report.reason = pending_reason_;
  report.depth_scale = depth_scale;
  scale_factor_ = pending_anchor_ ? *pending_anchor_ : ScaleFromBridgeTranslations(edges);
  pending_anchor_.reset();
  pending_bridge_.clear();
  report.scale = scale_factor_;
  report.cache = state_.cache;
  report.retention = Retain(pending_held_cache_, pending_held_frames_);
  return report;
}

// segment.scale bridge: the weighted median of |t_old| / |t_new|; keep (or no usable edge): the
// scale in force.
double StreamBackend::ScaleFromBridgeTranslations(const std::vector<BridgeEdge>& edges) const {
  std::vector<std::pair<double, double>> ratios;  // (ratio, weight)
  for (const BridgeEdge& b : edges) {
    const int64_t i = b.edge.reference, j = b.target;
    const Rigid3 old = state_.frames.at(j).cam_from_world * state_.frames.at(i).cam_from_world.Inverse();
    const double t_new = b.edge.target_from_reference.translation().norm();
    const double t_old = old.translation().norm();
    if (t_new > 1e-12 && std::isfinite(t_new) && t_old > 0.0)
      ratios.emplace_back(t_old / t_new, AveragedConfidence(b.edge));
  }
  if (options_.segment.scale == SegmentScale::kBridge && !ratios.empty()) return WeightedMedian(std::move(ratios));
  return scale_factor_;
}

BridgeReplayReport StreamBackend::FuseDepthRansacReplay(const std::vector<BridgeEdge>& edges,
                                                        std::optional<double> depth_scale) {
  BridgeReplayReport report;
  report.bridge = pending_bridge_;
  report.reason = pending_reason_;
  report.depth_scale = depth_scale;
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
  for (int64_t f : bridge) report.old_scores.push_back(state_.frames.at(f).score);

  if (pending_reason_ == ResetReason::kDrought && before_reset_ &&
      !FallbackImprovesBridgeScores(report.old_scores, report.new_scores)) {
    // Rejected: back to the state before the reset; the segment goes on with its length count
    // restarted. In keyframes mode the segment is re-anchored on bridge[0] (official dynamic cut).
    state_ = *before_reset_;
    state_.segments.RestartCount();
    if (options_.context.mode == ContextMode::kKeyframes) {
      state_.anchors.assign(bridge.begin(),
                            bridge.begin() + std::min<std::size_t>(bridge.size(), options_.context.anchor_frames));
      const std::vector<int64_t> recent(state_.recent.begin(), state_.recent.end());
      state_.cache = ApplyContextPolicy(options_.context, state_.cache, state_.anchors, state_.bank.Frames(), recent);
    }
    ForgetUnusedFrames();
    --summary_.resets;
    ++summary_.rejected_replays;
    pending_bridge_.clear();
    pending_anchor_.reset();
    before_reset_.reset();
    report.accepted = false;
    report.scale = scale_factor_;
    report.cache = state_.cache;
    report.retention = Retain(pending_held_cache_, pending_held_frames_);
    return report;
  }

  std::vector<Eigen::Vector3d> old_t, new_t;
  std::vector<double> weights;
  for (std::size_t k = 0; k < bridge.size(); ++k) {
    old_t.push_back(state_.frames.at(bridge[k]).cam_from_world.translation());
    new_t.push_back(replay_pose.at(bridge[k]).translation());
    weights.push_back(std::max(report.new_scores[k], 1e-4));
  }
  report.pose_scale = PoseDistanceScale(old_t, new_t, weights);
  // A metric anchor replaces the official depth / pose-distance scale (as the official code's metric
  // scale over ref + bridge does).
  const double scale = pending_anchor_ ? *pending_anchor_ : ResolveFallbackScale(report.pose_scale, depth_scale);
  pending_anchor_.reset();

  // Bridge poses: old and replayed motion from bridge[0], blended, on bridge[0]'s old pose.
  const Rigid3 old_ref = state_.frames.at(ref).cam_from_world;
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
    const auto old_edge = state_.edge_log.find({ref, f});
    fused[f] = old_edge == state_.edge_log.end()
                   ? Rigid3(m.rotation(), scale * m.translation()) * old_ref  // no old edge: the replayed motion alone
                   : FuseBridgePose(old_ref, old_edge->second, BlendMotion{m, replayed->quaternion_norm},
                                    report.old_scores[k], report.new_scores[k], scale);
  }
  for (std::size_t k = 0; k < bridge.size(); ++k) {
    FrameState& state = state_.frames.at(bridge[k]);
    if (fused.count(bridge[k]) > 0) state.cam_from_world = fused.at(bridge[k]);
    state.score = report.new_scores[k];
  }
  // The log now holds the replay's edges, unscaled (the official replay logs them at scale 1).
  state_.edge_log.clear();
  for (const BridgeEdge& b : edges) {
    state_.edge_log[{b.edge.reference, b.target}] = BlendMotion{b.edge.target_from_reference, b.edge.quaternion_norm};
  }
  scale_factor_ = scale;
  pending_bridge_.clear();
  before_reset_.reset();
  report.scale = scale;
  report.cache = state_.cache;
  report.retention = Retain(pending_held_cache_, pending_held_frames_);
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

std::optional<Rigid3> StreamBackend::FramePose(int64_t frame) const {
  const auto it = state_.frames.find(frame);
  if (it == state_.frames.end()) return std::nullopt;
  return it->second.cam_from_world;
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
  std::size_t bytes = sizeof(*this) + state_.bank.MemoryBytes();
  bytes += (state_.cache.capacity() + state_.anchors.capacity() + state_.recent.size() + pending_bridge_.capacity() +
            pending_held_cache_.capacity() + pending_held_frames_.capacity()) *
           sizeof(int64_t);
  bytes += state_.edge_log.size() * (sizeof(std::pair<int64_t, int64_t>) + sizeof(BlendMotion) + 32);
  for (const auto& [id, state] : state_.frames)
    bytes += sizeof(id) + sizeof(state) + state.token.capacity() * sizeof(double) + 32;
  return bytes;
}

}  // namespace rrr
