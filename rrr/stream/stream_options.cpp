#include "rrr/stream/stream_options.h"

#include <filesystem>

#include "rrr/core/error.h"

namespace rrr {

void ContextOptions::Visit(OptionVisitor& v) {
  v.EnumField("mode", mode, {"keyframes", "all"},
              "keyframes: anchors + bank (+ recent frames); all: every accepted frame of the segment");
  v.Field("recent_frames", recent_frames, "keyframes mode: also keep the last N accepted frames");
  v.Field("anchor_frames", anchor_frames, "first N frames of a segment always kept in the context");
}
void ContextOptions::Check() const {
  RequireOption(recent_frames >= 0, "context.recent_frames", "must be >= 0", "an integer >= 0");
  RequireOption(anchor_frames >= 0, "context.anchor_frames", "must be >= 0", "an integer >= 0");
}

void KeyframeOptions::Visit(OptionVisitor& v) {
  v.Field("enabled", enabled, "keep a keyframe bank at all");
  v.EnumField("admission", admission, {"novelty", "interval"},
              "novelty (max cosine below tau, forced after max_interval) or interval");
  v.Field("novelty_threshold", novelty_threshold, "tau: admit when the max cosine to the bank is below");
  v.Field("max_interval", max_interval, "Delta_max: force-admit after this many frames without admission");
  v.Field("interval", interval, "interval admission: every N-th frame");
  v.Field("max_keyframes", max_keyframes, "M_max: bank capacity (protected anchor not counted)");
  v.EnumField("culling", culling, {"utility", "score"},
              "utility: lowest d_j*c_j; score: lowest running-max outgoing confidence");
  v.Field("protect_anchor", protect_anchor, "the segment's first frame is never culled nor counted");
}
void KeyframeOptions::Check() const {
  RequireOption(novelty_threshold > -1.0 && novelty_threshold <= 1.0, "keyframes.novelty_threshold", "out of range",
                "a cosine in (-1, 1]");
  RequireOption(max_interval >= 1, "keyframes.max_interval", "must be >= 1", "an integer >= 1");
  RequireOption(interval >= 1, "keyframes.interval", "must be >= 1", "an integer >= 1");
  RequireOption(max_keyframes >= 1, "keyframes.max_keyframes", "must be >= 1", "an integer >= 1");
}

void AggregationOptions::Visit(OptionVisitor& v) {
  v.Field("top_k", top_k, "references fused, ranked by averaged confidence; 0 = all (paper)");
  v.EnumField("rank_by", rank_by, {"confidence", "logit"},
              "confidence: mean of softplus confidences; logit: mean logit (official)");
  v.EnumField("weights", weights, {"softmax_confidence", "softmax_logit"},
              "softmax_confidence (paper) or softmax_logit (official)");
  v.EnumField("fuse_translation", fuse_translation, {"camera_center", "cam_from_world"},
              "camera_center (paper, c2w) or cam_from_world (official w2c)");
}
void AggregationOptions::Check() const {
  RequireOption(top_k >= 0, "aggregation.top_k", "must be >= 0", "0 (all references) or the number kept");
}

void GateOptions::Visit(OptionVisitor& v) {
  v.Field("enabled", enabled, "reject frames whose mean pair confidence is below tau_out * baseline");
  v.Field("calibration_frames", calibration_frames, "N_cal: frames whose mean confidence is the baseline");
  v.Field("threshold_ratio", threshold_ratio, "tau_out: fraction of the baseline");
  v.Field("max_consecutive_rejections", max_consecutive_rejections, "N_rej: rejections in a row = loss of track");
  v.EnumField("score", score, {"mean_confidence", "softplus_mean_logit"},
              "mean_confidence (paper) or softplus_mean_logit (official post_score)");
}
void GateOptions::Check() const {
  RequireOption(calibration_frames >= 1, "gate.calibration_frames", "must be >= 1", "an integer >= 1");
  RequireOption(threshold_ratio >= 0.0 && threshold_ratio < 1.0, "gate.threshold_ratio", "out of range",
                "a number in [0, 1)");
  RequireOption(max_consecutive_rejections >= 1, "gate.max_consecutive_rejections", "must be >= 1", "an integer >= 1");
}

void SegmentOptions::Visit(OptionVisitor& v) {
  v.Field("reset_on_loss_of_track", reset_on_loss_of_track, "reset the segment after N_rej rejections");
  v.Field("max_segment_frames", max_segment_frames, "L_max: reset when a segment has this many frames (0 off)");
  v.Field("num_bridge_frames", num_bridge_frames, "frames shared by consecutive segments");
  v.EnumField("bridge_source", bridge_source, {"recent", "cache"},
              "recent: last accepted frames; cache: last frames in cache order");
  v.EnumField("scale", scale, {"bridge", "carry", "depth_ransac"},
              "bridge: median old/replayed translation ratio; carry: keep; depth_ransac: official");
  v.Field("depth_ransac_seed", depth_ransac_seed, "seed of the depth-RANSAC hypotheses (depth_ransac)");
  v.Field("drought_enabled", drought_enabled, "official drought detector");
  v.Field("drought_length", drought_length, "consecutive low scores that make a drought");
  v.Field("drought_threshold", drought_threshold, "absolute drought score threshold");
  v.Field("drought_threshold_pct", drought_threshold_pct, "drought threshold in percent of the warmup mean");
  v.Field("drought_warmup_frames", drought_warmup_frames, "segment frames (anchor skipped) in the warmup mean");
  v.Field("min_segment_frames", min_segment_frames, "no drought reset in a shorter segment");
}
void SegmentOptions::Check() const {
  RequireOption(max_segment_frames >= 0, "segment.max_segment_frames", "must be >= 0", "an integer >= 0");
  RequireOption(num_bridge_frames >= 1, "segment.num_bridge_frames", "must be >= 1", "an integer >= 1");
  RequireOption(max_segment_frames == 0 || max_segment_frames > num_bridge_frames, "segment.max_segment_frames",
                "not larger than num_bridge_frames", "0 or more than segment.num_bridge_frames");
  RequireOption(depth_ransac_seed >= 0, "segment.depth_ransac_seed", "must be >= 0", "an integer >= 0");
  RequireOption(drought_length >= 1, "segment.drought_length", "must be >= 1", "an integer >= 1");
  RequireOption(drought_threshold_pct >= 0.0, "segment.drought_threshold_pct", "must be >= 0", "a number >= 0");
  RequireOption(drought_warmup_frames >= 1, "segment.drought_warmup_frames", "must be >= 1", "an integer >= 1");
  RequireOption(min_segment_frames >= 0, "segment.min_segment_frames", "must be >= 0", "an integer >= 0");
}

void MetricScaleOptions::Visit(OptionVisitor& v) {
  v.EnumField("pool", pool, {"first", "bridge"},
              "first: the segment's first frame (paper); bridge: every bridge frame after a reset (official)");
  v.Field("min_confidence", min_confidence, "predicted-depth confidence a pixel must exceed");
  v.Field("min_depth", min_depth, "both depths must exceed this");
  v.Field("trim_low", trim_low, "ratio quantile below which pixels are dropped");
  v.Field("trim_high", trim_high, "ratio quantile above which pixels are dropped");
  v.Field("min_pixels", min_pixels, "fewer valid pixels: the segment is not anchored");
  v.EnumField("network_depth", network_depth, {"focal", "raw"},
              "metric-depth network output: focal = depth * f / 300 (DA3), raw = as metres (official R^3)");
  v.Field("align_edges", align_edges,
          "align each edge to the metric depth maps of its frames (dense RGB-D; needs --metric-depth DIR)");
  v.Field("align_min_overlap", align_min_overlap,
          "share of the reference's depth pixels that must agree for an aligned edge to be used");
  v.Field("align_max_gray_rmse", align_max_gray_rmse,
          "grey-level RMS residual (0-1) of the agreeing pixels above which an aligned edge is not used");
  v.Field("align_max_disagreement", align_max_disagreement,
          "an aligned edge whose proposed camera centre is farther than this share of its baseline from "
          "the best-agreeing edge's is not used");
}
void MetricScaleOptions::Check() const {
  RequireOption(min_depth >= 0.0, "metric.min_depth", "must be >= 0", "a number >= 0");
  RequireOption(trim_low >= 0.0 && trim_low < trim_high && trim_high <= 1.0, "metric.trim_low / trim_high",
                "not 0 <= trim_low < trim_high <= 1", "quantiles such as 0.05 and 0.95");
  RequireOption(min_pixels >= 1, "metric.min_pixels", "must be >= 1", "an integer >= 1");
  RequireOption(align_min_overlap >= 0.0 && align_min_overlap <= 1.0, "metric.align_min_overlap",
                "not in [0, 1]", "a share such as 0.25");
  RequireOption(align_max_disagreement > 0.0, "metric.align_max_disagreement", "must be > 0", "a share such as 0.2");
  RequireOption(align_max_gray_rmse > 0.0, "metric.align_max_gray_rmse", "must be > 0", "a number > 0 such as 0.1");
}

void StreamOptions::Visit(OptionVisitor& v) {
  v.Section("context", context, "KV-cache / reference policy");
  v.Section("keyframes", keyframes, "keyframe bank");
  v.Section("aggregation", aggregation, "confidence-weighted pose fusion");
  v.Section("gate", gate, "outlier gate");
  v.Section("segment", segment, "segment resets and bridges");
  v.Section("metric", metric, "metric anchoring (with a metric-depth source)");
  v.Field("refine_at_end", refine_at_end, "pose-graph refinement over the logged edges in Finish()");
  v.Section("refine", refine, "pose-graph refinement");
}
void StreamOptions::Check() const {
  context.Check();
  keyframes.Check();
  aggregation.Check();
  gate.Check();
  segment.Check();
  metric.Check();
  refine.Check();
}

std::vector<std::string> StreamPresetNames() {
  return {"paper",         "paper-single-pass", "short-context", "official-test", "official-local", "official-long",
          "official-strided"};
}

std::string StreamPresetList() {
  std::string list;
  for (const auto& n : StreamPresetNames()) list += (list.empty() ? "" : ", ") + n;
  return list;
}

StreamOptions StreamPreset(const std::string& name) {
  StreamOptions o;  // the paper's values are the struct defaults
  if (name == "paper") return o;
  if (name == "paper-single-pass") {  // every frame gets a pose, in one segment
    o.gate.enabled = false;
    o.segment.reset_on_loss_of_track = false;
    return o;
  }
  if (name == "short-context") {  // the anchor + the 7 most recent frames (+ the new one): a model trained on short clips
    o.keyframes.enabled = false;
    o.context.recent_frames = 7;
    // A new segment every 30 frames, before the anchor faces away from the new frames, joined by one
    // bridge frame whose old and replayed depth give the new segment's scale. With the paper's 5-frame
    // bridge the old poses of the bridge disagree with the new segment's edges and the bundled model's
    // next segment shrinks (docs/streaming.md, "Presets").
    o.segment.max_segment_frames = 30;
    o.segment.num_bridge_frames = 1;
    o.segment.scale = SegmentScale::kDepthRansac;
    return o;
  }
  bool known = false;
  for (const auto& n : StreamPresetNames()) known = known || n == name;
  if (!known) {
    throw InputError("preset", name, "unknown stream preset", "one of: " + StreamPresetList() + ", or a YAML file");
  }
  // Common to the official demo presets (docs/r3_official.md b.2, b.6, b.7).
  o.keyframes.novelty_threshold = 0.985;
  o.keyframes.max_interval = 30;
  o.keyframes.max_keyframes = 100;
  o.keyframes.culling = KeyframeCulling::kScore;
  o.keyframes.protect_anchor = false;
  o.aggregation.top_k = 999;
  o.aggregation.rank_by = ReferenceRanking::kLogit;
  o.aggregation.weights = FusionWeights::kSoftmaxLogit;
  o.aggregation.fuse_translation = FusedTranslation::kCamFromWorld;
  o.gate.enabled = false;  // the demo passes --evict_low_conf_threshold 0
  o.gate.score = FrameScore::kSoftplusMeanLogit;
  o.segment.reset_on_loss_of_track = false;
  o.segment.bridge_source = BridgeSource::kCache;
  o.segment.num_bridge_frames = 10;
  o.segment.min_segment_frames = 16;
  o.segment.drought_length = 3;
  o.segment.drought_threshold = 0.0;
  o.segment.drought_threshold_pct = 45.0;
  o.segment.drought_warmup_frames = 5;
  o.context.anchor_frames = 1;
  const bool fallback = name == "official-long" || name == "official-strided";
  const bool dynamic = name == "official-local" || name == "official-long";
  o.context.mode = dynamic ? ContextMode::kKeyframes : ContextMode::kAll;
  o.context.recent_frames = dynamic ? 1 : 0;
  // The registry is filled only in dynamic mode or with the fallback on.
  o.keyframes.enabled = dynamic || fallback;
  o.segment.drought_enabled = fallback;
  if (fallback) o.segment.scale = SegmentScale::kDepthRansac;
  // The official fallback recomputes the metric scale over ref + bridge (docs/r3_official.md b.4).
  if (fallback) o.metric.pool = MetricPool::kBridge;
  // The official code anchors on DA3-Metric's raw output, without DA3's f / 300 (docs/r3_official.md b.4).
  o.metric.network_depth = MetricNetworkDepth::kRaw;
  o.segment.max_segment_frames = name == "official-long" ? 300 : name == "official-strided" ? 100 : 0;
  return o;
}

StreamOptions ResolveStreamOptions(const std::string& preset_or_path, const std::vector<std::string>& overrides) {
  StreamOptions options;
  bool is_preset = false;
  for (const auto& n : StreamPresetNames()) is_preset = is_preset || n == preset_or_path;
  if (is_preset) {
    options = StreamPreset(preset_or_path);
  } else if (std::filesystem::is_regular_file(preset_or_path)) {
    ApplyYamlFile(VisitOf(options), preset_or_path);
  } else {
    StreamPreset(preset_or_path);  // throws the "unknown preset" error listing the names
  }
  ApplyOverrides(VisitOf(options), overrides);
  options.Check();
  return options;
}

}  // namespace rrr
