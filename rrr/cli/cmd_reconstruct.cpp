// rrr reconstruct: a video, an image folder or an image tensor in; camera poses, intrinsics,
// depth maps, a point cloud and a COLMAP model out (docs/outputs.md), streamed frame by frame
// through the R^3 network with bounded memory, or in full-context mode.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <optional>

#include "rrr/cli/commands.h"
#include "rrr/core/error.h"
#include "rrr/core/stop_signal.h"
#include "rrr/core/log.h"
#include "rrr/io/known_intrinsics.h"
#include "rrr/reconstruct/reconstruct_run.h"
#include "rrr/stream/stream_options.h"

namespace rrr::cli {
void RegisterReconstruct(CLI::App& app) {
  struct Args {
    ReconstructRunOptions run;
    std::string intrinsics;
    std::vector<std::string> sets;
    bool align_edges = false;
  };
  auto args = std::make_shared<Args>();
  ReconstructRunOptions& r = args->run;
  CLI::App* cmd = app.add_subcommand(
      "reconstruct",
      "Streaming 3D reconstruction with R^3: camera poses (c2w, OpenCV axes), intrinsics, depth and confidence "
      "maps, a coloured point cloud, a COLMAP model with tracks, nerfstudio's transforms.json and pictures, "
      "written frame by frame into --out "
      "(layout in docs/outputs.md). Stream mode runs the network one frame at a time against a KV cache of "
      "the active context only, so memory is bounded by the context, not by the video. Ctrl-C / SIGTERM in "
      "stream mode stops after the current frame with complete outputs for the frames done (exit 130 / 143).");
  cmd->add_option(
         "--input", r.input,
         "an image folder (.jpg/.jpeg/.png, sorted by name), a video file (every frame), a .safetensors "
         "file with an image tensor (1, S, 3, H, W) or (S, 3, H, W), RGB in [0, 1], used as is; or live: a "
         "camera device (/dev/video0), a stream URL (rtsp://...), or - for PPM frames on standard input "
         "(ffmpeg ... -f image2pipe -c:v ppm -), each processed as it arrives, trajectory.tum flushed per frame")
      ->required();
  cmd->add_option("--input-key", r.input_options.input_key, "safetensors input: name of the image tensor")
      ->capture_default_str();
  cmd->add_option("--checkpoint", r.checkpoint,
                  "R^3 safetensors checkpoint (the official r3.safetensors / r3_long.safetensors, or one of ours)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--model-config", r.model_config,
                  "model config (YAML/JSON, configs/model/) for checkpoints of another architecture; default: the "
                  "config stored in the checkpoint by rrr export / rrr train, else R^3-Large")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", r.out_dir, "output folder (created; existing files of the same names are replaced)")
      ->required();
  AddEnumOption(cmd, "--mode", r.mode, ReconstructionModeNames(),
                "stream: causal, one frame at a time, bounded memory; full: the whole clip in one bidirectional "
                "forward, edges for all ordered pairs, pose-graph refinement (memory grows with the clip)");
  cmd->add_option("--preset", r.preset,
                  "stream preset: " + StreamPresetList() + ", or a YAML file of stream options (docs/streaming.md)")
      ->capture_default_str();
  cmd->add_option("--frame-stride", r.input_options.frame_stride, "use every N-th frame")->capture_default_str();
  cmd->add_option("--max-frames", r.input_options.max_frames, "stop after N frames (0 = all)")->capture_default_str();
  r.input_options.size = 0;  // the checkpoint's own training size unless asked for another
  cmd->add_option("--size", r.input_options.size,
                  "resize the long edge to this and crop to multiples of 14, as the official code does (image "
                  "folders and videos; tensors are used as is); 0 = the checkpoint's training size (metadata "
                  "rrr_input_size) when it stores one, else 504")
      ->capture_default_str();
  cmd->add_option("--intrinsics", args->intrinsics,
                  "known pinhole intrinsics of the input images (before resize/crop): fx,fy,cx,cy in pixels, a file "
                  "with a 3x3 matrix (text or .npy), or a COLMAP cameras.txt / cameras.bin with one undistorted "
                  "camera; they replace the predicted focal for unprojection and export");
  CLI::Option* metric_depth =
      cmd->add_option("--metric-depth", r.reconstructor.metric_depth,
                      "a folder of per-frame metric depth maps (RGB-D, LiDAR, stereo): <image stem>.npy (metres) or "
                      ".png (16-bit, times --metric-depth-png-scale), else NNNNNN.npy/.png by source index; 0 = hole. "
                      "Each segment's poses and depths are scaled to metres by the median metric / predicted depth "
                      "ratio of its first frame (stream.metric.pool bridge: of its bridge frames) (docs/streaming.md)")
          ->check(CLI::ExistingDirectory);
  cmd->add_flag("--align-edges", args->align_edges,
                "with --metric-depth: align every edge to its two frames' depth maps by dense RGB-D alignment before "
                "the back-end fuses them, so that the poses follow the sensor's metric geometry, not only its scale "
                "(stream.metric.align_edges; beyond the paper; give --intrinsics when known) (docs/streaming.md)")
      ->needs(metric_depth);
  cmd->add_option("--metric-depth-png-scale", r.reconstructor.metric_depth_png_scale,
                  "metres per unit of a 16-bit depth PNG (0.001 = millimetres, ScanNet; TUM RGB-D: 0.0002)")
      ->capture_default_str();
  cmd->add_option("--metric-checkpoint", r.reconstructor.metric_checkpoint,
                  "a metric-depth network (DA3-Metric, e.g. DA3METRIC-LARGE's model.safetensors) run on the frames "
                  "that anchor a segment (the first frame; at each reset bridge[0], or every bridge frame with "
                  "stream.metric.pool bridge), instead of --metric-depth maps. Its depth is made metric by f / 300 "
                  "(stream.metric.network_depth focal; the official presets: raw) (docs/streaming.md)")
      ->check(CLI::ExistingFile)
      ->excludes(metric_depth);
  cmd->add_option("--metric-model-config", r.reconstructor.metric_model_config,
                  "the metric network's architecture (configs/model/*.yaml, family da3_mono); default: the "
                  "checkpoint's rrr metadata, else DA3METRIC-LARGE (configs/model/da3_metric_large.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--strict", r.input_options.strict,
                "stop with an error at the first unreadable frame (or, in an image folder, an image of another size "
                "than the first) instead of skipping it with a warning (input.strict)");
  cmd->add_flag("--resume", r.resume,
                "continue the interrupted stream-mode run in --out (killed, stopped by a signal, or ended by an "
                "error) from its last resume snapshot, with the same arguments; the result is that of an "
                "uninterrupted run. Snapshots are taken every output.resume_interval_s seconds (default 300) and "
                "at Ctrl-C / SIGTERM (docs/reliability.md)");
  cmd->add_option("--device", r.reconstructor.device, "cpu, cuda or cuda:N")->capture_default_str();
  cmd->add_option("--set", args->sets,
                  "override any option by its dotted name, e.g. --set stream.keyframes.novelty_threshold=0.99 "
                  "--set output.voxel_size=0.02 (the names are those of options.yaml); repeatable");
  cmd->callback([args] {
    ReconstructRunOptions run = args->run;
    if (!args->intrinsics.empty()) {
      const KnownIntrinsics known = ParseKnownIntrinsics(args->intrinsics);
      const PinholeIntrinsics& k = known.intrinsics;
      run.reconstructor.intrinsics = {k.fx, k.fy, k.cx, k.cy};
      RRR_LOG(kInfo) << "known intrinsics (" << known.form << "): fx " << k.fx << ", fy " << k.fy << ", cx " << k.cx
                     << ", cy " << k.cy
                     << (known.width > 0
                             ? " for " + std::to_string(known.width) + " x " + std::to_string(known.height) + " images"
                             : std::string());
    }
    std::vector<std::string> sets = args->sets;
    if (args->align_edges) sets.insert(sets.begin(), "stream.metric.align_edges=true");
    ResolveReconstructOptions(run, sets);
    // Stream mode stops cleanly between frames on SIGINT / SIGTERM; the full-context forward is one
    // call, so there the signals keep their default action.
    std::optional<StopSignals> stop;
    if (run.mode == ReconstructionMode::kStream) stop.emplace();
    const ReconstructRunReport report = RunReconstruction(run);
    std::printf(
        "%lld frames (%lld written, %lld rejected, %lld unreadable and skipped), %lld keyframe admissions, "
        "%lld segment resets, %lld points; %.2f s (%.2f frames/s) on %s -> %s\n",
        static_cast<long long>(report.frames), static_cast<long long>(report.written),
        static_cast<long long>(report.rejected), static_cast<long long>(report.skipped),
        static_cast<long long>(report.keyframes), static_cast<long long>(report.resets),
        static_cast<long long>(report.points), report.seconds,
        // frames/s of this process: a resumed run did not compute the frames before its resume
        report.seconds > 0 ? (report.frames - std::max<int64_t>(report.resumed_from, 0)) / report.seconds : 0.0,
        report.device.c_str(), run.out_dir.c_str());
    if (!run.reconstructor.metric_depth.empty() || !run.reconstructor.metric_checkpoint.empty()) {
      std::printf("scale: %s%s\n", report.units.c_str(),
                  report.units == "metres"
                      ? (run.reconstructor.metric_depth.empty() ? " (every segment anchored to --metric-checkpoint)"
                                                                : " (every segment anchored to --metric-depth)")
                      : " (see the metric_anchor events in keyframes.json)");
    }
    if (report.resumed_from >= 0) {
      std::printf("resumed after frame %lld of the interrupted run\n", static_cast<long long>(report.resumed_from));
    }
    if (report.stop_signal != 0) {
      std::printf("stopped by %s after %lld frames; the outputs are complete for those frames%s\n",
                  StopSignalName(report.stop_signal), static_cast<long long>(report.frames),
                  run.output.resume_interval_s >= 0 ? "; the same command with --resume continues the run" : "");
      throw ExitStatus{ExitStatusForSignal(report.stop_signal)};
    }
  });
}

}  // namespace rrr::cli
