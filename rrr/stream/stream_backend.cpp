#include "rrr/stream/stream_backend.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <unordered_map>

#include "rrr/core/error.h"
#include "rrr/stream/context_policy.h"
#include "rrr/stream/pose_aggregation.h"

namespace rrr {
namespace {

bool Contains(const std::vector<int64_t>& v, int64_t x) { return std::find(v.begin(), v.end(), x) != v.end(); }

// Official sentinel score of a segment's first frame (it has no incoming edges).
constexpr double kFirstFrameScore = 100.0;

}  // namespace

StreamBackend::StreamBackend(const StreamOptions& options)
    : options_(options), bank_(options.keyframes), gate_(options.gate), segments_(options.segment) {
  options_.Check();
}

double StreamBackend::EdgeScore(const PairEdge& edge) const {
  return options_.gate.score == "softplus_mean_logit" ? Softplus(AveragedLogit(edge)) : AveragedConfidence(edge);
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
    r.score = score;
    const GateVerdict v = gate_.Evaluate(score);
    r.gate_threshold = v.threshold;
    r.accepted = !v.rejected;
    loss_of_track = v.loss_of_track;
  } else {
    r.accepted = true;
  }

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
  if (r.reset != ResetReason::kNone) {
    const std::vector<int64_t> recent(recent_.begin(), recent_.end());
    r.bridge = segments_.SelectBridge(recent, cache_);
    for (int64_t f : cache_) {
      if (!Contains(r.bridge, f) && !Contains(r.evicted, f)) r.evicted.push_back(f);
    }
    StartSegmentFromBridge(r.bridge);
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

void StreamBackend::ForgetUnusedFrames() {
  for (auto it = frames_.begin(); it != frames_.end();) {
    const bool used = Contains(cache_, it->first) || std::find(recent_.begin(), recent_.end(), it->first) != recent_.end();
    it = used ? std::next(it) : frames_.erase(it);
  }
}

double StreamBackend::ReplayBridge(const std::vector<BridgeEdge>& edges) {
  if (pending_bridge_.empty()) {
    throw InputError("bridge replay", "", "no segment reset is pending", "a call right after a reset");
  }
  std::vector<std::pair<double, double>> ratios;  // (ratio, weight)
  for (const BridgeEdge& b : edges) {
    const int64_t i = b.edge.reference, j = b.target;
    if (!Contains(pending_bridge_, i) || !Contains(pending_bridge_, j) || i == j) {
      throw InputError("bridge replay", "edge " + std::to_string(i) + " -> " + std::to_string(j),
                       "frame not in the bridge", "edges between two different bridge frames");
    }
    const Rigid3 old = frames_.at(j).cam_from_world * frames_.at(i).cam_from_world.Inverse();
    const double t_new = b.edge.target_from_reference.translation().norm();
    const double t_old = old.translation().norm();
    if (t_new > 1e-12 && std::isfinite(t_new) && t_old > 0.0) ratios.emplace_back(t_old / t_new, AveragedConfidence(b.edge));
  }
  if (options_.segment.scale == "bridge" && !ratios.empty()) {
    std::sort(ratios.begin(), ratios.end());
    double total = 0.0;
    for (const auto& r : ratios) total += r.second;
    double acc = 0.0;
    for (const auto& r : ratios) {  // weighted median: first ratio reaching half of the weight
      acc += r.second;
      if (acc >= 0.5 * total) {
        scale_factor_ = r.first;
        break;
      }
    }
  }
  pending_bridge_.clear();
  return scale_factor_;
}

void StreamBackend::SetScaleFactor(double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw InputError("scale factor", "", "not a positive finite number", "a scale > 0");
  }
  scale_factor_ = scale;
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
  for (const auto& [id, state] : frames_) bytes += sizeof(id) + sizeof(state) + state.token.capacity() * sizeof(double) + 32;
  return bytes;
}

}  // namespace rrr
