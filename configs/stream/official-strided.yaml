# Official R^3 demo `--mode strided`: all-frames KV cache plus the fallback (forced reset every 100 frames,
# drought detector, 10-frame bridge). Metric scale as for official-long.
# Every field is listed; docs/streaming.md explains each. Override any with --set name=value.
context:
  mode: all  # keyframes: anchors + bank (+ recent frames); all: every accepted frame of the segment
  recent_frames: 0  # keyframes mode: also keep the last N accepted frames
  anchor_frames: 1  # first N frames of a segment always kept in the context
keyframes:
  enabled: true  # keep a keyframe bank at all
  admission: novelty  # novelty (max cosine below tau, forced after max_interval) or interval
  novelty_threshold: 0.985  # tau: admit when the max cosine to the bank is below
  max_interval: 30  # Delta_max: force-admit after this many frames without admission
  interval: 10  # interval admission: every N-th frame
  max_keyframes: 100  # M_max: bank capacity (protected anchor not counted)
  culling: score  # utility: lowest d_j*c_j; score: lowest running-max outgoing confidence
  protect_anchor: false  # the segment's first frame is never culled nor counted
aggregation:
  top_k: 999  # references kept for fusion, ranked by averaged confidence
  rank_by: logit  # confidence: mean of softplus confidences; logit: mean logit (official)
  weights: softmax_logit  # softmax_confidence (paper) or softmax_logit (official)
  fuse_translation: cam_from_world  # camera_center (paper, c2w) or cam_from_world (official w2c)
gate:
  enabled: false  # reject frames whose mean pair confidence is below tau_out * baseline
  calibration_frames: 3  # N_cal: frames whose mean confidence is the baseline
  threshold_ratio: 0.15  # tau_out: fraction of the baseline
  max_consecutive_rejections: 3  # N_rej: rejections in a row = loss of track
  score: softplus_mean_logit  # mean_confidence (paper) or softplus_mean_logit (official post_score)
segment:
  reset_on_loss_of_track: false  # reset the segment after N_rej rejections
  max_segment_frames: 100  # L_max: reset when a segment has this many frames (0 off)
  num_bridge_frames: 10  # frames shared by consecutive segments
  bridge_source: cache  # recent: last accepted frames; cache: last frames in cache order
  scale: depth_ransac  # bridge: median old/replayed translation ratio; carry: keep; depth_ransac: official
  depth_ransac_seed: 0  # seed of the depth-RANSAC hypotheses (depth_ransac)
  drought_enabled: true  # official drought detector
  drought_length: 3  # consecutive low scores that make a drought
  drought_threshold: 0  # absolute drought score threshold
  drought_threshold_pct: 45  # drought threshold in percent of the warmup mean
  drought_warmup_frames: 5  # segment frames (anchor skipped) in the warmup mean
  min_segment_frames: 16  # no drought reset in a shorter segment
metric:
  pool: bridge  # first: the segment's first frame (paper); bridge: every bridge frame after a reset (official)
  min_confidence: 1.02  # predicted-depth confidence a pixel must exceed
  min_depth: 0.0001  # both depths must exceed this
  trim_low: 0.05  # ratio quantile below which pixels are dropped
  trim_high: 0.95  # ratio quantile above which pixels are dropped
  min_pixels: 100  # fewer valid pixels: the segment is not anchored
  network_depth: raw  # metric-depth network output: focal = depth * f / 300 (DA3), raw = as metres (official R^3)
  align_edges: false  # align each edge to the metric depth maps of its frames (dense RGB-D; needs --metric-depth DIR)
  align_min_overlap: 0.25  # share of the reference's depth pixels that must agree for an aligned edge to be used
  align_max_gray_rmse: 0.1  # grey-level RMS residual (0-1) of the agreeing pixels above which an aligned edge is not used
  align_max_disagreement: 0.2  # an aligned edge whose proposed camera centre is farther than this share of its baseline from the best-agreeing edge's is not used
refine_at_end: false  # pose-graph refinement over the logged edges in Finish()
refine:
  huber_rotation: 0.05  # Huber threshold on the chordal rotation residual ||R - R_hat||_F
  huber_translation: 0.1  # Huber threshold on the translation residual (scene units)
  weighting: softplus  # softplus: edge weights softplus(logit); unit: all edges weigh 1
  max_iterations: 200  # Levenberg-Marquardt iterations (Ceres)
  function_tolerance: 1e-16  # stop when |cost change| / cost is below this
  gradient_tolerance: 1e-16  # stop when the max norm of the projected gradient is below this
  parameter_tolerance: 1e-16  # stop when |step| <= tol * (|x| + tol)
