// rrr/stream/stream_backend: the streaming back-end facade -- edges and tokens in, poses and
// KV-cache instructions out. Torch-free; the reconstructor drives it like this:
//
//   StreamBackend backend(options);
//   for each frame j:
//     refs = backend.Context();                 // frames whose KV entries the cache must hold
//     run the network on j against the cache; pair j with every frame of refs
//     FrameResult r = backend.PushFrame(j, token_j, edges);   // edges refs[k] -> j
//     apply r.retention: drop r.retention.evict from the KV cache, forget the replay inputs
//                        (images, raw depth) of r.retention.release
//     if (r.reset): replay r.bridge on a fresh cache, pass the replay's edges among the bridge
//                   frames (and, segment.scale depth_ransac, the depth scale) to CompleteReset();
//                   keep the fresh cache unless the replay was rejected, then apply the report's
//                   retention the same way.
//   StreamSummary s = backend.Finish();         // optional pose-graph refinement
//
// The back-end alone decides what is kept: a caller that applies every RetentionDecision holds
// exactly the KV entries of Context() and the replay inputs of the frames a later bridge may replay.
// Memory is bounded by the context: the back-end keeps state only for frames in the cache and
// the last max(num_bridge_frames, recent_frames) accepted frames, unless refine_at_end logs edges.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rrr/refine/pose_graph.h"
#include "rrr/stream/fallback_fusion.h"
#include "rrr/stream/keyframe_bank.h"
#include "rrr/stream/outlier_gate.h"
#include "rrr/stream/pair_edge.h"
#include "rrr/stream/segment_manager.h"
#include "rrr/stream/stream_options.h"

namespace rrr {

// What a caller drops now, frame by frame; one comes with every PushFrame and every CompleteReset.
// `evict` is in cache order (the step's context, then the new frame), `release` in frame order.
// While a reset's replay is pending, what a rejected replay would restore is not dropped: the
// CompleteReset report's decision drops it once the replay is resolved.
struct RetentionDecision {
  std::vector<int64_t> evict;    // out of the context: drop their KV entries and pair-head memory
  std::vector<int64_t> release;  // no later bridge can replay them: drop their kept network inputs
};

struct FrameResult {
  int64_t frame = -1;
  bool accepted = false;                   // false: rejected by the gate (no pose; evict its KV entries)
  Rigid3 cam_from_world;                   // valid when accepted (world = the stream's first camera)
  Rigid3 world_from_cam;                   // its inverse
  bool keyframe = false;                   // admitted to the bank
  bool forced_keyframe = false;            // admitted by Delta_max (or as the segment's first entry)
  std::optional<int64_t> culled;           // keyframe culled from the bank by this admission
  int segment = 0;                         // segment the frame belongs to
  int num_references = 0;                  // |C_t| the frame was paired with
  double score = 0.0;                      // gate score (mean pair confidence; 0 for a first frame)
  double gate_threshold = 0.0;             // tau_out * baseline in force (0 while calibrating or off)
  std::vector<int64_t> cache;              // the context after this step (cache order) = the next frame's references
  RetentionDecision retention;             // what to drop now (evict may hold `frame`: a rejected frame)
  ResetReason reset = ResetReason::kNone;  // a segment reset happened after this frame
  std::vector<int64_t> bridge;             // on reset: frames to replay on a fresh cache, in order
};

// An edge of the bridge replay (both frames in the bridge).
struct BridgeEdge {
  int64_t target = -1;
  PairEdge edge;  // edge.reference -> target
};

// What CompleteReset decided.
struct BridgeReplayReport {
  std::vector<int64_t> bridge;
  ResetReason reason = ResetReason::kNone;
  // false: a drought replay that lowered the bridge scores; the back-end is back in the state it
  // had before the reset (the segment goes on, its length count restarts) and the caller keeps its
  // live KV cache, less `retention.evict`, instead of the replay's.
  bool accepted = true;
  double scale = 1.0;                          // the scale factor in use after the call
  double pose_scale = 1.0;                     // depth_ransac: pose-distance weighted median
  std::optional<double> depth_scale;           // depth_ransac: the caller's depth-RANSAC scale
  std::vector<double> old_scores, new_scores;  // depth_ransac: bridge frame scores before / in the replay
  std::vector<int64_t> cache;                  // the context after the call
  // The rest of the reset step's decision, now that the replay is resolved: accepted, the frames of
  // the live cache outside the bridge; rejected, those outside the restored context.
  RetentionDecision retention;
};

struct StreamSummary {
  int64_t frames = 0, accepted = 0, rejected = 0, keyframe_admissions = 0, resets = 0;
  int64_t rejected_replays = 0;  // drought replays rejected (not counted in resets)
  int peak_context = 0;          // max |C_t| any frame was paired with
  bool refined = false;
  PoseGraphReport refine_report;
  std::vector<int64_t> refined_frames;  // with refined_cam_from_world, when refined
  std::vector<Rigid3> refined_cam_from_world;
};

class StreamBackend {
 public:
  explicit StreamBackend(const StreamOptions& options);

  const std::vector<int64_t>& Context() const { return state_.cache; }
  // Frame ids must increase. `edges` must come from frames of Context(), each at most once, and
  // be non-empty unless the context is empty (the stream's first frame). InputError otherwise.
  FrameResult PushFrame(int64_t frame, const std::vector<double>& token, const std::vector<PairEdge>& edges);
  // After a reset, the one call that completes it: the replay's edges among the bridge frames set
  // the new segment's scale factor, by segment.scale:
  //  * bridge: the confidence-weighted median of |t_old| / |t_new| over the edges (t_old from the
  //    bridge frames' stored poses); keep: the scale stays. The replay is always accepted.
  //  * depth_ransac (the official fallback acceptance): replay poses by the streaming aggregation
  //    over the replay edges (bridge[0] = identity), replay scores (bridge[0]: 100), a drought
  //    replay rejected unless FallbackImprovesBridgeScores (the back-end is then back in its state
  //    before the reset), scale = ResolveFallbackScale(pose-distance scale, depth_scale), and each
  //    bridge frame's pose the blend of its old motion from bridge[0] (the edge logged at its step)
  //    and the replayed one times the scale, applied to bridge[0]'s old pose
  //    (rrr/stream/fallback_fusion.h). The new scale replaces the old (it is not multiplied by it),
  //    as in the official code. `depth_scale` is used by this mode only.
  // A pending AnchorScale replaces the estimate in every mode. InputError when no reset is pending or
  // an edge is not between two bridge frames.
  BridgeReplayReport CompleteReset(const std::vector<BridgeEdge>& edges,
                                   std::optional<double> depth_scale = std::nullopt);
  // A known scale (metric anchoring: metric / raw depth) is the current segment's scale factor from now on.
  // Between a reset and CompleteReset it is the new segment's: CompleteReset uses it instead of
  // estimating a scale (a rejected drought replay discards it).
  void AnchorScale(double scale);
  double scale_factor() const { return scale_factor_; }
  // The pose of a frame the back-end keeps state for (the context and the recent frames), in the
  // scaled units the stream's poses are in; nullopt for any other frame.
  std::optional<Rigid3> FramePose(int64_t frame) const;

  StreamSummary Finish();

  std::vector<int64_t> KeyframeIds() const { return state_.bank.Frames(); }
  // Whether the options let a segment end at all (length cap, drought, or the gate's loss of track):
  // when not, no frame is ever replayed and a caller need keep no replay inputs.
  bool ResetsPossible() const;
  int segment() const { return state_.segments.segment(); }
  const OutlierGate& gate() const { return state_.gate; }
  // Bytes held by the back-end's containers (excluding the refinement edge log if enabled).
  std::size_t MemoryBytes() const;

 private:
  struct FrameState {
    Rigid3 cam_from_world;
    std::vector<double> token;
    double score = 0.0;
  };
  // Everything a rejected drought replay restores: one copyable value.
  struct SegmentState {
    KeyframeBank bank;
    OutlierGate gate;
    SegmentManager segments;
    std::vector<int64_t> cache;
    std::vector<int64_t> anchors;
    std::deque<int64_t> recent;  // last accepted frames of the segment (bridge + recency)
    std::map<int64_t, FrameState> frames;
    // segment.scale depth_ransac: edges reference -> target among the kept frames, translation
    // times the scale in force when logged (the replay's edges unscaled, as the official log holds
    // them).
    std::map<std::pair<int64_t, int64_t>, BlendMotion> edge_log;
  };
  double EdgeScore(const PairEdge& edge) const;
  // Whether a later reset's bridge may replay `frame`: it is in the context or among the recent
  // frames (the bridge comes from one or the other); the back-end keeps state for these frames only.
  bool MayReplay(int64_t frame) const;
  // The step's decision: of what the caller holds (`held_cache` KV entries, `held_frames` inputs),
  // what neither the current state nor, while a rejectable replay is pending, the state it would
  // restore keeps.
  RetentionDecision Retain(const std::vector<int64_t>& held_cache, const std::vector<int64_t>& held_frames) const;
  void StartSegmentFromBridge(const std::vector<int64_t>& bridge);
  void ForgetUnusedFrames();
  void CheckReplayEdges(const std::vector<BridgeEdge>& edges) const;
  double ScaleFromBridgeTranslations(const std::vector<BridgeEdge>& edges) const;
  BridgeReplayReport FuseDepthRansacReplay(const std::vector<BridgeEdge>& edges, std::optional<double> depth_scale);

  StreamOptions options_;
  SegmentState state_;
  std::vector<int64_t> pending_bridge_;
  ResetReason pending_reason_ = ResetReason::kNone;
  // Between a reset and CompleteReset: what the caller still holds after the step's decision.
  std::vector<int64_t> pending_held_cache_, pending_held_frames_;
  // A drought reset under depth_ransac: the state before it, restored if the replay is rejected.
  std::optional<SegmentState> before_reset_;
  double scale_factor_ = 1.0;
  std::optional<double> pending_anchor_;  // AnchorScale between a reset and its replay
  int64_t last_frame_ = -1;
  bool started_ = false;
  StreamSummary summary_;
  // refine_at_end: every accepted frame's pose and every accepted edge.
  std::vector<int64_t> log_frames_;
  std::vector<Rigid3> log_poses_;
  struct LoggedEdge {
    int64_t reference, target;
    PairEdge edge;
    double scale;
  };
  std::vector<LoggedEdge> log_edges_;
};

}  // namespace rrr
