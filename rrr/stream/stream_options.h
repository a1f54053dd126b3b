// rrr/stream/stream_options: every parameter of the streaming back-end, with the paper's
// defaults (paper §3.2-3.3 and its streaming appendix). The official demo's values are the
// presets official-test / -local / -long / -strided (StreamPreset, configs/stream/*.yaml);
// docs/streaming.md explains each field and the paper-vs-official differences.
#pragma once

#include <string>
#include <vector>

#include "rrr/core/options.h"
#include "rrr/refine/refine_options.h"

namespace rrr {

// Modes are enums in the library; options files, --set and options.yaml spell them by the names
// listed with each (OptionVisitor::EnumField).
enum class ContextMode { kKeyframes, kAll };                     // keyframes, all
enum class KeyframeAdmission { kNovelty, kInterval };            // novelty, interval
enum class KeyframeCulling { kUtility, kScore };                 // utility, score
enum class ReferenceRanking { kConfidence, kLogit };             // confidence, logit
enum class FusionWeights { kSoftmaxConfidence, kSoftmaxLogit };  // softmax_confidence, softmax_logit
enum class FusedTranslation { kCameraCenter, kCamFromWorld };    // camera_center, cam_from_world
enum class FrameScore { kMeanConfidence, kSoftplusMeanLogit };   // mean_confidence, softplus_mean_logit
enum class BridgeSource { kRecent, kCache };                     // recent, cache
enum class SegmentScale { kBridge, kCarry, kDepthRansac };       // bridge, carry, depth_ransac
enum class MetricPool { kFirst, kBridge };                       // first, bridge
enum class MetricNetworkDepth { kFocal, kRaw };                  // focal, raw

// Which frames stay in the network's KV cache (and so are the references of the next frame).
struct ContextOptions {
  // "keyframes": segment anchors + keyframe bank (+ the recent_frames most recent frames);
  // "all": every accepted frame of the segment (official kv_cache_mode all).
  ContextMode mode = ContextMode::kKeyframes;
  int recent_frames = 0;  // keyframes mode: also keep the last N accepted frames (official dynamic: 1)
  int anchor_frames = 1;  // first N frames of a segment always kept (frame 1; official bank_initial_frames)
  void Visit(OptionVisitor& v);
  void Check() const;
};

// Admission to and culling from the keyframe bank.
struct KeyframeOptions {
  bool enabled = true;  // false: no bank is kept (official test preset keeps none)
  KeyframeAdmission admission =
      KeyframeAdmission::kNovelty;  // novelty: max cosine below tau; interval: every `interval` frames
  double novelty_threshold = 0.98;  // tau: admit when max cosine of the token to the bank is below it
  int max_interval = 20;            // Delta_max: force-admit when this many frames passed without admission
  int interval = 10;                // interval admission: every N-th frame
  int max_keyframes = 100;          // M_max, bank capacity (the protected anchor is not counted)
  KeyframeCulling culling =
      KeyframeCulling::kUtility;  // utility: lowest u_j = d_j * c_j; score: lowest frame score (official)
  bool protect_anchor = true;     // the segment's first frame is never evicted and not counted in M_max
  void Visit(OptionVisitor& v);
  void Check() const;
};

// Fusion of the candidate poses proposed by the references.
struct AggregationOptions {
  // References fused, ranked by averaged confidence; 0 = all of them (the paper fuses every reference
  // "when computation permits" and calls top-K an efficiency cap, R^3 §3.2).
  int top_k = 0;
  ReferenceRanking rank_by =
      ReferenceRanking::kConfidence;  // confidence: (sp(l_R)+sp(l_T))/2; logit: (l_R+l_T)/2 (official)
  FusionWeights weights =
      FusionWeights::kSoftmaxConfidence;  // softmax over softplus confidences (paper) or "softmax_logit"
  // Averaged translation: "camera_center" (the paper's c2w t_j) or "cam_from_world" (official w2c pose_enc t).
  FusedTranslation fuse_translation = FusedTranslation::kCameraCenter;
  void Visit(OptionVisitor& v);
  void Check() const;
};

// Post-hoc outlier gate on the mean pair confidence of a frame against its context.
struct GateOptions {
  bool enabled = true;
  int calibration_frames = 3;          // N_cal: frames after the anchor whose mean confidence is the baseline
  double threshold_ratio = 0.15;       // tau_out: reject below this fraction of the baseline
  int max_consecutive_rejections = 3;  // N_rej: this many rejections in a row = loss of track
  // Frame score: "mean_confidence" = mean_i (sp(l_R)+sp(l_T))/2 (paper);
  // "softplus_mean_logit" = mean_i sp((l_R+l_T)/2) (official post_score).
  FrameScore score = FrameScore::kMeanConfidence;
  void Visit(OptionVisitor& v);
  void Check() const;
};

// Segment resets: loss of track, drought, length cap; bridges between segments.
struct SegmentOptions {
  bool reset_on_loss_of_track = true;  // reset after N_rej consecutive gate rejections
  int max_segment_frames = 0;          // L_max: reset when a segment has this many frames (0 = off)
  int num_bridge_frames = 5;           // frames shared by consecutive segments (paper: 3-10)
  // "recent": the last accepted frames; "cache": the last frames of the KV cache order (official).
  BridgeSource bridge_source = BridgeSource::kRecent;
  // Scale of the new segment: "bridge" = weighted median ratio of old to replayed bridge translations
  // (when the caller supplies replayed bridge edges), "carry" = keep the previous scale factor,
  // "depth_ransac" = the official fallback acceptance: depth-RANSAC scale (supplied by the caller)
  // combined with the pose-distance scale, bridge poses blended old/new, drought replays accepted
  // only when the bridge scores do not drop (rrr/stream/fallback_fusion.h).
  SegmentScale scale = SegmentScale::kBridge;
  int depth_ransac_seed = 0;            // seed of the depth-RANSAC hypotheses (official: unseeded global RNG)
  bool drought_enabled = false;         // official drought detector (modes long / strided)
  int drought_length = 3;               // consecutive low scores that make a drought
  double drought_threshold = 0.0;       // absolute score threshold
  double drought_threshold_pct = 45.0;  // percent of the warmup mean score
  int drought_warmup_frames = 5;        // segment frames (anchor skipped) whose mean score is the warmup
  int min_segment_frames = 16;          // no drought reset before the segment has this many frames
  void Visit(OptionVisitor& v);
  void Check() const;
};

// Metric anchoring (used only when the caller has a metric-depth source, e.g. rrr reconstruct
// --metric-depth): how a segment's scale is fitted to metric depth (rrr/stream/metric_scale.h).
struct MetricScaleOptions {
  // Frames whose depths are pooled: "first" = the segment's first frame (paper: frame 0, after a
  // reset the bridge's first frame); "bridge" = frame 0, and after a reset every bridge frame
  // (official: the metric scale over ref + bridge).
  MetricPool pool = MetricPool::kFirst;
  double min_confidence = 1.02;  // predicted-depth confidence a pixel must exceed (official metric_min_conf)
  double min_depth = 1e-4;       // both depths must exceed this (official 1e-4)
  double trim_low = 0.05;        // ratios below this quantile are dropped before the median
  double trim_high = 0.95;       // and above this one (official: 5 % / 95 %)
  int min_pixels = 100;          // fewer valid pixels: the segment is not anchored (a warning)
  // With a metric-depth network (--metric-checkpoint): "focal" = its canonical depth times f / 300
  // (f: the frame's focal in network pixels; DA3's metric rule); "raw" = its output as metres (the
  // official R^3 code). Ignored for metric depth maps from a folder.
  MetricNetworkDepth network_depth = MetricNetworkDepth::kFocal;
  // Beyond the paper, for metric depth maps (--metric-depth DIR): measure every edge against the
  // maps of its two frames by dense RGB-D alignment (rrr/geometry/rgbd_alignment.h), started from the
  // network's edge in metres, and hand the aligned edge to the back-end where at least
  // align_min_overlap of the reference's depth pixels agree and their grey-level RMS residual is at
  // most align_max_gray_rmse (of 1); elsewhere the network's edge stays.
  bool align_edges = false;
  double align_min_overlap = 0.25;
  double align_max_gray_rmse = 0.1;
  // And where the camera centre the aligned edge proposes is within align_max_disagreement of its
  // baseline from the centre the best-agreeing aligned edge of the frame proposes.
  double align_max_disagreement = 0.2;
  void Visit(OptionVisitor& v);
  void Check() const;
};

struct StreamOptions {
  ContextOptions context;
  KeyframeOptions keyframes;
  AggregationOptions aggregation;
  GateOptions gate;
  SegmentOptions segment;
  MetricScaleOptions metric;
  bool refine_at_end = false;  // pose-graph refinement over the logged bank edges in Finish()
  PoseGraphOptions refine;
  void Visit(OptionVisitor& v);
  void Check() const;
};

// Built-in presets: "paper", "paper-single-pass" (the paper's long-sequence and DL3DV protocol: "a single
// pass without reset", so neither the outlier gate nor loss-of-track resets), "short-context" (`paper`
// without a keyframe bank: the context is the segment's anchor and its 7 most recent frames, for models
// trained on clips of up to 9 views; a new segment every 30 frames with a 1-frame bridge and the
// depth scale), "official-test", "official-local", "official-long", "official-strided".
// configs/stream/<name>.yaml hold the same values (a test keeps them equal).
std::vector<std::string> StreamPresetNames();
std::string StreamPresetList();  // the names joined by ", " (help texts, errors)
StreamOptions StreamPreset(const std::string& name);  // InputError for an unknown name

// `preset_or_path`: a built-in preset name or a YAML file (loaded over the paper defaults);
// then the dotted `overrides` ("gate.enabled=false"); then Check().
StreamOptions ResolveStreamOptions(const std::string& preset_or_path, const std::vector<std::string>& overrides);

}  // namespace rrr
