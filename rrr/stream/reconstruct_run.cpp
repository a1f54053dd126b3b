// rrr/stream/reconstruct_run: the whole `rrr reconstruct` job as one library function.
#include "rrr/stream/reconstruct_run.h"

#include <chrono>

#include <algorithm>

#include "rrr/core/error.h"
#include "rrr/core/log.h"
#include "rrr/core/stop_signal.h"
#include "rrr/model/checkpoint_loader.h"

namespace rrr {

void ReconstructRunOptions::Visit(OptionVisitor& v) {
  v.Field("input", input, "image folder, video file or .safetensors file");
  v.Field("checkpoint", checkpoint, "R^3 safetensors checkpoint");
  v.Field("model_config", model_config, "model config file (empty = the checkpoint's stored config, else R^3-Large)");
  v.Field("out_dir", out_dir, "output folder");
  v.Field("mode", mode, "stream or full");
  v.Field("preset", preset, "stream preset (or YAML file) the stream.* options started from");
  v.Section("input", input_options);
  v.Section("reconstructor", reconstructor);
  v.Section("output", output);
  v.Section("stream", stream);
}

void ReconstructRunOptions::Check() const {
  RequireOption(!input.empty(), "input", "missing", "an image folder, a video or a .safetensors file");
  RequireOption(!checkpoint.empty(), "checkpoint", "missing", "a safetensors checkpoint");
  RequireOption(!out_dir.empty(), "out_dir", "missing", "an output folder");
  RequireOneOf(mode, {"stream", "full"}, "mode");
  input_options.Check();
  reconstructor.Check();
  output.Check();
  stream.Check();
}

void ResolveReconstructOptions(ReconstructRunOptions& options, const std::vector<std::string>& overrides) {
  options.stream = ResolveStreamOptions(options.preset, {});
  ApplyOverrides(VisitOf(options), overrides);
  options.Check();
}

std::string ResolveInputSize(ReconstructRunOptions& options) {
  if (options.input_options.size > 0) return "as given";
  int width = 0, height = 0;
  if (CheckpointInputSize(options.checkpoint, &width, &height)) {
    options.input_options.size = std::max(width, height);
    return "the checkpoint's training size " + std::to_string(width) + "x" + std::to_string(height);
  }
  options.input_options.size = 504;
  return "the default (the checkpoint stores no training size)";
}

ReconstructRunReport RunReconstruction(const ReconstructRunOptions& options_in) {
  ReconstructRunOptions options = options_in;
  options.Check();
  const std::string from = ResolveInputSize(options);
  RRR_LOG(kInfo) << "input size: long edge " << options.input_options.size << " (" << from << ")";
  return RunReconstruction(options, OpenFrameSource(options.input, options.input_options));
}

ReconstructRunReport RunReconstruction(const ReconstructRunOptions& options_in, std::unique_ptr<FrameSource> source) {
  ReconstructRunOptions options = options_in;
  options.Check();
  RRR_CHECK(source != nullptr);
  const auto start = std::chrono::steady_clock::now();
  RRR_LOG(kInfo) << "input: " << source->Describe();
  auto network = LoadReconstructionNetwork(options.checkpoint, options.model_config, options.reconstructor.device);
  const double load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ReconstructionWriter writer(options.out_dir, options.output, ToYaml(options), source->ExpectedFrames());
  ReconstructRunReport report;
  std::size_t skipped_reported = 0;
  auto flush_skipped = [&] {
    for (; skipped_reported < source->skipped().size(); ++skipped_reported) {
      writer.RecordSkipped(source->skipped()[skipped_reported]);
    }
  };
  std::vector<int64_t> final_keyframes;
  StreamSummary summary;
  if (options.mode == "stream") {
    Reconstructor reconstructor(network, options.stream, options.reconstructor);
    report.device = reconstructor.DeviceName();
    RunStats stats(options.output.stats_every, report.device);
    using Clock = std::chrono::steady_clock;
    auto seconds_since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
    for (;;) {
      // A stop request (rrr/core/stop_signal.h) ends the stream between frames; everything below
      // then writes the aggregate files of the frames done.
      if (StopRequested()) {
        report.stop_signal = StopSignal();
        RRR_LOG(kWarning) << StopSignalName(report.stop_signal) << ": stopping after frame " << report.frames
                          << "; writing the outputs of the frames done";
        break;
      }
      const auto read_start = Clock::now();
      std::optional<SourceFrame> frame = source->Next();
      if (!frame) break;
      FrameTiming timing;
      timing.read_s = seconds_since(read_start);
      flush_skipped();
      const auto push_start = Clock::now();
      const ReconstructedFrame r = reconstructor.Push(*frame);
      const double latency = seconds_since(push_start);
      timing.network_s = r.network_seconds;
      timing.back_end_s = std::max(0.0, latency - r.network_seconds);
      const auto write_start = Clock::now();
      writer.Write(r);
      timing.write_s = seconds_since(write_start);
      ++report.frames;
      if (stats.FrameDone(latency, timing)) {
        writer.WriteStats(stats.Sample(reconstructor.KvCacheBytes(),
                                       static_cast<int64_t>(reconstructor.CacheFrameIds().size())));
      }
    }
    summary = reconstructor.Finish();
    final_keyframes = reconstructor.KeyframeIds();
  } else {
    std::vector<SourceFrame> frames;
    while (std::optional<SourceFrame> frame = source->Next()) frames.push_back(std::move(*frame));
    flush_skipped();
    if (frames.empty()) throw InputError(options.input, "", "no readable frame", "at least one readable frame");
    report.device = options.reconstructor.device;
    const FullContextResult full = ReconstructFullContext(network, frames, options.stream, options.reconstructor);
    RRR_LOG(kInfo) << "pose graph: cost " << full.refine_report.initial_cost << " -> " << full.refine_report.final_cost
                   << " (" << full.refine_report.termination << ")";
    for (const ReconstructedFrame& r : full.frames) writer.Write(r);
    report.frames = static_cast<int64_t>(frames.size());
  }
  flush_skipped();
  if (report.frames == 0) throw InputError(options.input, "", "no readable frame", "at least one readable frame");
  const WriterSummary ws = writer.Finish(final_keyframes, &summary);
  report.written = ws.frames_written;
  report.rejected = ws.rejected;
  report.skipped = ws.skipped;
  report.points = ws.points;
  report.keyframes = summary.keyframe_admissions;
  report.resets = summary.resets;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.load_seconds = load_seconds;
  return report;
}

}  // namespace rrr
