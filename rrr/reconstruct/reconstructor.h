// rrr/reconstruct/reconstructor: the streaming reconstructor -- frames in, camera poses, intrinsics and
// depth out -- running the R^3 network one frame at a time against a KV cache that holds exactly
// the back-end's context (docs/streaming.md, "Reconstructor API").
//
// Per pushed frame j:
//   1. the KV cache holds the frames of StreamBackend::Context() (checked);
//   2. one network step of j against the cache (global blocks attend to the cached keys and
//      values; the reference camera token only for the stream's first frame), j appended;
//   3. the pair head on [z_i ; z_j] for every cached frame i gives the edges i -> j; with
//      stream.metric.align_edges each is aligned to the metric depth maps of i and j (dense RGB-D,
//      rrr/geometry/rgbd_alignment.h), and the aligned ones that agree replace them;
//   4. StreamBackend::PushFrame fuses them into j's pose and applies the keyframe bank, gate and
//      context policy; the frames it drops (rejected, culled, out of the context) are evicted from
//      the KV cache by id, so memory is bounded by the context, not by the stream;
//   5. on a segment reset the bridge frames (kept images of the last frames, bounded) are replayed
//      with full attention on a fresh cache, which replaces the old one unless the back-end rejects
//      the replay; their edges (and, segment.scale depth_ransac (official), the depth-RANSAC scale
//      of the kept raw depths against the replayed ones) go to StreamBackend::CompleteReset, which
//      sets the new segment's scale (with depth_ransac it also runs the official bridge fusion, and
//      the kept raw depths of the bridge are blended as well).
// Depth is multiplied by the segment's scale factor, as the official code does; with depth_ransac
// the reset frame's depth already gets the new segment's scale (the official fallback runs inside
// that frame's step, before its depth is scaled).
// Full-context mode (ReconstructFullContext) runs a whole clip in one bidirectional forward,
// evaluates the pair head on all ordered pairs, initialises poses by the streaming aggregation
// over earlier frames and refines them with the pose graph.
//
// Torch stays out of this header: the network is held through a pointer to its module.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rrr/core/options.h"
#include "rrr/geometry/camera.h"
#include "rrr/geometry/rigid3.h"
#include "rrr/io/pil_resize.h"
#include "rrr/refine/pose_graph.h"
#include "rrr/stream/fallback_fusion.h"
#include "rrr/reconstruct/frame_source.h"
#include "rrr/stream/stream_backend.h"

namespace rrr {

class Da3NetworkImpl;
class SafetensorsReader;
class SafetensorsWriter;
class BackendJournalWriter;
struct BackendCall;

struct ReconstructorOptions {
  std::string device = "cpu";  // "cpu", "cuda", "cuda:N"
  // Known pinhole intrinsics fx, fy, cx, cy of the *original* images (before resize / crop;
  // for tensor inputs, of the tensor); empty = use the predicted focal (cx = W/2, cy = H/2).
  std::vector<double> intrinsics;
  bool keep_pair_edges = false;  // record every frame's edges in the result (tests, debugging)
  // Metric anchoring (docs/streaming.md, "Metric scale"): a folder of per-frame metric depth maps
  // (rrr/reconstruct/metric_depth.h); empty = none, the reconstruction is in the model's own scale.
  std::string metric_depth;
  double metric_depth_png_scale = 0.001;  // metres per unit of a 16-bit depth PNG
  // Or a metric-depth network (DA3-Metric safetensors, rrr/reconstruct/metric_network.h) run on the
  // anchoring frames; empty = none. Not together with metric_depth.
  std::string metric_checkpoint;
  std::string metric_model_config;  // its architecture (empty: the file's metadata, else DA3METRIC-LARGE)
  void Visit(OptionVisitor& v);
  void Check() const;
};

// A metric anchoring attempt: at the stream's first frame and at each reset's bridge replay.
struct MetricAnchorEvent {
  std::vector<int64_t> frames;     // the frames whose depths were pooled
  std::vector<int64_t> missing;    // of those, frames without a metric depth map
  long long pixels = 0, used = 0;  // qualifying pixels, and those left after trimming
  std::optional<double> scale;     // metric / raw depth; none: the segment is not anchored
  std::string reason;              // why not
};

// The result of one pushed frame.
struct ReconstructedFrame {
  int64_t frame = -1;  // stream frame id (SourceFrame::index)
  int64_t source_index = -1;
  std::string name;
  bool accepted = false;  // false: rejected by the outlier gate (no pose, no outputs)
  Rigid3 world_from_cam;  // c2w, OpenCV axes, world = the first camera
  Rigid3 cam_from_world;
  PinholeIntrinsics intrinsics;            // used for unprojection and export
  PinholeIntrinsics predicted_intrinsics;  // from the focal head
  double fov_h = 0.0, fov_w = 0.0;         // predicted, radians
  int width = 0, height = 0;
  std::vector<float> depth;       // H x W z-depth, times scale_factor
  std::vector<float> confidence;  // H x W depth confidence (exp + 1)
  Image8 color;                   // the network input image
  bool keyframe = false, forced_keyframe = false;
  std::optional<int64_t> culled;  // keyframe culled from the bank by this frame's admission
  int segment = 0;
  double score = 0.0;                              // back-end gate score (official post_score; 100 for frame 0)
  double scale_factor = 1.0;                       // the scale factor applied to depth
  bool metric = false;                             // the segment's scale is anchored to metric depth (metres)
  std::optional<MetricAnchorEvent> metric_anchor;  // an anchoring attempt made in this step
  std::vector<int64_t> references;                 // frames j was paired with (the context before j)
  std::vector<int64_t> cache;                      // KV cache after this step, cache order
  std::vector<int64_t> evicted;                    // frames evicted from the KV cache by this step
  ResetReason reset = ResetReason::kNone;
  std::vector<int64_t> bridge;        // on reset: the frames replayed
  BridgeReplayReport replay;          // on reset: what the back-end made of the replay (accepted, scales)
  DepthScaleEstimate depth_estimate;  // on reset with depth_ransac: the depth-RANSAC fit
  std::vector<PairEdge> edges;        // when keep_pair_edges: the edges reference -> j
  int aligned_edges = -1;             // metric.align_edges: edges replaced by their RGB-D alignment (-1: off)
  double network_seconds = 0.0;       // wall time of this step's network forward, pair head and
                                      // read-back (bridge replays not included)
};

class Reconstructor {
 public:
  Reconstructor(std::shared_ptr<Da3NetworkImpl> network, const StreamOptions& stream,
                const ReconstructorOptions& options);
  ~Reconstructor();
  Reconstructor(const Reconstructor&) = delete;
  Reconstructor& operator=(const Reconstructor&) = delete;

  // Frame ids (frame.index) must increase; all frames of a stream must have the same size.
  ReconstructedFrame Push(const SourceFrame& frame);
  // Optional pose-graph refinement (stream.refine_at_end); the stream can not be pushed after.
  StreamSummary Finish();
  // Forgets the stream (KV cache, back-end state): the next pushed frame starts a new one.
  void Reset();

  // Resuming an interrupted stream (docs/reliability.md). Every back-end call is appended to
  // `journal` (not owned; nullptr = none) as it is made.
  void SetBackendJournal(BackendJournalWriter* journal);
  // The network side of the stream's state after the last Push (KV cache, the pair-head tokens of
  // the cached frames, the inputs kept for bridge replays, the RANSAC generator) as tensors named
  // "reconstructor.*" and the metadata key "reconstructor".
  void SaveState(SafetensorsWriter& out) const;
  // A fresh reconstructor (same network and options) takes over a saved stream: the back-end by
  // replaying `journal` (the calls up to the state's frame), the rest from `in`. InputError naming
  // in.path() when the state does not fit this network or the journal.
  void RestoreState(const SafetensorsReader& in, const std::vector<BackendCall>& journal);

  std::vector<int64_t> CacheFrameIds() const;  // KV cache contents, cache order
  int64_t KvCacheBytes() const;                // bytes allocated by the KV cache
  std::vector<int64_t> KeyframeIds() const;
  const StreamOptions& stream_options() const;
  std::string DeviceName() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct FullContextResult {
  std::vector<ReconstructedFrame> frames;      // refined poses
  std::vector<Rigid3> initial_cam_from_world;  // greedy initialisation, per frame
  PoseGraphReport refine_report;
};

// Full-context mode over `frames` (all of one size). Aggregation and refinement options come from
// `stream` (aggregation.*, refine.*).
FullContextResult ReconstructFullContext(std::shared_ptr<Da3NetworkImpl> network,
                                         const std::vector<SourceFrame>& frames, const StreamOptions& stream,
                                         const ReconstructorOptions& options);

// Builds the network from a model config file (YAML / JSON; empty = the config stored in the
// checkpoint's metadata, else the R^3-Large architecture; ResolveCheckpointModelConfig)
// and loads a checkpoint into it; InputError for a file of the wrong architecture.
std::shared_ptr<Da3NetworkImpl> LoadReconstructionNetwork(const std::string& checkpoint,
                                                          const std::string& model_config, const std::string& device);

}  // namespace rrr
